"""Typed block parameters: declared once on the class, checked at construction.

A block class lists its parameters as class attributes::

    class Gain(Block):
        gain = Param(Array(), 1.0, "multiplier", unit="out/in")

The declaration is data: the constructor binds and checks arguments from it, the
YAML loader decides from the kind whether a value is an expression (Number, Array),
a literal (Text, Flag) or structured data (Data, Ref), and the block reference and
`blocksim blocks` print it.
"""

from __future__ import annotations

import numbers

import numpy as np


class _Required:
    def __repr__(self):
        return "REQUIRED"


REQUIRED = _Required()


class Kind:
    """How a parameter's value is read and checked. `convert` raises ValueError."""

    evaluated = False  # True: a text value in a diagram file is an expression
    values_evaluated = False  # True: so is each text value of a mapping (Data)

    def convert(self, value):
        return value

    def describe(self) -> str:
        return type(self).__name__.lower()


class Number(Kind):
    """A real scalar, optionally bounded; `integer=True` for counts."""

    evaluated = True

    def __init__(self, min=None, max=None, integer=False, min_exclusive=False, optional=False):
        self.min, self.max, self.integer, self.min_exclusive = min, max, integer, min_exclusive
        self.optional = optional  # None allowed ("not given")

    def convert(self, value):
        if value is None and self.optional:
            return None
        if isinstance(value, bool) or not isinstance(value, (numbers.Real, np.ndarray, np.generic)):
            raise ValueError(f"expected a number, got {value!r}")
        arr = np.asarray(value)
        if arr.shape != () and arr.size != 1:
            raise ValueError(f"expected a scalar, got an array of shape {arr.shape}")
        x = float(arr.reshape(()))
        if not np.isfinite(x):
            raise ValueError(f"expected a finite number, got {x}")
        if self.integer:
            if x != int(x):
                raise ValueError(f"expected an integer, got {x}")
            x = int(x)
        if self.min is not None and (x < self.min or (self.min_exclusive and x == self.min)):
            rel = ">" if self.min_exclusive else ">="
            raise ValueError(f"must be {rel} {self.min}, got {x}")
        if self.max is not None and x > self.max:
            raise ValueError(f"must be <= {self.max}, got {x}")
        return x

    def describe(self):
        text = "integer" if self.integer else "number"
        if self.min is not None:
            text += f" {'>' if self.min_exclusive else '>='} {self.min}"
        if self.max is not None:
            text += f" <= {self.max}"
        return text


class Array(Kind):
    """A real array (a scalar is a 0-d array); optional `ndim` or exact `shape`."""

    evaluated = True

    def __init__(self, ndim=None, shape=None, allow_empty=True, finite=True):
        self.ndim, self.shape, self.allow_empty = ndim, shape, allow_empty
        self.finite = finite  # False: ±inf allowed (limits), NaN never

    def convert(self, value):
        if isinstance(value, bool) or isinstance(value, str):
            raise ValueError(f"expected a number or an array of numbers, got {value!r}")
        try:
            arr = np.array(value, dtype=float)
        except (TypeError, ValueError):
            raise ValueError(f"expected a number or an array of numbers, got {value!r}") from None
        if arr.ndim > 8:
            raise ValueError(f"expected an array of at most 8 dimensions, got {arr.ndim}")
        if np.any(np.isnan(arr)) or (self.finite and not np.all(np.isfinite(arr))):
            raise ValueError(f"expected {'finite ' if self.finite else ''}numbers, got {value!r}")
        if self.ndim is not None:
            if isinstance(self.ndim, tuple):
                if arr.ndim not in self.ndim:
                    raise ValueError(f"expected an array of {' or '.join(map(str, self.ndim))} "
                                     f"dimensions, got shape {arr.shape}")
            elif arr.ndim < self.ndim:
                arr = arr.reshape((1,) * (self.ndim - arr.ndim) + arr.shape)
            elif arr.ndim != self.ndim:
                raise ValueError(f"expected an array of {self.ndim} dimensions, "
                                 f"got shape {arr.shape}")
        if self.shape is not None and arr.shape != tuple(self.shape):
            raise ValueError(f"expected shape {tuple(self.shape)}, got shape {arr.shape}")
        if not self.allow_empty and arr.size == 0:
            raise ValueError("expected at least one element, got an empty array")
        arr.setflags(write=False)
        return arr

    def describe(self):
        if self.shape is not None:
            return f"array of shape {tuple(self.shape)}"
        if self.ndim == 1:
            return "vector"
        if self.ndim == 2:
            return "matrix"
        return "number or array"


