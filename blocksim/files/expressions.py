"""A restricted expression evaluator for diagram files and the Fcn block.

Expressions are parsed with `ast` and checked against a whitelist: numbers, lists
(numpy arrays), arithmetic, comparisons, `and`/`or`/`not`, `a if c else b`, names
(parameters, `pi`, `e`, `inf`, `true`, `false`), calls of the math functions listed in
FUNCTIONS, and numeric subscripts of values (u[0], A[1, 2], v[1:3]). There are no
attributes, no other calls, no imports, no dunder names, no strings; size and nesting
are bounded. The checked tree is turned into nested Python closures and evaluated by
calling them: nothing is handed to eval or exec.
"""

from __future__ import annotations

import ast
import contextlib
import contextvars
import math
import operator

import numpy as np

from .. import limits
from ..errors import ExpressionError, ExpressionLimit, did_you_mean

MAX_LENGTH = limits.MAX_EXPRESSION_LENGTH
MAX_NODES = limits.MAX_EXPRESSION_NODES
MAX_DEPTH = limits.MAX_EXPRESSION_DEPTH
MAX_ELEMENTS = limits.MAX_ELEMENTS      # elements of any array an expression makes
MAX_WORK = limits.MAX_WORK              # operations of one array operation / one budget


# ---- bounded work: every array result is sized before it is allocated -----------------
_budget: contextvars.ContextVar = contextvars.ContextVar("blocksim_expression_budget", default=None)


@contextlib.contextmanager
def work_budget(total: int = MAX_WORK):
    """Bound the operations of all array expressions evaluated inside (e.g. one load)."""
    token = _budget.set([total])
    try:
        yield
    finally:
        _budget.reset(token)


def _charge(what: str, elements: int, work: int | None = None) -> None:
    """Refuse a result of more than MAX_ELEMENTS elements or an operation of more than
    MAX_WORK operations, and count the work against the current budget."""
    if elements > MAX_ELEMENTS:
        raise ExpressionLimit(f"{what} would make an array of {_big(elements)} elements "
                              f"(at most {MAX_ELEMENTS})")
    work = elements if work is None else work
    if work > MAX_WORK:
        raise ExpressionLimit(f"{what} needs about {work:.3g} operations (at most {MAX_WORK:.3g})")
    left = _budget.get()
    if left is not None:
        left[0] -= work
        if left[0] < 0:
            raise ExpressionLimit(f"the expressions need more than {MAX_WORK:.3g} operations "
                                  "in all; the limit bounds the work a file can ask for")


def _big(n: int) -> str:
    text = str(n)
    return text if len(text) <= 15 else f"about 10^{len(text) - 1}"


def _size(shape) -> int:
    return math.prod(int(n) for n in shape)


SMALL = 1_000   # arrays up to this size of the same shape go uncounted: hot paths stay fast


def _broadcast(what, *args) -> None:
    """Size (and charge) the element-wise result of `args` before it is computed."""
    shape = None
    for a in args:
        if type(a) is np.ndarray:
            if shape is None:
                shape = a.shape
            elif a.shape != shape:       # broadcasting may grow it: an outer product
                _charge(what, _size(np.broadcast_shapes(*(np.shape(x) for x in args))))
                return
    if shape is not None:
        n = math.prod(shape)
        if n > SMALL:
            _charge(what, n)


def _count(value, name) -> int:
    """A non-negative whole number of elements (3 and 3.0 both)."""
    if isinstance(value, bool) or np.ndim(value) != 0:
        raise ExpressionError(f"{name}() expects whole numbers, got {value!r}")
    x = float(value)
    if not math.isfinite(x) or x != int(x) or x < 0:
        raise ExpressionError(f"{name}() expects whole numbers >= 0, got {value!r}")
    return int(x)


def _shape(value, name) -> tuple:
    dims = value.tolist() if isinstance(value, np.ndarray) and value.ndim == 1 else value
    dims = dims if isinstance(dims, (list, tuple)) else [dims]
    shape = tuple(_count(n, name) for n in dims)
    if len(shape) > 32:
        raise ExpressionError(f"{name}() of {len(shape)} dimensions")
    return shape


def _filled(fill, name):
    def construct(shape):
        shape = _shape(shape, name)
        _charge(f"{name}()", _size(shape))
        return np.full(shape, fill)
    construct.__name__ = name
    return construct


def _eye(n, m=None):
    n = _count(n, "eye")
    m = n if m is None else _count(m, "eye")
    _charge("eye()", n * m)
    return np.eye(n, m)


def _linspace(a, b, n=50):
    n = _count(n, "linspace")
    _charge("linspace()", n)
    return np.linspace(a, b, n)


