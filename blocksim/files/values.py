"""Values from a diagram file, read as numbers/arrays (expressions) or as plain data.

`evaluate(raw, env)` turns a number, an expression string or a (nested) list of them
into a float or a numpy array, through the restricted evaluator only. `plain(raw)`
turns the loader's Map/Seq back into dicts and lists (strings stay strings).
"""

from __future__ import annotations

import functools

import numpy as np

from ..errors import ExpressionError
from .expressions import Expression
from ..limits import MAX_ELEMENTS as MAX_ITEMS  # scalars a literal list may hold

MAX_NDIM = 32   # numpy's own limit on dimensions


def evaluate(raw, env: dict):
    """A number, bool, expression text or nested list of them → float/bool/ndarray."""
    value = _evaluate(raw, env, [0])
    if isinstance(value, (np.generic, np.ndarray)) and np.ndim(value) == 0:
        return bool(value) if isinstance(value, np.bool_) else float(value)
    return value


def _evaluate(raw, env, count):
    count[0] += 1
    if count[0] > MAX_ITEMS:
        raise ExpressionError(f"a list of more than {MAX_ITEMS} values is too large")
    if isinstance(raw, bool) or raw is None:
        return raw
    if isinstance(raw, int):
        try:
            return float(raw)
        except OverflowError:
            raise ExpressionError(f"the number {_short(raw)} is too large") from None
    if isinstance(raw, float):
        return raw
    if isinstance(raw, str):
        return _expression(raw, frozenset(env))(env)
    if isinstance(raw, (list, tuple)):
        items = [_evaluate(v, env, count) for v in raw]
        if any(isinstance(v, bool) or v is None for v in items):
            raise ExpressionError(f"an array must hold numbers only, got {_short(list(raw))}")
        if any(np.ndim(v) >= MAX_NDIM for v in items):
            raise ExpressionError(f"an array of more than {MAX_NDIM} dimensions")
        try:
            return np.array(items, dtype=float)
        except ValueError:
            raise ExpressionError(f"the rows of {_short(list(raw))} differ in length") from None
    if isinstance(raw, dict):
        raise ExpressionError("expected a number, an array or an expression, got a mapping")
    raise ExpressionError(f"expected a number, an array or an expression, got {_short(raw)}")


@functools.lru_cache(maxsize=4096)
def _expression(text: str, names: frozenset) -> Expression:
    """The checked expression of `text` reading only `names`, made once per process (a
    study's members load the same file: the flagship's ~300 expressions each time)."""
    return Expression(text, allowed=set(names))


def plain(raw, _count=None):
    """Map/Seq → dict/list recursively (shared YAML aliases are copied, with a size bound)."""
    count = _count if _count is not None else [0]
    count[0] += 1
    if count[0] > MAX_ITEMS:
        raise ExpressionError(f"a data value of more than {MAX_ITEMS} items is too large")
    if isinstance(raw, dict):
        return {k: plain(v, count) for k, v in raw.items()}
    if isinstance(raw, list):
        return [plain(v, count) for v in raw]
    return raw


def _short(value) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def describe_value(value) -> str:
    """A short description of a value read from a file, for error messages."""
    if isinstance(value, dict):
        return "a mapping"
    if isinstance(value, list):
        return "a list"
    text = repr(value)
    return text if len(text) <= 50 else text[:47] + "..."
