"""The members of a study: a grid's Cartesian product, Monte Carlo draws, or both.

A member is a dict of parameter overrides, in the names `--set` takes (`K_h`,
`human.stiffness`, `hydraulics/j2.valve_leakage`). Draws come from
`numpy.random.SeedSequence(seed)`, one child sequence per sampled parameter in the order
given, so the same seed gives the same members on any machine and worker count.
"""

from __future__ import annotations

import itertools
import math

import numpy as np

from ..errors import BlocksimError
from ..files.expressions import Expression, ExpressionError

MAX_MEMBERS = 1_000_000


class StudyError(BlocksimError):
    """A study that cannot be set up: a bad grid, sample, metric or source."""


class Distribution:
    """One sampled parameter's law; `draw(rng, n)` gives n values."""

    def __init__(self, name, args, draw):
        self.name, self.args, self._draw = name, args, draw

    def draw(self, rng, n):
        return self._draw(rng, n)

    def __repr__(self):
        return f"{self.name}({', '.join(map(repr, self.args))})"


def _law(name, check, draw):
    def make(*args):
        args = [np.asarray(a, dtype=float) if name == "choice" else float(a) for a in args]
        check(*args)
        return Distribution(name, [a.tolist() if name == "choice" else a for a in args],
                            lambda rng, n: draw(rng, n, *args))
    return make


def _need(ok, message):
    if not ok:
        raise ExpressionError(message)


LAWS = {
    "uniform": _law("uniform", lambda lo, hi: _need(hi > lo, "uniform(low, high) needs high > low"),
                    lambda rng, n, lo, hi: rng.uniform(lo, hi, n)),
    "normal": _law("normal",
                   lambda mu, sigma: _need(sigma >= 0, "normal(mean, std) needs std >= 0"),
                   lambda rng, n, mu, sigma: rng.normal(mu, sigma, n)),
    "lognormal": _law("lognormal",
                      lambda mu, sigma: _need(sigma >= 0, "lognormal(mu, sigma) needs sigma >= 0"),
                      lambda rng, n, mu, sigma: rng.lognormal(mu, sigma, n)),
    "loguniform": _law("loguniform",
                       lambda lo, hi: _need(0 < lo < hi,
                                            "loguniform(low, high) needs 0 < low < high"),
                       lambda rng, n, lo, hi: np.exp(rng.uniform(np.log(lo), np.log(hi), n))),
    "choice": _law("choice",
                   lambda values: _need(np.ndim(values) == 1 and len(values) > 0,
                                        "choice([...]) needs a non-empty list of numbers"),
                   lambda rng, n, values: rng.choice(values, n)),
}


def distribution(name, text) -> Distribution:
    """'uniform(100, 2000)' → a Distribution (read by the restricted evaluator)."""
    try:
        law = Expression(text, functions=LAWS)({})
    except ExpressionError as exc:
        raise StudyError(f"sample '{name}': {exc}") from None
    if not isinstance(law, Distribution):
        raise StudyError(f"sample '{name}': expected one of {', '.join(LAWS)}(...), got {text!r}")
    return law


def grid_values(name, values) -> list:
    """A grid entry's values as a list: a list, a range, or 'start:stop:count' (evenly
    spaced, both ends included; whole numbers stay whole, so '1:50:50' gives seeds 1..50)."""
    if isinstance(values, str) and values.count(":") == 2:
        try:
            start, stop, count = (float(v) for v in values.split(":"))
        except ValueError:
            raise StudyError(f"grid '{name}': expected start:stop:count, got {values!r}") from None
        if not (math.isfinite(start) and math.isfinite(stop)):
            raise StudyError(f"grid '{name}': start and stop in {values!r} must be finite numbers")
        if not math.isfinite(count) or count < 1 or count != int(count):
            raise StudyError(f"grid '{name}': the count in {values!r} must be a whole number >= 1")
        if count > MAX_MEMBERS:
            raise StudyError(f"grid '{name}': {int(count)} values in {values!r} are too many "
                             f"(a study has at most {MAX_MEMBERS} members)")
        values = np.linspace(start, stop, int(count))
        whole = all(v == int(v) for v in (start, stop, *values))
        return [int(v) for v in values] if whole else values.tolist()
    if isinstance(values, (str, bytes)) or not hasattr(values, "__iter__"):
        raise StudyError(f"grid '{name}': expected a list of values, got {values!r}")
    values = list(values)
    if not values:
        raise StudyError(f"grid '{name}': the list of values is empty")
    return [v.item() if isinstance(v, np.generic) else v for v in values]


def members(grid=None, samples=None, n=None, seed=None) -> list[dict]:
    """Every member's overrides: the grid's product, each point with the n draws."""
    grid = {k: grid_values(k, v) for k, v in (grid or {}).items()}
    samples = dict(samples or {})
    if samples and not _whole(n, 1):
        raise StudyError(f"samples need n, the number of draws (a whole number >= 1), got {n!r}")
    if n is not None and not samples:
        raise StudyError("n is the number of Monte Carlo draws, but no samples are given")
    if seed is not None and not _whole(seed, 0):
        raise StudyError(f"seed must be a whole number >= 0, got {seed!r}")
    both = set(grid) & set(samples)
    if both:
        raise StudyError(f"{sorted(both)} both in the grid and in the samples")
    # Python's integers: numpy's int64 product wraps at 2**64 (to 0, and the check passes)
    size = math.prod(len(v) for v in grid.values()) * (int(n) if samples else 1)
    if size > MAX_MEMBERS:
        raise StudyError(f"a study of {size} members is too large (at most {MAX_MEMBERS})")
    draws = {}
    if samples:
        children = np.random.SeedSequence(seed).spawn(len(samples))
        for child, (name, law) in zip(children, samples.items()):
            law = law if isinstance(law, Distribution) else distribution(name, law)
            draws[name] = law.draw(np.random.default_rng(child), int(n)).tolist()
    points = [dict(zip(grid, combo)) for combo in itertools.product(*grid.values())]
    if not draws:
        return points
    return [{**point, **{k: v[i] for k, v in draws.items()}}
            for point in points for i in range(int(n))]


def _whole(value, low) -> bool:
    """A whole number >= low (an int, or a float with a whole value; never a bool)."""
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        return False
    return math.isfinite(value) and value == int(value) and value >= low
