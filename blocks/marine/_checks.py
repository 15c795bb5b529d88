"""Parameter checks shared by the marine modules.

Every message names the owner and the parameter, says what was expected and
what was found, e.g. ``ShipMotion: hs must be a finite number >= 0 (m), got -1``.
"""
from __future__ import annotations

import math
import numbers

import numpy as np


def number(owner, name, value, unit="", *, minimum=None, maximum=None,
           strict=False):
    """Return ``value`` as a float after checking it is finite and in range.

    ``strict`` makes the lower bound exclusive (> minimum instead of >=).
    """
    bound = []
    if minimum is not None:
        bound.append(f"{'>' if strict else '>='} {minimum:g}")
    if maximum is not None:
        bound.append(f"<= {maximum:g}")
    expected = "a finite number" + (" " + " and ".join(bound) if bound else "")
    expected += f" ({unit})" if unit else ""
    ok = isinstance(value, numbers.Real) and not isinstance(value, bool)
    if ok:
        value = float(value)
        ok = math.isfinite(value)
    if ok and minimum is not None:
        ok = value > minimum if strict else value >= minimum
    if ok and maximum is not None:
        ok = value <= maximum
    if not ok:
        raise ValueError(f"{owner}: {name} must be {expected}, got {value!r}")
    return value


def integer(owner, name, value, *, minimum=None, maximum=None):
    """Return ``value`` as an int after checking it is an integer in range."""
    bound = []
    if minimum is not None:
        bound.append(f">= {minimum}")
    if maximum is not None:
        bound.append(f"<= {maximum}")
    expected = "an integer" + (" " + " and ".join(bound) if bound else "")
    ok = isinstance(value, numbers.Integral) and not isinstance(value, bool)
    if ok and minimum is not None:
        ok = value >= minimum
    if ok and maximum is not None:
        ok = value <= maximum
    if not ok:
        raise ValueError(f"{owner}: {name} must be {expected}, got {value!r}")
    return int(value)


def choice(owner, name, value, choices):
    """Return the canonical spelling of ``value`` from ``choices``
    (case-insensitive for strings)."""
    for c in choices:
        if value == c or (isinstance(value, str) and value.upper() == c.upper()):
            return c
    raise ValueError(f"{owner}: {name} must be one of "
                     f"{', '.join(repr(c) for c in choices)}, got {value!r}")


def array(owner, name, value, *, ndim=1, min_len=1, increasing=False,
          minimum=None):
    """Return ``value`` as a finite float array with the given ndim."""
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{owner}: {name} must be an array of numbers, "
                         f"got {value!r}") from None
    if arr.ndim != ndim:
        raise ValueError(f"{owner}: {name} must be a {ndim}-D array, "
                         f"got shape {arr.shape}")
    if arr.shape[-1] < min_len:
        raise ValueError(f"{owner}: {name} must hold at least {min_len} "
                         f"values along its last axis, got {arr.shape[-1]}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{owner}: {name} must be finite, got a NaN or inf")
    if minimum is not None and np.any(arr < minimum):
        raise ValueError(f"{owner}: {name} must be >= {minimum:g}, "
                         f"got minimum {arr.min():g}")
    if increasing and np.any(np.diff(arr, axis=-1) <= 0):
        raise ValueError(f"{owner}: {name} must be strictly increasing")
    return arr
