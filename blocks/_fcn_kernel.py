"""Fcn's kernel (block contract point 11): its expression as a Python function numba compiles.

The expression was checked by blocksim's restricted evaluator (blocksim/files/
expressions.py) when the block was made; this module translates the same text's tree,
node by node, into the source of a function `translated(t, u, x, d, p0, p1, ...)`. The
source holds only what the translator writes itself: float literals, operators,
engine-made names (u0 the input, p<k> the parameters, F_* the helpers below, np) and
integer indices — never a name or any text from the file. It covers numbers, u, u[i] /
u[i, j] / u[a:b] with constant indices, t, the parameters and the evaluator's constants,
arithmetic (+ - * / // % **), comparisons, and/or/not and `a if c else b` on scalars,
lists of scalars, and the element-wise math functions, min, max, clip, sum, prod, mean,
norm, float, int and cross. Anything else (a matrix product, a computed index,
zeros(n), ...) gives None: that Fcn keeps the evaluator as its callback. The
translation never accepts more than the evaluator does: it starts from a tree the
evaluator accepted and covers a subset of its nodes.

The kernel's function is the evaluator itself in Python (the normal mode: its values and
its error messages, unchanged) and the translation when numba compiles it (a helper
made known to numba with another body, blocks/_jit.py). The translation computes with
the evaluator's own numpy functions in the evaluator's order, and Fcn keeps it only if
it gives the evaluator's values at its probe inputs. The shapes of every part are known
from the input's shape and the parameters', so it is type-stable (a scalar a float).
"""

from __future__ import annotations

import ast
import hashlib
import math
import sys
import types

import numpy as np

from blocksim import Kernel
from blocksim.files.expressions import CONSTANTS, _power

from ._jit import jitable


class _Uncovered(Exception):
    """The expression uses something the translation does not cover."""


# ---- helpers whose compiled body differs from the evaluator's (Python) one ---------------

def _power_compiled(a, b):
    return a ** b


@jitable(compiled=_power_compiled)
def F_power(a, b):
    """a ** b: the evaluator's (its overflow guard) in Python, numba's pow compiled."""
    return _power(a, b)


def _clip_compiled(a, lo, hi):
    return np.minimum(np.maximum(a, lo), hi)


@jitable(compiled=_clip_compiled)
def F_clip(a, lo, hi):
    """np.clip, which numba compiles for arrays only; minimum(maximum(a, lo), hi) is its
    definition."""
    return np.clip(a, lo, hi)


def _int_compiled(v):
    if not np.isfinite(v):
        raise OverflowError("int() of a value that is not finite")
    return np.trunc(v) + 0.0   # (+ 0.0: int(-0.5) is 0, not -0.0)


@jitable(compiled=_int_compiled)
def F_int(v):
    """int(v): Python's int in Python; compiled, the same whole number as a float (numba's
    int() is an int64, which wraps beyond 2**63: int(1e20) gave -9.22e18). Exact where
    the translation lets an int() reach (translator: never into arithmetic with another
    whole number, the one place Python's int and a float differ); not finite, it raises,
    and the context evaluates the pass again by the evaluator, which says why."""
    return int(v)


def _number_compiled(b):
    return 1.0 if b else 0.0


@jitable(compiled=_number_compiled)
def F_number(b):
    """A scalar bool as a number (numba has no float(bool))."""
    return float(b)


# ---- the translation -------------------------------------------------------------------

_UNARY = {"sin": "sin", "cos": "cos", "tan": "tan", "asin": "arcsin", "acos": "arccos",
          "atan": "arctan", "sinh": "sinh", "cosh": "cosh", "tanh": "tanh", "exp": "exp",
          "log": "log", "log10": "log10", "log2": "log2", "sqrt": "sqrt", "abs": "abs",
          "sign": "sign", "floor": "floor", "ceil": "ceil", "round": "round",
          "deg2rad": "deg2rad", "rad2deg": "rad2deg", "radians": "deg2rad",
          "degrees": "rad2deg"}
_BINARY = {"atan2": "arctan2", "hypot": "hypot", "mod": "mod"}
_REDUCE = {"sum": "sum", "prod": "prod", "mean": "mean"}
_ARITHMETIC = {ast.Add: "+", ast.Sub: "-", ast.Mult: "*", ast.Div: "/", ast.FloorDiv: "//",
               ast.Mod: "%"}