class Text(Kind):
    """A string, optionally one of `choices` (matched exactly)."""

    def __init__(self, choices=None):
        self.choices = tuple(choices) if choices else None

    def convert(self, value):
        if not isinstance(value, str):
            raise ValueError(f"expected a string, got {value!r}")
        if self.choices and value not in self.choices:
            from .errors import did_you_mean
            raise ValueError(f"expected one of {', '.join(map(repr, self.choices))}, got {value!r}."
                             + did_you_mean(value, self.choices).replace(" Valid names:", ""))
        return value

    def describe(self):
        return "one of " + ", ".join(self.choices) if self.choices else "string"


class FilePath(Text):
    """A file name; a diagram file's loader resolves it relative to that file."""

    def __init__(self, optional=False):
        super().__init__()
        self.optional = optional

    def convert(self, value):
        if value is None and self.optional:
            return None
        if hasattr(value, "__fspath__"):
            value = str(value)
        return super().convert(value)

    def describe(self):
        return "file path"


class Flag(Kind):
    """A boolean."""

    def convert(self, value):
        if isinstance(value, (bool, np.bool_)):
            return bool(value)
        if isinstance(value, numbers.Integral) and value in (0, 1):
            return bool(value)
        raise ValueError(f"expected true or false, got {value!r}")

    def describe(self):
        return "true/false"


class Function(Kind):
    """A Python callable (for the Python API only: files cannot hold code)."""

    def __init__(self, optional=True):
        self.optional = optional

    def convert(self, value):
        if value is None and self.optional:
            return None
        if not callable(value):
            raise ValueError(f"expected a callable, got {value!r}")
        return value

    def describe(self):
        return "callable"


class Data(Kind):
    """Structured data (lists, mappings) taken as given; `check` may validate it.
    values_evaluated=True: a mapping whose values a diagram file may write as
    expressions of its parameters (an FMU's parameters: {k: 2 * k0})."""

    def __init__(self, check=None, description="data", values_evaluated=False):
        self.check, self.description = check, description
        self.values_evaluated = values_evaluated

    def convert(self, value):
        return self.check(value) if self.check else value

    def describe(self):
        return self.description


class Ref(Kind):
    """A shared object (a SerialArm, a table) given by name in a diagram file's `objects:`."""

    def __init__(self, cls=None, optional=False):
        self.cls, self.optional = cls, optional

    def convert(self, value):
        if value is None and self.optional:
            return None
        if self.cls is not None and not isinstance(value, self.cls):
            raise ValueError(f"expected a {self.cls.__name__}, got {type(value).__name__}")
        return value

    def describe(self):
        return f"object ({self.cls.__name__})" if self.cls else "object"


class DiagramParameters(Kind):
    """The parameters of the diagram file a block sits in (names → values), filled in by
    the loader for a block that reads them by name (Fcn's expression); never written in
    a file, so `--set NAME=...` reaches the block. Through the Python API: a mapping."""

    def convert(self, value):
        if not isinstance(value, dict):
            raise ValueError(f"expected a mapping of names to values, got {value!r}")
        return dict(value)

    def describe(self):
        return "mapping (the file's parameters)"


class Rate(Kind):
    """A sample time: a period in s, or [period, offset] (0 continuous, -1 inherited)."""

    evaluated = True

    def convert(self, value):
        from .sample_time import parse_sample_time
        return parse_sample_time(value)

    def describe(self):
        return "sample time [s] or [period, offset]"


class Param:
    """A declared block parameter: its kind, default, one-line doc and SI unit."""

    def __init__(self, kind: Kind, default=REQUIRED, doc: str = "", unit: str = ""):
        self.kind = kind if isinstance(kind, Kind) else kind()
        self.default = default
        self.doc = doc
        self.unit = unit
        self.name = None

    def __set_name__(self, owner, name):
        self.name = name

    @property
    def required(self) -> bool:
        return self.default is REQUIRED

    def convert(self, value, owner: str):
        """Check and convert `value`; a ParameterError names `owner` and the parameter."""
        from .errors import ParameterError
        try:
            return self.kind.convert(value)
        except (ValueError, TypeError) as exc:
            raise ParameterError(f"{owner}: parameter '{self.name}' {exc}") from None

    def describe(self) -> str:
        unit = f" [{self.unit}]" if self.unit else ""
        default = "" if self.required else f" (default {_short(self.default)})"
        return f"{self.name}: {self.kind.describe()}{unit}{default} — {self.doc}"


def _short(value) -> str:
    text = repr(value.tolist()) if isinstance(value, np.ndarray) else repr(value)
    return text if len(text) <= 40 else text[:37] + "..."
