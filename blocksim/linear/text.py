"""A LinearModel in words: sizes, poles with ωn and ζ, DC gain, and for SISO its TF and margins."""

from __future__ import annotations

import numpy as np


def pole_table(lin) -> list[str]:
    """One line per pole: value, natural frequency ωn (rad/s) and damping ratio ζ."""
    lines = []
    for p in sorted(lin.poles(), key=lambda p: (abs(p), p.imag)):
        value = f"{p.real:+.6g}" + (f" {p.imag:+.6g}j" if abs(p.imag) > 0 else "")
        if p == 0:   # no ωn or ζ: say what it is rather than print nan
            lines.append(f"  {value:<32} " + ("a one-sample delay (z = 0)" if lin.dt
                                                  else "an integrator (s = 0)"))
            continue
        s = np.log(p) / lin.dt if lin.dt else p
        wn = abs(s)
        lines.append(f"  {value:<32} wn = {wn:.6g} rad/s  zeta = {-s.real / wn:.4g}")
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
        if len(lin.states) > MAX_POLYNOMIAL_ORDER:
            lines += _zero_lines(lin)
        else:
            var = "z" if lin.dt else "s"
            num, den = lin.transfer_function()
            num = np.where(np.abs(num) < 1e-12 * np.max(np.abs(num), initial=1e-300), 0.0, num)
            lines.append(f"transfer function: ({polynomial(num, var)}) / "
                         f"({polynomial(den, var)})")
        if margins:
            lines += margin_lines(*lin.margins())
    return "\n".join(lines)


# above this order a transfer function's polynomial coefficients span so many decades
# (a chain of 380 lags: s^380, 1e60) that they say nothing and lose the poles' precision
MAX_POLYNOMIAL_ORDER = 20


def _zero_lines(lin) -> list[str]:
    zeros = sorted(lin.zeros(), key=lambda z: (abs(z), z.imag))
    lines = [f"transfer function: order {len(lin.states)}, given by its poles (above) and "
             f"zeros: polynomials above order {MAX_POLYNOMIAL_ORDER} are not printed",
             f"zeros ({len(zeros)}):" if zeros else "zeros: none"]
    lines += [f"  {z.real:+.6g}" + (f" {z.imag:+.6g}j" if abs(z.imag) > 0 else "")
              for z in zeros]
    return lines


def margin_lines(gm, pm, w_gm, w_pm) -> list[str]:
    """The margins in words; 'none' and why where a margin is undefined, never nan."""
    if np.isfinite(gm):
        gain = f"gain margin: {gm:.6g} ({20 * np.log10(gm):.4g} dB) at {w_gm:.6g} rad/s"
    else:
        gain = "gain margin: none: the phase never crosses -180 deg"
    if np.isfinite(pm):
        phase = f"phase margin: {pm:.4g} deg at {w_pm:.6g} rad/s"
    else:
        phase = "phase margin: none: the gain never crosses 1"
    return [gain, phase]