_COMPARE = {ast.Eq: "==", ast.NotEq: "!=", ast.Lt: "<", ast.LtE: "<=", ast.Gt: ">",
            ast.GtE: ">="}


class _Part:
    """A translated sub-expression: its source, its shape, whether it is a bool, and
    whether it is an int() (a Python int in the evaluator: exact whole-number arithmetic
    with another int or a bool, which a float would round)."""

    def __init__(self, src: str, shape: tuple, boolean: bool = False, integer: bool = False):
        self.src, self.shape, self.boolean, self.integer = src, shape, boolean, integer

    def number(self) -> str:
        """Its source as a number (a bool made 1.0 or 0.0, as Python's arithmetic does)."""
        if not self.boolean:
            return self.src
        return f"F_number({self.src})" if self.shape == () else f"({self.src} * 1.0)"


class _Translator:
    def __init__(self, input_shape: tuple, constants: dict):
        self.input_shape = tuple(input_shape)
        self.constants = constants
        self.params: list[str] = []      # the parameter names read, in order: p0, p1, ...

    def part(self, node) -> _Part:
        method = getattr(self, "_" + type(node).__name__, None)
        if method is None:
            raise _Uncovered(type(node).__name__)
        return method(node)

    def _Constant(self, node):
        value = node.value
        if isinstance(value, bool) or not isinstance(value, (int, float)) or \
                not math.isfinite(float(value)):
            raise _Uncovered("constant")
        return _Part(repr(float(value)), ())

    def _Name(self, node):
        name = node.id
        if name in CONSTANTS:    # the evaluator reads its constants first
            value = CONSTANTS[name]
            if isinstance(value, bool):
                return _Part("True" if value else "False", (), True)
            if not math.isfinite(value):
                return _Part("INF", ())
            return _Part(repr(float(value)), ())
        if name == "u":
            return _Part("u0", self.input_shape)
        if name == "t":
            return _Part("t", ())
        if name not in self.constants:
            raise _Uncovered(name)
        if name not in self.params:
            self.params.append(name)
        return _Part(f"p{self.params.index(name)}", np.shape(self.constants[name]))

    def _BinOp(self, node):
        left, right = self.part(node.left), self.part(node.right)
        shape = _broadcast(left.shape, right.shape)
        a, b = left.number(), right.number()
        if isinstance(node.op, ast.Pow):   # (the evaluator's _power takes floats)
            return _Part(f"F_power({a}, {b})", shape)
        if (left.integer or right.integer) and (left.integer or left.boolean) and \
                (right.integer or right.boolean):
            raise _Uncovered("arithmetic of whole numbers")
        op = _ARITHMETIC.get(type(node.op))
        if op is None:
            raise _Uncovered("operator")
        return _Part(f"({a} {op} {b})", shape)

    def _UnaryOp(self, node):
        arg = self.part(node.operand)
        if isinstance(node.op, ast.Not):
            _scalar(arg)
            return _Part(f"(not {arg.src})", (), True)
        sign = {ast.USub: "-", ast.UAdd: "+"}.get(type(node.op))
        if sign is None:
            raise _Uncovered("operator")
        return _Part(f"({sign}{arg.number()})", arg.shape, integer=arg.integer)

    def _BoolOp(self, node):
        parts = [_scalar(self.part(v)) for v in node.values]
        word = " and " if isinstance(node.op, ast.And) else " or "
        return _Part("(" + word.join(f"bool({p.src})" for p in parts) + ")", (), True)

    def _Compare(self, node):
        items = [self.part(node.left)] + [self.part(c) for c in node.comparators]
        terms, shape = [], ()
        for op, a, b in zip(node.ops, items, items[1:]):
            symbol = _COMPARE.get(type(op))
            if symbol is None:
                raise _Uncovered("comparison")
            shape = _broadcast(shape, _broadcast(a.shape, b.shape))
            terms.append(f"({a.src} {symbol} {b.src})")
        return _Part("(" + " & ".join(terms) + ")", shape, True)

    def _IfExp(self, node):
        test = _scalar(self.part(node.test))
        yes, no = self.part(node.body), self.part(node.orelse)
        if yes.shape != no.shape:
            raise _Uncovered("branches of different shapes")
        integer = yes.integer or no.integer
        if yes.boolean == no.boolean:
            return _Part(f"({yes.src} if {test.src} else {no.src})", yes.shape, yes.boolean,
                         integer)
        return _Part(f"({yes.number()} if {test.src} else {no.number()})", yes.shape,
                     integer=integer)

    def _List(self, node):
        items = [_scalar(self.part(e)) for e in node.elts]
        if not items:
            raise _Uncovered("empty list")
        inner = ", ".join(f"float({p.number()})" for p in items)
        return _Part(f"np.array(({inner},))", (len(items),))

    _Tuple = _List

    def _Subscript(self, node):
        value = self.part(node.value)
        index = self._index(node.slice)
        if value.boolean:
            raise _Uncovered("index of a comparison")
        try:
            shape = np.empty(value.shape)[index].shape
        except (IndexError, TypeError, ValueError):
            raise _Uncovered("index") from None
        return _Part(f"{value.src}[{_index_src(index)}]", shape)

    def _index(self, node):
        if isinstance(node, ast.Tuple):
            return tuple(self._index(e) for e in node.elts)
        if isinstance(node, ast.Slice):
            return slice(*(None if n is None else self._integer(n)
                           for n in (node.lower, node.upper, node.step)))
        return self._integer(node)

    @staticmethod
    def _integer(node) -> int:
        """A constant whole number (or its negative), as the evaluator's _int takes it."""
        sign = 1
        if isinstance(node, ast.UnaryOp) and isinstance(node.op, (ast.USub, ast.UAdd)):
            sign = -1 if isinstance(node.op, ast.USub) else 1
            node = node.operand
        if not isinstance(node, ast.Constant) or isinstance(node.value, bool) or \
                not isinstance(node.value, (int, float)) or not math.isfinite(node.value) or \
                float(node.value) != int(node.value):
            raise _Uncovered("a computed index")
        return sign * int(node.value)

    def _Call(self, node):
        name = node.func.id if isinstance(node.func, ast.Name) else None
        if node.keywords or name is None:
            raise _Uncovered("call")
        args = [self.part(a) for a in node.args]
        n = len(args)
        if name != "float" and any(a.integer for a in args):
            raise _Uncovered("a function of an int()")   # numpy's int64 in the evaluator
        if name in _UNARY and n == 1:
            return _Part(f"np.{_UNARY[name]}({args[0].number()})", args[0].shape)
        if name in _BINARY and n == 2:
            return _Part(f"np.{_BINARY[name]}({args[0].number()}, {args[1].number()})",
                         _broadcast(args[0].shape, args[1].shape))
        if name in ("min", "max") and n >= 1:
            if n == 1:
                a = args[0]
                return a if a.shape == () else _Part(f"np.{name}({a.number()})", ())
            fn, shape = "np.minimum" if name == "min" else "np.maximum", ()
            for b in args:
                shape = _broadcast(shape, b.shape)
            return _Part(_pairwise(fn, [b.number() for b in args]), shape)
        if name == "clip" and n == 3:
            shape = _broadcast(args[0].shape, _broadcast(args[1].shape, args[2].shape))
            return _Part(f"F_clip({', '.join(a.number() for a in args)})", shape)
        if name in _REDUCE and n == 1:
            a = args[0]
            if a.shape == ():
                return _Part(a.number(), ())   # of one number: itself
            return _Part(f"np.{_REDUCE[name]}({a.number()})", ())
        if name == "norm" and n == 1 and len(args[0].shape) == 1:
            return _Part(f"np.linalg.norm({args[0].number()})", ())
        if name == "float" and n == 1 and args[0].shape == ():
            return _Part(f"float({args[0].number()})", ())
        if name == "int" and n == 1 and args[0].shape == ():
            return _Part(f"F_int({args[0].number()})", (), integer=True)
        if name == "cross" and n == 2 and args[0].shape == args[1].shape == (3,):
            return _Part(f"np.cross({args[0].src}, {args[1].src})", (3,))
        raise _Uncovered(f"function {name}")


