"""Discontinuities (Simulink's Discontinuities library).

The switching blocks (Saturation, DeadZone, Switch, Relay, Quantizer, Coulomb
friction) keep the region their input is in as a mode (`Block.add_modes`): the engine
decides it at major steps and on the right side of events and holds it through every
stage of a solver step, so within a step each block is one smooth function, and its
zero crossings locate the switching instant, as Simulink's modes do. With zero
crossings off (detect_crossings=False, or `zero_crossings: off` for the block or the
diagram) the mode is decided at every evaluation instead. Backlash and RateLimiter
keep their memory in work state, updated at major steps (the left side of an event is
one).
"""

from __future__ import annotations

import math

import numpy as np

from blocksim import CONTINUOUS, Array, Block, Flag, Number, Param, Text

from ._util import (UNSET, broadcast_shape, crossed, like_input, scalar_or_array, shape_error,
                    size_of)


def _shape_with(block, names):
    """Output shape: the input's broadcast with the named parameters' shapes."""
    pshapes = [getattr(block, n).shape for n in names]

    def shape(shapes):
        try:
            return broadcast_shape(shapes["in"], *pshapes)
        except ValueError:
            raise shape_error(block, f"parameters of shapes {pshapes} do not broadcast with an "
                                     f"input of shape {shapes['in']}") from None
    return shape


def _levels(u, *levels):
    """Zero-crossing signals u − level for each level, flattened and concatenated."""
    v = np.ravel(u)
    return np.concatenate([v - np.ravel(np.broadcast_to(lv, v.shape)) for lv in levels])


class Saturation(Block):
    """out = in limited to [lower, upper]; the limits are located by zero crossings."""

    upper = Param(Array(finite=False), 0.5, "upper limit", unit="in")
    lower = Param(Array(finite=False), -0.5, "lower limit", unit="in")
    detect_crossings = Param(Flag(), True, "locate the limits by zero crossings")

    def check(self):
        if np.any(self.lower > self.upper):
            self.fail("lower", f"must not exceed 'upper' ({self.upper.tolist()}), got "
                               f"{self.lower.tolist()}")

    def setup(self):
        self._hi, self._lo = scalar_or_array(self.upper), scalar_or_array(self.lower)
        self.add_input("in")
        shape = _shape_with(self, ["upper", "lower"])
        self.add_output("out", shape=shape)
        self.add_modes(UNSET, shape=shape)    # +1 at the upper limit, −1 at the lower, 0 within
        if self.detect_crossings:
            self.add_zero_crossings(lambda s: 2 * size_of(shape(s)), "either")

    def modes(self, t, u, x, d, m):
        v = u[0]
        if isinstance(m, float):
            return 1.0 if v > self._hi else -1.0 if v < self._lo else 0.0
        return _region(v, self._lo, self._hi, m)

    def outputs(self, t, u, x, d, m):
        v = u[0]
        if isinstance(m, float):
            if m == UNSET:
                m = self.modes(t, u, x, d, m)
            return self._hi if m > 0 else self._lo if m < 0 else v
        m = np.where(m == UNSET, _region(v, self._lo, self._hi, m), m)
        return np.where(m > 0, self._hi, np.where(m < 0, self._lo, v))

    def zero_crossings(self, t, u, x, d, m):
        v = u[0]
        if isinstance(v, float) and isinstance(self._hi, float) and isinstance(self._lo, float):
            return (v - self._hi, v - self._lo)
        return _levels(np.broadcast_to(v, np.broadcast_shapes(
            np.shape(v), np.shape(self._hi), np.shape(self._lo))), self._hi, self._lo)