def _diag(v, k=0):
    k = _int(k)
    shape = np.shape(v)
    if len(shape) == 1:
        _charge("diag()", (shape[0] + abs(k)) ** 2)
    return np.diag(v, k)


def _matrix_product(what, a, b):
    """Size and work of dot/matmul of arrays of at most 2 dimensions."""
    sa, sb = np.shape(a), np.shape(b)
    if not sa or not sb:
        _broadcast(what, a, b)
        return
    if len(sa) > 2 or len(sb) > 2:
        raise ExpressionError(f"{what} of arrays of more than 2 dimensions is not supported")
    out = sa[:-1] + sb[1:]
    _charge(what, _size(out), _size(out) * sa[-1])


def _dot(a, b):
    _matrix_product("dot()", a, b)
    return np.dot(a, b)


def _matmul(a, b):
    _matrix_product("'@'", a, b)
    return operator.matmul(a, b)


def _square(fn, name):
    def apply(m, *rest):
        shape = np.shape(m)
        if len(shape) == 2 and shape[0] == shape[1]:
            _charge(f"{name}()", _size(shape), shape[0] ** 3)
        return fn(m, *rest)
    apply.__name__ = name
    return apply


def _joined(fn):
    def apply(*args):
        _charge(f"{fn.__name__}()", sum(int(np.size(a)) for a in _items(args)))
        return fn(*args)
    apply.__name__ = fn.__name__
    return apply


def _items(args):
    for a in args:
        if isinstance(a, (list, tuple)):
            yield from a
        else:
            yield a


def _reduce(fn, name):
    def wrapper(*args):
        if not args:
            raise ExpressionError(f"{name}() needs at least one argument")
        if len(args) == 1:
            return (np.min if name == "min" else np.max)(args[0])
        out = args[0]
        for a in args[1:]:
            out = fn(out, a)
        return out
    return wrapper


_ELEMENTWISE = {
    "sin": np.sin, "cos": np.cos, "tan": np.tan, "asin": np.arcsin, "acos": np.arccos,
    "atan": np.arctan, "atan2": np.arctan2, "sinh": np.sinh, "cosh": np.cosh, "tanh": np.tanh,
    "exp": np.exp, "log": np.log, "log10": np.log10, "log2": np.log2, "sqrt": np.sqrt,
    "abs": np.abs, "sign": np.sign, "floor": np.floor, "ceil": np.ceil, "round": np.round,
    "hypot": np.hypot, "mod": np.mod, "deg2rad": np.deg2rad, "rad2deg": np.rad2deg,
    "radians": np.deg2rad, "degrees": np.rad2deg, "clip": np.clip,
    "min": _reduce(np.minimum, "min"), "max": _reduce(np.maximum, "max"),
    "cross": np.cross,
}
# reductions and views: results no larger than their arguments
_SMALLER = {"sum": np.sum, "prod": np.prod, "mean": np.mean, "norm": np.linalg.norm,
            "transpose": np.transpose, "float": float, "int": int}

FUNCTIONS = {
    **_ELEMENTWISE, **_SMALLER,     # element-wise results are sized where they are called
    "dot": _dot, "inv": _square(np.linalg.inv, "inv"), "det": _square(np.linalg.det, "det"),
    "diag": _diag, "array": _joined(np.array), "hstack": _joined(np.hstack),
    "vstack": _joined(np.vstack), "zeros": _filled(0.0, "zeros"), "ones": _filled(1.0, "ones"),
    "eye": _eye, "linspace": _linspace,
}

CONSTANTS = {"pi": math.pi, "e": math.e, "inf": math.inf, "true": True, "false": False,
             "True": True, "False": False}

_BINOPS = {ast.Add: operator.add, ast.Sub: operator.sub, ast.Mult: operator.mul,
           ast.Div: operator.truediv, ast.FloorDiv: operator.floordiv, ast.Mod: operator.mod,
           ast.Pow: operator.pow, ast.MatMult: operator.matmul}
_UNARY = {ast.UAdd: operator.pos, ast.USub: operator.neg, ast.Not: operator.not_}
_COMPARE = {ast.Eq: operator.eq, ast.NotEq: operator.ne, ast.Lt: operator.lt,
            ast.LtE: operator.le, ast.Gt: operator.gt, ast.GtE: operator.ge}


class Unevaluated:
    """A file parameter whose value could not be computed (1 / a with a = 0): its error
    is raised where an expression reads it, so a parameter nothing uses is no error."""

    __slots__ = ("text", "error")

    def __init__(self, text, error: str):
        self.text, self.error = text, error

    def __repr__(self):
        return f"<not evaluated: {self.error}>"


