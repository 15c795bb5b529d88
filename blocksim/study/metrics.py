"""Metrics: scalar summaries of a member's run, written as restricted expressions.

A logged signal is written `block.port` (`hydraulics/j2.p1` inside a subsystem), an
array with time along axis 0, e.g. `ptp(arm.tip[:, 2])`; `t` is the time vector (s).
Besides the evaluator's math functions: `max`, `min`, `ptp`, `mean`, `std`, `rms`,
`final` (the last value) and `at(signal, time)` (linear interpolation, s). A name with a
slash is read as a subsystem path, so write division by a signal with spaces: `a / b.out`.
Only scalars go into the study's table.
"""

from __future__ import annotations

import re
import threading

import numpy as np

from ..errors import ExpressionError, did_you_mean
from ..files.expressions import Expression
from .members import StudyError

SIGNAL = re.compile(r"(?<![\w.])([A-Za-z_]\w*(?:/[A-Za-z_]\w*)*)\.([A-Za-z_]\w*)")


class _RunTimes(threading.local):
    """The time vector of the run whose metrics are being evaluated (per thread)."""
    t = None


_TIMES = _RunTimes()


def _at(signal, time):
    t = _TIMES.t
    signal = np.asarray(signal, dtype=float)
    if signal.ndim == 0 or len(signal) != len(t):
        raise ExpressionError("at(signal, time) needs a signal with time along axis 0")
    flat = signal.reshape(len(t), -1)
    out = np.array([np.interp(float(time), t, flat[:, j]) for j in range(flat.shape[1])])
    return float(out[0]) if signal.ndim == 1 else out.reshape(signal.shape[1:])


def _rms(x):
    return float(np.sqrt(np.mean(np.square(x))))


BASE_FUNCTIONS = {"ptp": np.ptp, "std": np.std, "rms": _rms, "mean": np.mean,
                  "final": lambda x: np.asarray(x)[-1]}


class Metric:
    """One named metric; `signals` are the logged signals it reads."""

    def __init__(self, name, text):
        if not isinstance(text, str) or not text.strip():
            raise StudyError(f"metric '{name}': expected an expression, got {text!r}")
        self.name, self.text = name, text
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

    def __call__(self, result) -> float:
        env = {"t": result.t}
        for i, signal in enumerate(self.signals):
            if signal not in result:
                raise StudyError(f"metric '{self.name}': no logged signal '{signal}'."
                                 + did_you_mean(signal, result.names))
            env[f"_s{i}"] = result[signal]
        _TIMES.t = result.t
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


def metrics(spec) -> list[Metric]:
    """{'name': 'expression'} → [Metric]; checked before any member runs."""
    if not isinstance(spec, dict):
        raise StudyError(f"metrics: expected a mapping of name to expression, got {spec!r}")
    return [Metric(str(name), text) for name, text in spec.items()]
