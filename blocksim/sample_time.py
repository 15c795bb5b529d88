"""Sample times as Simulink has them: `(period, offset)` in seconds.

period 0 is continuous (every minor and major step), inf is constant (once, at
initialisation), -1 is inherited (from the blocks that drive it), > 0 is discrete with
hits at t = n·period + offset, computed from the integer n, never accumulated.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from .errors import ParameterError, SampleTimeError


@dataclass(frozen=True)
class SampleTime:
    """A block's rate: `period` (s; 0 continuous, inf constant, -1 inherited), `offset` (s)."""

    period: float
    offset: float = 0.0

    @property
    def is_continuous(self) -> bool:
        return self.period == 0.0

    @property
    def is_constant(self) -> bool:
        return math.isinf(self.period)

    @property
    def is_inherited(self) -> bool:
        return self.period < 0.0

    @property
    def is_discrete(self) -> bool:
        return 0.0 < self.period < math.inf

    def __str__(self):
        if self.is_continuous:
            return "continuous"
        if self.is_constant:
            return "constant"
        if self.is_inherited:
            return "inherited"
        return f"discrete {self.period:g} s" + (f" offset {self.offset:g} s" if self.offset else "")

    def hit_index(self, t: float) -> float:
        """(t − offset)/period: an integer exactly at a hit."""
        return (t - self.offset) / self.period

    def is_hit(self, t: float) -> bool:
        r = self.hit_index(t)
        return abs(r - round(r)) <= 1e-9 * max(1.0, abs(r))

    def time_of(self, n: int) -> float:
        """The n-th hit time, n·period + offset."""
        return n * self.period + self.offset

    def next_index(self, t: float) -> int:
        """The index of the first hit at or after t."""
        r = self.hit_index(t)
        n = math.ceil(r)
        if n - r > 1.0 - 1e-9 * max(1.0, abs(r)):  # t sits on hit n-1 up to rounding
            n -= 1
        return n


# The smallest discrete period (s): hit times and the fundamental step are exact
# fractions of denominator up to 1e9 (fundamental_step), so a shorter period would round
# to no step at all; a subnormal one (1e-320) is no period anyone means.
MIN_PERIOD = 1e-9


def check_period(period: float) -> None:
    """ValueError unless a discrete period is at least MIN_PERIOD."""
    if 0.0 < period < MIN_PERIOD:
        raise ValueError(f"period {period:g} s is below the smallest period, "
                         f"{MIN_PERIOD:g} s")


CONTINUOUS = SampleTime(0.0)
CONSTANT = SampleTime(math.inf)
INHERITED = SampleTime(-1.0)


def parse_sample_time(value) -> SampleTime:
    """A SampleTime from a number, a `[period, offset]` pair or a SampleTime (ValueError)."""
    if isinstance(value, SampleTime):
        st = value
    else:
        try:
            if isinstance(value, (list, tuple, np.ndarray)):
                if len(value) != 2:
                    raise ValueError
                st = SampleTime(float(value[0]), float(value[1]))
            else:
                if isinstance(value, (bool, str)):
                    raise ValueError
                st = SampleTime(float(value))
        except (TypeError, ValueError):
            raise ValueError(f"expects a period in s or [period, offset], got {value!r}") from None
    if math.isnan(st.period) or math.isnan(st.offset):
        raise ValueError(f"expects a period in s or [period, offset], got {value!r}")
    if st.period < 0 and st.period != -1.0:
        raise ValueError(f"must be > 0 (discrete), 0 (continuous), inf (constant) or "
                         f"-1 (inherited), got period {st.period}")
    check_period(st.period)
    if st.is_discrete and not (0.0 <= st.offset < st.period):
        raise ValueError(f"offset must satisfy 0 <= offset < period, got offset {st.offset} "
                         f"with period {st.period}")
    return st


def as_sample_time(value, owner: str = "block", name: str = "sample_time") -> SampleTime:
    """parse_sample_time, with a ParameterError naming the block type and parameter."""
    try:
        return parse_sample_time(value)
    except ValueError as exc:
        raise ParameterError(f"{owner}: parameter '{name}' {exc}") from None


def _fraction(x: float) -> Fraction:
    return Fraction(x).limit_denominator(10**9)


def fundamental_step(periods) -> float:
    """The greatest common divisor of discrete periods and offsets (s)."""
    fracs = [_fraction(p) for p in periods if p > 0]
    if not fracs:
        raise SampleTimeError("no discrete rates to derive a step from")
    g = fracs[0]
    for f in fracs[1:]:
        g = Fraction(math.gcd(g.numerator * f.denominator, f.numerator * g.denominator),
                     g.denominator * f.denominator)
    return float(g)


def check_multiple(value: float, step: float, what: str):
    """Raise SampleTimeError unless `value` is an integer multiple of `step`."""
    if value == 0.0:
        return
    r = value / step
    if abs(r - round(r)) > 1e-9 * max(1.0, r):
        raise SampleTimeError(f"{what} {value:g} s is not an integer multiple of the "
                              f"fixed step {step:g} s; choose dt so that it divides every "
                              f"sample time")