class Expression:
    """A checked expression; `names` are the free names it reads.

    `Expression("k / m")(k=4.0, m=2.0)` → 2.0. `allowed` (optional) restricts the
    names it may read, so an unknown name is reported when the expression is made.
    `functions` (optional) adds named functions to FUNCTIONS for this expression.
    """

    def __init__(self, text, allowed=None, functions=None):
        if isinstance(text, bool) or not isinstance(text, (str, int, float)):
            raise ExpressionError(f"an expression must be text or a number, got {text!r}")
        self.text = str(text)
        if len(self.text) > MAX_LENGTH:
            raise ExpressionError(f"expression of {len(self.text)} characters is too long "
                                  f"(at most {MAX_LENGTH})")
        try:
            tree = ast.parse(self.text.strip(), mode="eval")
        except SyntaxError as exc:
            raise ExpressionError(f"invalid expression {self._short()}: {exc.msg}") from None
        except (RecursionError, MemoryError, ValueError):
            raise ExpressionError(f"expression {self._short()} is nested too deeply") from None
        count = sum(1 for _ in ast.walk(tree))
        if count > MAX_NODES:
            raise ExpressionError(f"expression {self._short()} has {count} parts "
                                  f"(at most {MAX_NODES})")
        self.names: set[str] = set()
        self._allowed = allowed
        self._functions = {**FUNCTIONS, **(functions or {})}
        self._fn = self._build(tree.body, 0)

    def _short(self):
        return repr(self.text if len(self.text) <= 60 else self.text[:57] + "...")

    def _refuse(self, what):
        raise ExpressionError(f"{what} is not allowed in expression {self._short()}")

    def _build(self, node, depth):
        if depth > MAX_DEPTH:
            raise ExpressionError(f"expression {self._short()} is nested too deeply")
        b = lambda n: self._build(n, depth + 1)  # noqa: E731
        if isinstance(node, ast.Constant):
            v = node.value
            if isinstance(v, bool) or not isinstance(v, (int, float)):
                self._refuse(f"the constant {v!r}")
            v = float(v)
            return lambda env: v
        if isinstance(node, ast.Name):
            return self._name(node.id)
        if isinstance(node, ast.BinOp):
            op = _BINOPS.get(type(node.op))
            if op is None:
                self._refuse(f"the operator {type(node.op).__name__}")
            left, right = b(node.left), b(node.right)
            if op is operator.pow:
                return lambda env: _power(left(env), right(env))
            if op is operator.matmul:
                return lambda env: _matmul(left(env), right(env))

            def binary(env):
                a, c = left(env), right(env)
                if type(a) is np.ndarray or type(c) is np.ndarray:
                    _broadcast("the operation", a, c)
                return op(a, c)
            return binary
        if isinstance(node, ast.UnaryOp):
            op = _UNARY.get(type(node.op))
            if op is None:
                self._refuse(f"the operator {type(node.op).__name__}")
            arg = b(node.operand)
            return lambda env: op(arg(env))
        if isinstance(node, ast.BoolOp):
            parts = [b(v) for v in node.values]
            if isinstance(node.op, ast.And):
                return lambda env: all(bool(p(env)) for p in parts)
            return lambda env: any(bool(p(env)) for p in parts)
        if isinstance(node, ast.Compare):
            ops = [_COMPARE.get(type(o)) for o in node.ops]
            if None in ops:
                self._refuse("the comparison 'in'/'is'")
            first, rest = b(node.left), [b(c) for c in node.comparators]

            def compare(env):
                a = first(env)
                result = True
                for op, c in zip(ops, rest):
                    bval = c(env)
                    _broadcast("the comparison", a, bval)
                    result = result & op(a, bval)
                    a = bval
                return result
            return compare
        if isinstance(node, ast.IfExp):
            test, yes, no = b(node.test), b(node.body), b(node.orelse)
            return lambda env: yes(env) if bool(test(env)) else no(env)
        if isinstance(node, (ast.List, ast.Tuple)):
            parts = [b(e) for e in node.elts]

            def array(env):
                items = [p(env) for p in parts]
                n = 0
                for v in items:
                    n += v.size if type(v) is np.ndarray else 1
                if n > SMALL:
                    _charge("the list", n)
                return np.array(items, dtype=float)
            return array
        if isinstance(node, ast.Call):
            return self._call(node, b)
        if isinstance(node, ast.Subscript):
            value, index = b(node.value), self._index(node.slice, b)
            return lambda env: _subscript(value(env), index(env))
        if isinstance(node, ast.Attribute):
            self._refuse(f"attribute access '.{node.attr}'")
        self._refuse(f"'{type(node).__name__}'")

    def _name(self, name):
        if name.startswith("__"):
            self._refuse(f"the name '{name}'")
        if name in CONSTANTS:
            value = CONSTANTS[name]
            return lambda env: value
        if self._allowed is not None and name not in self._allowed:
            raise ExpressionError(f"unknown name '{name}' in expression {self._short()}."
                                  + did_you_mean(name, list(self._allowed) + list(CONSTANTS)))
        self.names.add(name)

        def lookup(env):
            try:
                value = env[name]
            except KeyError:
                raise ExpressionError(f"unknown name '{name}' in expression {self._short()}."
                                      + did_you_mean(name, list(env) + list(CONSTANTS))) from None
            if type(value) is Unevaluated:
                raise ExpressionError(value.error)
            return value
        return lookup

    def _call(self, node, b):
        if not isinstance(node.func, ast.Name):
            self._refuse("calling anything but a named math function")
        name = node.func.id
        if name.startswith("__"):
            self._refuse(f"the name '{name}'")
        if name not in self._functions:
            raise ExpressionError(f"unknown function '{name}' in expression {self._short()}."
                                  + did_you_mean(name, self._functions))
        if node.keywords:
            self._refuse("keyword arguments")
        fn, args = self._functions[name], [b(a) for a in node.args]
        if any(isinstance(a, ast.Starred) for a in node.args):
            self._refuse("'*' arguments")

        if name in _ELEMENTWISE:
            what = f"{name}()"

            def call(env):
                values = [a(env) for a in args]
                try:
                    _broadcast(what, *values)
                    return fn(*values)
                except ExpressionError:
                    raise
                except (TypeError, ValueError, np.linalg.LinAlgError) as exc:
                    raise ExpressionError(f"{name}() in expression {self._short()}: "
                                          f"{exc}") from None
            return call

        def call(env):
            try:
                return fn(*[a(env) for a in args])
            except ExpressionError:
                raise
            except (TypeError, ValueError, np.linalg.LinAlgError) as exc:
                raise ExpressionError(f"{name}() in expression {self._short()}: {exc}") from None
        return call

    def _index(self, node, b):
        if isinstance(node, ast.Tuple):
            parts = [self._index(e, b) for e in node.elts]
            return lambda env: tuple(p(env) for p in parts)
        if isinstance(node, ast.Slice):
            lo, hi, st = (None if n is None else b(n) for n in (node.lower, node.upper, node.step))
            return lambda env: slice(*(None if f is None else _int(f(env))
                                       for f in (lo, hi, st)))
        inner = b(node)
        return lambda env: _int(inner(env))

    def __call__(self, env=None, **kwargs):
        """Evaluate with names from the mapping `env` and/or keyword arguments.

        numpy's floating-point warnings (overflow, invalid value, division by zero) are
        ExpressionErrors here."""
        with np.errstate(divide="raise", over="raise", invalid="raise", under="ignore"):
            return self.evaluate_raw(env, **kwargs)

    def evaluate_raw(self, env=None, **kwargs):
        """As calling it, but numpy's floating-point handling stays as the caller set it
        (np.errstate costs microseconds: for hot paths such as a block's outputs)."""
        if kwargs:
            env = {**(env or {}), **kwargs}
        try:
            return self._fn(env or {})
        except ExpressionError:
            raise
        except FloatingPointError as exc:   # numpy's overflow/invalid/divide, as an error
            raise ExpressionError(f"cannot evaluate {self._short()}: {exc}") from None
        except (ArithmeticError, TypeError, ValueError, IndexError, RuntimeError) as exc:
            raise ExpressionError(f"cannot evaluate {self._short()}: {type(exc).__name__}: "
                                  f"{exc}") from None
        except MemoryError:
            raise ExpressionError(f"cannot evaluate {self._short()}: out of memory") from None

    def __repr__(self):
        return f"Expression({self.text!r})"


def _power(a, b):
    if np.ndim(a) == 0 and np.ndim(b) == 0 and abs(float(b)) > 1e4 and abs(float(a)) > 1:
        raise ExpressionError(f"{float(a)!r} ** {float(b)!r} is too large")
    _broadcast("'**'", a, b)
    return np.power(a, b) if (np.ndim(a) or np.ndim(b)) else float(a) ** float(b)


def _int(v):
    if isinstance(v, bool) or np.ndim(v) != 0 or float(v) != int(v):
        raise ExpressionError(f"an index must be an integer, got {v!r}")
    return int(v)


def _subscript(value, index):
    if not isinstance(value, (np.ndarray, float, int, np.generic)):
        raise ExpressionError(f"cannot index a {type(value).__name__}")
    return np.asarray(value)[index]


def evaluate(text, env=None, allowed=None):
    """Evaluate one expression (or pass a number through) with names from `env`."""
    if isinstance(text, (int, float)) and not isinstance(text, bool):
        return float(text)
    return Expression(text, allowed)(env or {})
