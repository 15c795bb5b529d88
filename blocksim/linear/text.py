"""A LinearModel in words: sizes, poles with ωn and ζ, DC gain, and for SISO its TF and margins."""

from __future__ import annotations

import numpy as np


def pole_table(lin) -> list[str]:
    """One line per pole: value, natural frequency ωn (rad/s) and damping ratio ζ."""
    lines = []
    for p in sorted(lin.poles(), key=lambda p: (abs(p), p.imag)):
        s = np.log(p) / lin.dt if lin.dt and p != 0 else p
        wn = abs(s)
        zeta = -s.real / wn if wn > 0 else float("nan")
        value = f"{p.real:+.6g}" + (f" {p.imag:+.6g}j" if abs(p.imag) > 0 else "")
        lines.append(f"  {value:<32} wn = {wn:.6g} rad/s  zeta = {zeta:.4g}")
    return lines


def polynomial(coeffs, var="s") -> str:
    n = len(coeffs) - 1
    terms = []
    for k, c in enumerate(coeffs):
        if c == 0:
            continue
        power = n - k
        term = f"{c:.6g}" + (f" {var}" if power == 1 else f" {var}^{power}" if power else "")
        terms.append(term)
    return " + ".join(terms).replace("+ -", "- ") if terms else "0"


def describe(lin, margins=False) -> str:
    kind = f"discrete time, dt = {lin.dt:g} s" if lin.dt else "continuous time"
    lines = [f"linear model: {len(lin.states)} states, {len(lin.inputs)} inputs, "
             f"{len(lin.outputs)} outputs ({kind})",
             "inputs:  " + ", ".join(lin.inputs), "outputs: " + ", ".join(lin.outputs)]
    lines.append(f"poles ({len(lin.states)}):")
    lines += pole_table(lin)
    gain = lin.dcgain()
    if gain.size == 1:
        lines.append(f"DC gain: {gain[0, 0]:.6g}")
    else:
        width = max(len(name) for name in lin.outputs)
        lines.append("DC gain (a row per output, a column per input):")
        lines += [f"  {name:<{width}} " + " ".join(f"{v:12.6g}" for v in row)
                  for name, row in zip(lin.outputs, gain)]
    if lin.is_siso:
        var = "z" if lin.dt else "s"
        num, den = lin.transfer_function()
        num = np.where(np.abs(num) < 1e-12 * np.max(np.abs(num), initial=1e-300), 0.0, num)
        lines.append(f"transfer function: ({polynomial(num, var)}) / ({polynomial(den, var)})")
        if margins:
            gm, pm, w_gm, w_pm = lin.margins()
            gm_db = 20 * np.log10(gm) if np.isfinite(gm) else np.inf
            lines.append(f"gain margin: {gm:.6g} ({gm_db:.4g} dB) at {w_gm:.6g} rad/s")
            lines.append(f"phase margin: {pm:.4g} deg at {w_pm:.6g} rad/s")
    return "\n".join(lines)