class DeadZone(Block):
    """out = 0 inside [start, end], in − end above it, in − start below it."""

    start = Param(Array(), -0.5, "lower end of the dead zone", unit="in")
    end = Param(Array(), 0.5, "upper end of the dead zone", unit="in")
    detect_crossings = Param(Flag(), True, "locate the zone's ends by zero crossings")

    def check(self):
        if np.any(self.start > self.end):
            self.fail("start", f"must not exceed 'end' ({self.end.tolist()}), got "
                               f"{self.start.tolist()}")

    def setup(self):
        self._s, self._e = scalar_or_array(self.start), scalar_or_array(self.end)
        self.add_input("in")
        shape = _shape_with(self, ["start", "end"])
        self.add_output("out", shape=shape)
        self.add_modes(UNSET, shape=shape)    # +1 above the zone, −1 below, 0 inside
        if self.detect_crossings:
            self.add_zero_crossings(lambda s: 2 * size_of(shape(s)), "either")

    def modes(self, t, u, x, d, m):
        v = u[0]
        if isinstance(m, float):
            return 1.0 if v > self._e else -1.0 if v < self._s else 0.0
        return _region(v, self._s, self._e, m)

    def outputs(self, t, u, x, d, m):
        v = u[0]
        if isinstance(m, float):
            if m == UNSET:
                m = self.modes(t, u, x, d, m)
            return v - self._e if m > 0 else v - self._s if m < 0 else 0.0 * v
        m = np.where(m == UNSET, _region(v, self._s, self._e, m), m)
        return np.where(m > 0, v - self._e, np.where(m < 0, v - self._s, 0.0))

    def zero_crossings(self, t, u, x, d, m):
        v = u[0]
        if isinstance(v, float) and isinstance(self._s, float) and isinstance(self._e, float):
            return (v - self._s, v - self._e)
        v = np.broadcast_to(v, np.broadcast_shapes(np.shape(v), np.shape(self._s),
                                                   np.shape(self._e)))
        return _levels(v, self._s, self._e)


class RateLimiter(Block):
    """Limits the output's rate of change to [falling, rising] (Simulink's Rate Limiter).

    out = clip(in, y_last + falling·Δt, y_last + rising·Δt), with y_last and its time
    from the last major step (work state); the first output is the input."""

    rising = Param(Array(), 1.0, "largest rate of increase (> 0)", unit="in/s")
    falling = Param(Array(), -1.0, "largest rate of decrease (< 0)", unit="in/s")

    def check(self):
        if np.any(self.rising <= 0):
            self.fail("rising", f"must be > 0, got {self.rising.tolist()}")
        if np.any(self.falling >= 0):
            self.fail("falling", f"must be < 0, got {self.falling.tolist()}")

    def setup(self):
        self._r, self._f = scalar_or_array(self.rising), scalar_or_array(self.falling)
        self.add_input("in")
        self.add_output("out", shape="in")
        # work state: [started, t_last, y_last ...]
        self.add_discrete_state(0.0, shape=lambda s: (2 + size_of(s["in"]),))

    def outputs(self, t, u, x, d):
        v = u[0]
        if d[0] == 0.0:
            return v
        dt = t - d[1]
        if isinstance(v, float):
            y = d[2]
            return float(min(max(v, y + self._f * dt), y + self._r * dt))
        y = d[2:].reshape(np.shape(v))
        return np.clip(v, y + self._f * dt, y + self._r * dt)

    def update(self, t, u, x, d):
        y = self.outputs(t, u, x, d)
        return np.concatenate(([1.0, t], np.ravel(y)))


def _region(v, lo, hi, m):
    """+1 above hi, −1 below lo, 0 between (element-wise, in the modes' shape)."""
    v = np.broadcast_to(v, np.shape(m))
    return np.where(v > hi, 1.0, np.where(v < lo, -1.0, 0.0))


CRITERIA = ("u2 >= threshold", "u2 > threshold", "u2 ~= 0")