def _pairwise(fn: str, items: list[str]) -> str:
    """fn over the items as a balanced tree, fn(fn(a, b), fn(c, d)): nested log2(n) deep,
    not n (300 arguments were 300 nested parentheses, beyond Python's parser). The same
    value as the evaluator's left-to-right fold: np.minimum and np.maximum are
    associative, NaN included, and the tree keeps the arguments' order."""
    while len(items) > 1:
        pairs = [f"{fn}({a}, {b})" for a, b in zip(items[::2], items[1::2])]
        items = pairs + items[len(pairs) * 2:]
    return items[0]


def _scalar(part: _Part) -> _Part:
    if part.shape != ():
        raise _Uncovered("an array where a truth value is needed")
    return part


def _broadcast(a: tuple, b: tuple) -> tuple:
    try:
        return tuple(np.broadcast_shapes(a, b))
    except ValueError:
        raise _Uncovered("shapes that do not broadcast") from None


def _index_src(index) -> str:
    if isinstance(index, tuple):
        return ", ".join(_index_src(i) for i in index)
    if isinstance(index, slice):
        return ":".join("" if v is None else str(v) for v in (index.start, index.stop)) + \
            ("" if index.step is None else f":{index.step}")
    return str(index)


def _evaluate(expression, names, t, u, params):
    """Fcn's output by the evaluator (as Fcn.outputs computes it)."""
    value = expression.evaluate_raw({**dict(zip(names, params)), "u": u[0], "t": t})
    return float(value) if np.ndim(value) == 0 else np.asarray(value, dtype=float)


