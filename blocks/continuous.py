"""Continuous-time blocks with states (Simulink's Continuous library)."""

from __future__ import annotations

import numpy as np

from blocksim import Array, Block, Param, Text

RESETS = ("none", "rising", "falling", "either")


class Integrator(Block):
    """out = x0 + ∫ in dt, optionally limited to [lower, upper] and reset by a trigger.

    Limits: hitting a limit is located by a zero crossing and the state clamped; while
    at a limit an input pushing outward integrates nothing. Reset: an input `reset`
    whose zero crossing in the chosen direction sets the state back to x0.
    """

    x0 = Param(Array(), 0.0, "initial condition (broadcast to the input's shape)", unit="∫in·dt")
    upper = Param(Array(finite=False), np.inf, "upper limit of the state", unit="∫in·dt")
    lower = Param(Array(finite=False), -np.inf, "lower limit of the state", unit="∫in·dt")
    reset = Param(Text(RESETS), "none", "external reset: none, rising, falling or either")

    def check(self):
        if np.any(self.lower > self.upper):
            self.fail("lower", f"must not exceed 'upper' ({self.upper.tolist()}), "
                               f"got {self.lower.tolist()}")
        if np.any(self.x0 > self.upper) or np.any(self.x0 < self.lower):
            self.fail("x0", f"must lie within [lower, upper], got {self.x0.tolist()}")
        self._limited = bool(np.any(np.isfinite(self.upper)) or np.any(np.isfinite(self.lower)))

    def setup(self):
        self.add_input("in")
        if self.reset != "none":
            self.add_input("reset", doc="trigger: a zero crossing resets the state to x0")
        shape = None if self.x0.ndim == 0 else self.x0.shape
        self.add_continuous_state(self.x0, shape=shape or "in")
        # a scalar x0 takes the input's shape; in a loop of unknown shapes it is scalar
        self.add_output("out", shape=shape or (lambda shapes: shapes.get("in", ())),
                        feedthrough=False)
        zc = []
        if self._limited:
            zc += [("upper", "rising"), ("lower", "falling")]
        if self.reset != "none":
            zc += [("reset", self.reset)]
        self._zc = [name for name, _ in zc]
        if zc:
            def size(shapes):
                return int(np.prod(shape or shapes["in"], dtype=int))
            self.add_zero_crossings(lambda shapes: len(zc) * size(shapes),
                                    lambda shapes: [dirn for _, dirn in zc for _ in range(size(shapes))])

    def outputs(self, t, u, x, d):
        if self._limited:
            return np.clip(x, self.lower, self.upper) if np.ndim(x) else \
                float(min(max(x, self.lower), self.upper))
        return x

    def derivatives(self, t, u, x, d):
        v = u[0]
        if not self._limited:
            return v
        v = np.where((x >= self.upper) & (v > 0), 0.0, v)
        v = np.where((x <= self.lower) & (v < 0), 0.0, v)
        return v if np.ndim(x) else float(v)

    def zero_crossings(self, t, u, x, d):
        parts = []
        for name in self._zc:
            if name == "upper":
                parts.append(np.ravel(x - self.upper))
            elif name == "lower":
                parts.append(np.ravel(x - self.lower))
            else:
                parts.append(np.ravel(u[1]) * np.ones(np.size(x)))
        return np.concatenate(parts)

    def event(self, t, u, x, d, fired):
        n = np.size(x)
        fired = fired.reshape(len(self._zc), n)
        new = np.array(x, dtype=float).reshape(n)
        for k, name in enumerate(self._zc):
            hit = fired[k]
            if name == "upper":
                new = np.where(hit, np.broadcast_to(self.upper, new.shape), new)
            elif name == "lower":
                new = np.where(hit, np.broadcast_to(self.lower, new.shape), new)
            else:
                new = np.where(hit, np.broadcast_to(self.x0, new.shape), new)
        return new, None