class Switch(Block):
    """out = in1 where the control in2 passes the criterion, else in3.

    Criteria: 'u2 >= threshold', 'u2 > threshold', 'u2 ~= 0' (nonzero). Element-wise
    when the control is an array; switching instants are zero crossings of u2 − threshold."""

    threshold = Param(Number(), 0.0, "switching threshold of the control", unit="in2")
    criterion = Param(Text(CRITERIA), "u2 >= threshold", "when in1 is passed")
    detect_crossings = Param(Flag(), True, "locate switching instants by zero crossings")

    def setup(self):
        self._c = CRITERIA.index(self.criterion)
        self._thr = 0.0 if self._c == 2 else self.threshold
        self.add_input("in1")
        self.add_input("in2", doc="the control")
        self.add_input("in3")
        self.add_output("out", shape=self._out_shape)
        self.add_modes(UNSET, shape="in2")   # 1 while the control passes, else 0
        if self.detect_crossings:
            self.add_zero_crossings("in2", "either")

    def _out_shape(self, shapes):
        try:
            return broadcast_shape(shapes["in1"], shapes["in2"], shapes["in3"])
        except ValueError:
            raise shape_error(self, f"inputs of shapes {shapes['in1']}, {shapes['in2']}, "
                                    f"{shapes['in3']} do not broadcast together") from None

    def _passes(self, c):
        if self._c == 0:
            return c >= self._thr
        if self._c == 1:
            return c > self._thr
        return c != 0

    def modes(self, t, u, x, d, m):
        c = u[1]
        if isinstance(c, float):
            return 1.0 if self._passes(c) else 0.0
        return self._passes(np.asarray(c)).astype(float)

    def outputs(self, t, u, x, d, m):
        a, c, b = u
        if isinstance(m, float):
            passes = self._passes(c) if m == UNSET else m > 0
            return a if passes else b
        return np.where(np.where(m == UNSET, self._passes(c), m > 0), a, b)

    def zero_crossings(self, t, u, x, d, m):
        return np.ravel(u[1]) - self._thr


class Relay(Block):
    """on_value once in >= on_point, off_value once in <= off_point, else as before.

    The on/off mode (per element) is a mode, held through solver steps; at the start it
    is on iff in >= on_point. Switching instants are located by zero crossings."""

    on_point = Param(Array(), 0.5, "input level that switches on", unit="in")
    off_point = Param(Array(), -0.5, "input level that switches off (<= on_point)", unit="in")
    on_value = Param(Array(), 1.0, "output when on", unit="out")
    off_value = Param(Array(), 0.0, "output when off", unit="out")

    def check(self):
        if np.any(self.off_point > self.on_point):
            self.fail("off_point", f"must not exceed 'on_point' ({self.on_point.tolist()}), "
                                   f"got {self.off_point.tolist()}")

    def setup(self):
        self._on, self._off = scalar_or_array(self.on_point), scalar_or_array(self.off_point)
        self._von, self._voff = scalar_or_array(self.on_value), scalar_or_array(self.off_value)
        self.add_input("in")
        shape = _shape_with(self, ["on_point", "off_point", "on_value", "off_value"])
        self.add_output("out", shape=shape)
        self.add_modes(UNSET, shape=shape)
        self.add_zero_crossings(lambda s: size_of(shape(s)), "rising")

    def _mode(self, v, d):
        """The mode after seeing input v, from the stored mode d (1 on, 0 off)."""
        if isinstance(d, float):
            if d == UNSET:
                return 1.0 if v >= self._on else 0.0
            if d:
                return 0.0 if v <= self._off else 1.0
            return 1.0 if v >= self._on else 0.0
        on_now = v >= self._on
        return np.where(d == UNSET, on_now,
                        np.where(d > 0, ~(v <= self._off), on_now)).astype(float)

    def modes(self, t, u, x, d, m):
        return self._mode(u[0], m)

    def outputs(self, t, u, x, d, m):
        if isinstance(m, float):
            if m == UNSET:
                m = self._mode(u[0], m)
            return self._von if m else self._voff
        return np.where(self._mode(u[0], m) if np.any(m == UNSET) else m > 0,
                        self._von, self._voff)

    def zero_crossings(self, t, u, x, d, m):
        # off: u − on_point rises through 0 to switch on; on: off_point − u does to switch off
        if isinstance(m, float) and isinstance(self._on, float) and isinstance(self._off, float):
            return (self._off - u[0] if m > 0 else u[0] - self._on,)
        v = np.broadcast_to(u[0], np.shape(m))
        return np.ravel(np.where(m > 0, self._off - v, v - self._on))