_made: dict = {}   # module name -> (the kernel's function, the translation)


def fcn_kernel(expression, input_shape: tuple, constants: dict):
    """(the Kernel computing Fcn's output for `expression`, an Expression the evaluator
    accepted, on an input of `input_shape` with parameter values `constants`; the
    translation as a plain function of the same arguments), or None if the translation
    does not cover the expression.

    The kernel's function is the evaluator in Python (the normal mode: its values and
    its errors) and the translation when numba compiles it (`jitable(compiled=...)`)."""
    translator = _Translator(input_shape, constants)
    try:
        body = translator.part(ast.parse(expression.text.strip(), mode="eval").body)
    except (_Uncovered, SyntaxError, RecursionError, ValueError, OverflowError):
        return None
    value = body.number()
    result = f"float({value})" if body.shape == () else f"{value} * 1.0"   # a new float array
    args = "t, u, x, d" + "".join(f", p{i}" for i in range(len(translator.params)))
    params = "(" + "".join(f"p{i}, " for i in range(len(translator.params))) + ")"
    source = (f"def translated({args}):\n"
              f"    u0 = u[0]\n"
              f"    return {result}\n\n\n"
              f"def evaluated({args}):\n"
              f"    return evaluate(EXPRESSION, NAMES, t, u, {params})\n\n\n"
              f"def fcn({args}):\n"
              f"    return evaluated({args})\n")
    names = tuple(translator.params)
    key = hashlib.sha256(repr((source, expression.text, names)).encode()).hexdigest()[:16]
    if key not in _made:
        # a translation Python cannot compile (a sum of 250 terms nests 250 parentheses,
        # beyond its parser) leaves the expression to the evaluator
        try:
            _made[key] = _make(f"blocks_fcn_{key}", source, expression, names)
        except (SyntaxError, RecursionError, MemoryError, ValueError):
            return None
    function, translated = _made[key]
    values = [constants[name] for name in names]
    kernel = Kernel(function, *[v if isinstance(v, float) else np.asarray(v, dtype=float)
                                for v in values])
    return kernel, translated


def _make(name, source, expression, names):
    """The functions of `source` (written by the translator alone) in a module of its
    own, which numba's disk cache can name in a later process: `evaluated`, made known
    to numba as `translated`, and `fcn` calling it."""
    module = types.ModuleType(name)
    module.__dict__.update(np=np, INF=math.inf, F_power=F_power, F_clip=F_clip,
                           F_number=F_number, F_int=F_int, evaluate=_evaluate,
                           EXPRESSION=expression,
                           NAMES=names)
    # not "<blocksim ...": the engine's failure diagnosis looks for its own code's frames
    filename = f"<Fcn kernel {name}>"
    exec(compile(source, filename, "exec", dont_inherit=True), module.__dict__)  # noqa: S102 - own code
    jitable(module.evaluated, compiled=module.translated)
    sys.modules[name] = module
    return module.fcn, module.translated
