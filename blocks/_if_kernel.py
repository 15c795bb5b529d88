"""The If block's kernels (block contract point 11): its conditions as functions numba compiles.

The conditions were checked by blocksim's restricted evaluator when the block was made.
As for Fcn (blocks/_fcn_kernel.py, whose translator this reuses), each condition's tree
is translated node by node into source the translator writes itself (float literals,
operators, u[k] for input u<k+1>, engine-made helper names), never text from the file.
The truth of every condition is one helper, `truth(t, u, x, d, m)`: +1.0 where a
condition holds, −1.0 where not, the evaluator itself in Python (the normal mode: its
values and its errors) and the translation when numba compiles it. The If's modes (the
first condition that holds) and its zero-crossing signals (each condition's truth, whose
sign change bisection locates) call it. A condition the translation does not cover, or
whose translation disagrees with the evaluator at the probe inputs, gives None: the If
then computes in Python in both modes.
"""

from __future__ import annotations

import ast
import hashlib
import itertools
import math
import re
import sys
import types

import numpy as np

from blocksim.errors import ExpressionError

from ._fcn_kernel import F_clip, F_number, F_power, _Part, _Translator, _Uncovered
from ._jit import jitable

PROBES = (1.0, 0.5772156649, -1.6180339887, 0.0)


class _Conditions(_Translator):
    """The Fcn translator with the inputs u1..un (scalars) instead of u."""

    def __init__(self, n_inputs: int):
        super().__init__((), {})
        self.n_inputs = n_inputs

    def _Name(self, node):
        match = re.fullmatch(r"u([1-9][0-9]*)", node.id)
        if match and int(match.group(1)) <= self.n_inputs:
            return _Part(f"u[{int(match.group(1)) - 1}]", ())
        if node.id == "u":
            raise _Uncovered("u")
        return super()._Name(node)


def evaluate_truth(expressions, n_inputs, t, u):
    """+1.0 / −1.0 per condition by the evaluator (a condition must be one truth value)."""
    env = {f"u{k + 1}": float(u[k]) for k in range(n_inputs)}
    env["t"] = t
    g = np.empty(len(expressions))
    for j, expression in enumerate(expressions):
        value = expression.evaluate_raw(env)
        if np.ndim(value) != 0:
            raise ExpressionError(f"condition {expression.text!r} gives an array of shape "
                                  f"{np.shape(value)}, not one truth value")
        g[j] = 1.0 if value else -1.0
    return g


_made: dict = {}


def if_functions(expressions, n_inputs):
    """(modes, zero_crossings) functions of an If with these checked Expressions over
    u1..u<n_inputs>, each `f(t, u, x, d, m, *params)`: modes takes `otherwise` (the else
    output's index, or −1.0), zero_crossings nothing. Compiled through the translation;
    None if it does not cover a condition or disagrees with the evaluator."""
    translator = _Conditions(n_inputs)
    lines = []
    try:
        for j, expression in enumerate(expressions):
            part = translator.part(ast.parse(expression.text.strip(), mode="eval").body)
            if part.shape != ():
                return None
            test = part.src if part.boolean else f"({part.src} != 0.0)"
            lines.append(f"    g[{j}] = 1.0 if {test} else -1.0")
    except (_Uncovered, SyntaxError, RecursionError, ValueError, OverflowError):
        return None
    source = (f"def translated(t, u, x, d, m):\n"
              f"    g = np.empty({len(expressions)})\n" + "\n".join(lines) + "\n"
              f"    return g\n\n\n"
              f"def truth(t, u, x, d, m):\n"
              f"    return evaluate(EXPRESSIONS, {n_inputs}, t, u)\n\n\n"
              f"def modes(t, u, x, d, m, otherwise):\n"
              f"    g = truth(t, u, x, d, m)\n"
              f"    for j in range(g.size):\n"
              f"        if g[j] > 0.0:\n"
              f"            return float(j)\n"
              f"    return otherwise\n\n\n"
              f"def zero_crossings(t, u, x, d, m):\n"
              f"    return truth(t, u, x, d, m)\n")
    texts = tuple(e.text for e in expressions)
    key = hashlib.sha256(repr((source, texts)).encode()).hexdigest()[:16]
    if key not in _made:
        # in the blocks package: the If's own methods and these kernels are one library's
        module = _module(f"blocks._if_{key}", source, expressions)
        _made[key] = module if _agrees(module, expressions, n_inputs) else None
    module = _made[key]
    return None if module is None else (module.modes, module.zero_crossings)


def _module(name, source, expressions):
    module = types.ModuleType(name)
    module.__dict__.update(np=np, INF=math.inf, F_power=F_power, F_clip=F_clip,
                           F_number=F_number, evaluate=evaluate_truth,
                           EXPRESSIONS=tuple(expressions))
    # not "<blocksim ...": the engine's failure diagnosis looks for its own code's frames
    exec(compile(source, f"<If kernel {name}>", "exec", dont_inherit=True),  # noqa: S102 - own code
         module.__dict__)
    jitable(module.truth, compiled=module.translated)
    sys.modules[name] = module
    return module


def _agrees(module, expressions, n_inputs) -> bool:
    """Whether the translation gives the evaluator's truth at the probe inputs (every
    combination of PROBES for up to 3 inputs, each probe on all inputs beyond)."""
    if n_inputs <= 3:
        points = itertools.product(PROBES, repeat=n_inputs)
    else:
        points = ((p,) * n_inputs for p in PROBES)
    for point in points:
        with np.errstate(all="ignore"):
            try:
                expected = evaluate_truth(expressions, n_inputs, 0.5, point)
            except ExpressionError:
                continue
            try:
                got = module.translated(0.5, point, None, None, 0.0)
            except (ArithmeticError, ValueError, TypeError, IndexError):
                return False
        if not np.array_equal(got, expected):
            return False
    return True