class Backlash(Block):
    """Play of total `width` between input and output (Simulink's Backlash).

    The output follows the input once the input pushes it from either side of the
    dead band, and holds while the input moves inside it. The held output is work state
    (updated at major steps); whether the input pushes it up (+1), down (−1) or not (0)
    is a mode: engaging is located by a zero crossing, releasing (the input turning
    back) takes effect at the next major step, where the output is held from."""

    width = Param(Array(), 1.0, "total width of the dead band (>= 0)", unit="in")
    initial_output = Param(Array(), 0.0, "initial output", unit="in")
    detect_crossings = Param(Flag(), True, "locate the engagement by zero crossings")

    def check(self):
        if np.any(self.width < 0):
            self.fail("width", f"must be >= 0, got {self.width.tolist()}")

    def setup(self):
        self._h = scalar_or_array(self.width / 2.0)
        self.add_input("in")
        shape = None if self.initial_output.ndim == 0 else self.initial_output.shape
        self.add_output("out", shape=shape or "in")
        self.add_discrete_state(self.initial_output, shape=shape or "in")
        self.add_modes(UNSET, shape=shape or "in")
        if self.detect_crossings:   # engaging upward, engaging downward
            self.add_zero_crossings(lambda s: 2 * size_of(shape or s["in"]),
                                    lambda s: ["rising"] * size_of(shape or s["in"])
                                    + ["falling"] * size_of(shape or s["in"]))

    def modes(self, t, u, x, d, m):
        v = u[0]
        if isinstance(d, float):
            return 1.0 if v - self._h >= d else -1.0 if v + self._h <= d else 0.0
        v = np.broadcast_to(v, np.shape(d))
        return np.where(v - self._h >= d, 1.0, np.where(v + self._h <= d, -1.0, 0.0))

    def outputs(self, t, u, x, d, m):
        v = u[0]
        if isinstance(m, float):
            if m == UNSET:
                m = self.modes(t, u, x, d, m)
            return v - self._h if m > 0 else v + self._h if m < 0 else d
        m = np.where(m == UNSET, self.modes(t, u, x, d, m), m)
        return np.where(m > 0, v - self._h, np.where(m < 0, v + self._h, d))

    def update(self, t, u, x, d, m):
        return self.outputs(t, u, x, d, m)

    def zero_crossings(self, t, u, x, d, m):
        # while released: the input reaching either side of the band; engaged: nothing
        v = np.ravel(np.broadcast_to(u[0], np.shape(d)))
        held, k = np.ravel(d), np.ravel(m)
        up = np.where(k == 0, v - self._h - held, -1.0)
        down = np.where(k == 0, v + self._h - held, 1.0)
        return np.concatenate((up, down))


class Quantizer(Block):
    """out = interval·round(in/interval), rounding half away from zero.

    The level (per element) is a mode: the jumps between levels are located by zero
    crossings of the input through the half-way points."""

    interval = Param(Number(min=0, min_exclusive=True), 0.5, "quantization interval",
                     unit="in")
    detect_crossings = Param(Flag(), True, "locate the jumps between levels by zero crossings")

    def setup(self):
        self.add_input("in")
        self.add_output("out", shape="in")
        self.add_modes(UNSET, shape="in")    # the level index k: out = k·interval
        if self.detect_crossings:
            self.add_zero_crossings(lambda s: 2 * size_of(s["in"]),
                                    lambda s: ["rising"] * size_of(s["in"])
                                    + ["falling"] * size_of(s["in"]))

    def modes(self, t, u, x, d, m):
        q, v = self.interval, u[0]
        if isinstance(v, float):
            return math.copysign(math.floor(abs(v) / q + 0.5), v)
        return np.sign(v) * np.floor(np.abs(v) / q + 0.5)

    def outputs(self, t, u, x, d, m):
        if isinstance(m, float):
            return self.interval * (self.modes(t, u, x, d, m) if m == UNSET else m)
        return self.interval * np.where(m == UNSET, self.modes(t, u, x, d, m), m)

    def zero_crossings(self, t, u, x, d, m):
        # the input reaching the half-way point above the level, or the one below it
        q, v, k = self.interval, np.ravel(u[0]), np.ravel(m)
        return np.concatenate((v - (k + 0.5) * q, v - (k - 0.5) * q))


