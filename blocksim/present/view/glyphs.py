"""What a block's face shows, as Simulink users read it: a Sum's signs at its ports, a
Gain's value, `1/s`, a transfer function's fraction, a Saturation's limits, a Step's step.

`glyph(block)` gives {"lines": [...]} or {"frac": [numerator, denominator]};
`port_labels(block)` the text beside each input (a Sum's signs) where it differs from the
port name.
"""

from __future__ import annotations

import numpy as np


def number(value) -> str:
    """A value as a short text: 4 significant digits, arrays bracketed."""
    a = np.asarray(value)
    if a.dtype.kind not in "biuf":
        return str(value)
    if a.ndim == 0:
        return f"{float(a):.4g}"
    if a.size > 4:
        return f"[{', '.join(f'{float(v):.3g}' for v in a.ravel()[:3])}, …] ({a.size})"
    return "[" + ", ".join(f"{float(v):.4g}" for v in a.ravel()) + "]"


def polynomial(coefficients, var: str) -> str:
    """[1, 2, 3] in s → 's² + 2s + 3' (highest power first, as TransferFunction takes them)."""
    c = [float(v) for v in np.atleast_1d(coefficients)]
    n = len(c) - 1
    terms = []
    for i, v in enumerate(c):
        if v == 0.0:
            continue
        power = n - i
        mag = abs(v)
        coef = "" if mag == 1.0 and power else f"{mag:.4g}"
        term = coef + (var if power >= 1 else "") + (_superscript(power) if power > 1 else "")
        sign = "-" if v < 0 else "+"
        terms.append((sign, term))
    if not terms:
        return "0"
    text = ("-" if terms[0][0] == "-" else "") + terms[0][1]
    return text + "".join(f" {s} {t}" for s, t in terms[1:])


def _superscript(n: int) -> str:
    return str(n).translate(str.maketrans("0123456789", "⁰¹²³⁴⁵⁶⁷⁸⁹"))


def glyph(block) -> dict:
    kind = type(block).__name__
    p = block.params()
    if kind == "Sum":
        return {"lines": ["Σ"]}
    if kind == "Gain":
        return {"lines": [number(p["gain"])]}
    if kind == "Integrator":
        return {"lines": ["1/s"]}
    if kind in ("TransferFunction", "DiscreteTransferFunction"):
        var = "s" if kind == "TransferFunction" else "z"
        return {"frac": [polynomial(p["num"], var), polynomial(p["den"], var)]}
    if kind == "Saturation":
        return {"lines": [f"[{number(p['lower'])}, {number(p['upper'])}]"]}
    if kind == "Step":
        return {"lines": [f"{number(p['initial'])} → {number(p['final'])}",
                          f"at {number(p['step_time'])} s"]}
    if kind == "Constant":
        return {"lines": [number(p["value"])]}
    if kind == "UnitDelay":
        return {"lines": ["1/z"]}
    if kind == "ZeroOrderHold":
        return {"lines": ["ZOH"]}
    return {"lines": []}


def port_labels(block) -> dict:
    """{input port: text} where the face shows something else than the port's name."""
    if type(block).__name__ == "Sum":
        signs = [c for c in str(block.params().get("signs", "")) if c in "+-"]
        names = block.input_names()
        if len(signs) == len(names):
            return dict(zip(names, signs))
    return {}
