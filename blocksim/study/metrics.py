"""Metrics: scalar summaries of a member's run, written as restricted expressions.

A logged signal is written `block.port` (`hydraulics/j2.p1` inside a subsystem), an
array with time along axis 0, e.g. `ptp(arm.tip[:, 2])`; `t` is the time vector (s).
A Scope's name (`y`, as `result["y"]` reads it) is written as a plain name, its log
with its own times. Besides the evaluator's math functions: `max`, `min`, `ptp`, `mean`,
`std`, `rms`, `final` (the last value) and `at(signal, time)` (linear interpolation, s).
A name with a slash is read as a subsystem path, so write division by a signal with
spaces: `a / b.out`. Only scalars go into the study's table.
"""

from __future__ import annotations

import re
import threading

import numpy as np

from ..errors import ExpressionError, did_you_mean
from ..files.expressions import Expression
from .members import StudyError

SIGNAL = re.compile(r"(?<![\w.])([A-Za-z_]\w*(?:/[A-Za-z_]\w*)*)\.([A-Za-z_]\w*)")


RESERVED = ("status", "error", "wall_time", "member")   # the table's own columns
SHOWN = 12          # signal names an unknown-name error lists


class _RunTimes(threading.local):
    """The time vectors of the signals a metric reads, of the run whose metrics are being
    evaluated (per thread): `at()` takes the one as long as its signal."""
    t = None


_TIMES = _RunTimes()


def _at(signal, time):
    signal = np.asarray(signal, dtype=float)
    times = [t for t in _TIMES.t if signal.ndim and len(t) == len(signal)]
    if not times:
        raise ExpressionError("at(signal, time) needs a signal with time along axis 0")
    if any(len(u) != len(times[0]) or np.any(u != times[0]) for u in times[1:]):
        raise ExpressionError("at(signal, time): signals of the same length have other "
                              "times (a decimated Scope): at() cannot tell which is meant")
    t = times[0]
    flat = signal.reshape(len(t), -1)
    out = np.array([np.interp(float(time), t, flat[:, j]) for j in range(flat.shape[1])])
    return float(out[0]) if signal.ndim == 1 else out.reshape(signal.shape[1:])


def _rms(x):
    return float(np.sqrt(np.mean(np.square(x))))


BASE_FUNCTIONS = {"ptp": np.ptp, "std": np.std, "rms": _rms, "mean": np.mean,
                  "final": lambda x: np.asarray(x)[-1]}


class Metric:
    """One named metric; `signals` are the logged signals it reads."""

    def __init__(self, name, text, unit=""):
        if not isinstance(name, str) or not name.strip():
            raise StudyError(f"metrics: a metric's name must be text, got {name!r}")
        if name in RESERVED:
            raise StudyError(f"metric '{name}': the name is one of the table's own columns "
                             f"({', '.join(RESERVED)}); choose another")
        if not isinstance(text, str) or not text.strip():
            raise StudyError(f"metric '{name}': expected an expression, got {text!r}")
        if not isinstance(unit, str):
            raise StudyError(f"metric '{name}': its unit must be text, got {unit!r}")
        self.name, self.text, self.unit = name, text, unit
        self.signals: list[str] = []

        def replace(match):
            signal = f"{match.group(1)}.{match.group(2)}"
            if signal not in self.signals:
                self.signals.append(signal)
            return f"_s{self.signals.index(signal)}"
        try:
            self._expr = Expression(SIGNAL.sub(replace, text),
                                    functions={**BASE_FUNCTIONS, "at": _at})
        except ExpressionError as exc:
            raise StudyError(f"metric '{name}': {exc}") from None
        # other names are Scope names (result["y"]): the env holds them under their own
        self.names = sorted(n for n in self._expr.names
                            if n != "t" and not (n.startswith("_s") and n[2:].isdigit()))
        self.signals += [n for n in self.names if n not in self.signals]

    def _key(self, signal):
        return f"_s{self.signals.index(signal)}" if signal not in self.names else signal

    def check(self, available, unlogged=()) -> None:
        """Refuse a metric that reads a name no member's result will hold; `available`:
        the logged signals and Scope names of the compiled diagram, `unlogged` its other
        signals."""
        available = list(available)
        for signal in self.signals:
            if signal in unlogged:
                raise StudyError(f"metric '{self.name}': signal '{signal}' is not logged: add "
                                 f"it to the diagram's log: (or give the run option log). "
                                 + names_hint(available))
            if signal not in available:
                close = did_you_mean(signal, available)
                raise StudyError(f"metric '{self.name}': no logged signal or Scope '{signal}'."
                                 + (close if close.startswith(" Did") else "") + " "
                                 + names_hint(available))

    def __call__(self, result) -> float:
        env = {"t": result.t}
        times = [result.t]
        for signal in self.signals:
            if signal not in result:
                raise StudyError(f"metric '{self.name}': no logged signal or Scope '{signal}'."
                                 + did_you_mean(signal, result.names))
            env[self._key(signal)] = result[signal]
            times.append(result.time_of(signal))
        _TIMES.t = times
        try:
            value = self._expr(env)
        except ExpressionError as exc:
            raise StudyError(f"metric '{self.name}' ({self.text}): {exc}") from None
        finally:
            _TIMES.t = None
        if np.ndim(value) != 0:
            raise StudyError(f"metric '{self.name}' ({self.text}) gave an array of shape "
                             f"{np.shape(value)}; only scalars go in the table (index it)")
        return float(value)


def names_hint(available) -> str:
    """'The logged signals and Scopes: a.out, b.out, ... (and N more)'."""
    shown = ", ".join(available[:SHOWN]) + (f" and {len(available) - SHOWN} more"
                                            if len(available) > SHOWN else "")
    return f"The logged signals and Scopes: {shown or '(none)'}."


def available_names(model, log=None) -> tuple[list[str], set[str]]:
    """What a run of `model` records under `log` (None: the diagram's log, else every
    signal): the signals by name and alias, then the Scope names; and the names of the
    signals it does not record."""
    names = log if log is not None else (model.diagram.log or None)
    if names is None:
        chosen = [s.name for s in model.signals]
    else:
        chosen = list(dict.fromkeys(model.signal(n).name for n in names))
    aliases = [a for a, target in model.aliases.items() if target in chosen]
    logged = chosen + aliases + [name for _, name, _, _ in model.log_requests]
    return logged, set(model.signal_index) - set(logged)


def metrics(spec) -> list[Metric]:
    """{'name': 'expression' or {'expression': ..., 'unit': ...}} → [Metric]."""
    if not isinstance(spec, dict):
        raise StudyError(f"metrics: expected a mapping of name to expression, got {spec!r}")
    out = []
    for name, entry in spec.items():
        if isinstance(entry, dict):
            extra = set(entry) - {"expression", "unit"}
            if extra or "expression" not in entry:
                raise StudyError(f"metric '{name}': expected an expression or "
                                 f"{{expression: ..., unit: ...}}, got keys {sorted(entry)}")
            out.append(Metric(name, entry["expression"], entry.get("unit", "")))
        else:
            out.append(Metric(name, entry))
    return out