class CoulombViscousFriction(Block):
    """out = sign(in)·(offset + gain·|in|): Coulomb plus viscous friction of a velocity.

    The jump at zero velocity is located by a zero crossing; sign(0) = 0."""

    offset = Param(Array(), 1.0, "Coulomb friction level", unit="out")
    gain = Param(Array(), 1.0, "viscous friction coefficient", unit="out/in")
    detect_crossings = Param(Flag(), True, "locate sign changes of the input")

    def setup(self):
        self._c, self._k = scalar_or_array(self.offset), scalar_or_array(self.gain)
        self.add_input("in")
        shape = _shape_with(self, ["offset", "gain"])
        self.add_output("out", shape=shape)
        self.add_modes(UNSET, shape="in")    # sign(in)
        if self.detect_crossings:
            self.add_zero_crossings("in", "either")

    def modes(self, t, u, x, d, m):
        v = u[0]
        if isinstance(v, float):
            return 1.0 if v > 0 else -1.0 if v < 0 else 0.0
        return np.sign(v)

    def outputs(self, t, u, x, d, m):
        v = u[0]
        if isinstance(m, float) and np.ndim(self._c) == 0 and np.ndim(self._k) == 0:
            if m == UNSET:
                m = self.modes(t, u, x, d, m)
            return m * self._c + self._k * v
        m = np.where(m == UNSET, np.sign(v), m)
        return m * self._c + self._k * v

    def zero_crossings(self, t, u, x, d, m):
        return np.ravel(u[0])


class HitCrossing(Block):
    """out = 1 at the instant the input crosses `offset` in `direction`, else 0.

    A crossing within a solver step is located by a zero crossing; a jump across the
    offset at a sample hit or in another block's event is seen by comparing with the
    input at the last major step (work state) and reported 1e-12 s after it. The result
    holds two points at that instant (0 before, 1 after); the output is 0 again from
    the next step."""

    offset = Param(Number(), 0.0, "level to detect", unit="in")
    direction = Param(Text(("rising", "falling", "either")), "either", "crossing direction")

    def setup(self):
        self.add_input("in")
        self.add_output("out", shape=like_input(), feedthrough=False)
        # work state per element: (output flag, input at the last major step, pending)
        self.add_discrete_state([0.0, UNSET, UNSET], shape=lambda s: tuple(s["in"]) + (3,))
        self.add_zero_crossings(lambda s: 2 * size_of(s["in"]),
                                lambda s: [self.direction] * size_of(s["in"])
                                + ["rising"] * size_of(s["in"]))
        self.set_sample_time(CONTINUOUS)      # the pulse is at the instant, not a hit

    def outputs(self, t, u, x, d):
        flag = d[..., 0]
        return float(flag) if d.ndim == 1 else flag.copy()

    def has_update(self):
        return True

    def update(self, t, u, x, d):
        new = np.array(d, dtype=float)
        now = np.asarray(u[0], dtype=float) - self.offset
        new[..., 0] = 0.0
        last = d[..., 1]
        jumped = (last != UNSET) & (d[..., 2] == UNSET) & crossed(last, now, self.direction)
        new[..., 2] = np.where(jumped, t, d[..., 2])
        new[..., 1] = now
        return new

    def zero_crossings(self, t, u, x, d):
        pending = np.ravel(d[..., 2])
        late = np.where(pending == UNSET, -1.0,
                        t - pending - 1e-12 * np.maximum(1.0, np.abs(pending)))
        return np.concatenate((np.ravel(u[0]) - self.offset, late))

    def event(self, t, u, x, d, fired):
        n = fired.size // 2
        shape = np.shape(d)[:-1]
        new = np.array(d, dtype=float)
        by_pending = fired[n:].reshape(shape) & (d[..., 2] != UNSET)
        by_level = fired[:n].reshape(shape)
        new[..., 0] = np.where(by_level | by_pending, 1.0, d[..., 0])
        # a located crossing is reported once: not again as a jump the update noticed
        new[..., 2] = np.where(by_pending | by_level, UNSET, d[..., 2])
        new[..., 1] = np.asarray(u[0], dtype=float) - self.offset
        return None, new
