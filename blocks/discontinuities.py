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
from blocksim.block import DIRECTIONS

from ._util import (UNSET, broadcast_shape, crossed_toward, flat, like_input, scalar_or_array,
                    shape_error, size_of)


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


# ---- kernels (block contract point 11): pure functions of (t, u, x, d, m, *params) ------
# A scalar mode m (a float) means the input and every parameter are floats too.

def _region(v, lo, hi):
    """+1 above hi, −1 below lo, 0 between, element-wise."""
    return np.where(v > hi, 1.0, np.where(v < lo, -1.0, 0.0))


def band_modes(t, u, x, d, m, lo, hi):
    """Modes: +1 above hi, −1 below lo, 0 within, in the modes' shape."""
    v = u[0]
    if isinstance(m, float):
        return 1.0 if v > hi else -1.0 if v < lo else 0.0
    return _region(np.broadcast_to(v, m.shape), lo, hi)


def level_crossings(t, u, x, d, m, first, second):
    """Zero crossings: in − first, then in − second, each in the modes' shape, flattened."""
    v = u[0]
    if isinstance(m, float):
        return (v - first, v - second)
    return np.concatenate((flat(np.broadcast_to(v - first, m.shape)),
                           flat(np.broadcast_to(v - second, m.shape))))


def saturation_outputs(t, u, x, d, m, lo, hi):
    v = u[0]
    if isinstance(m, float):
        if m == UNSET:
            m = band_modes(t, u, x, d, m, lo, hi)
        return hi if m > 0 else lo if m < 0 else v
    k = np.where(m == UNSET, band_modes(t, u, x, d, m, lo, hi), m)
    return np.where(k > 0, hi, np.where(k < 0, lo, v))


def dead_zone_outputs(t, u, x, d, m, start, end):
    v = u[0]
    if isinstance(m, float):
        if m == UNSET:
            m = band_modes(t, u, x, d, m, start, end)
        return v - end if m > 0 else v - start if m < 0 else 0.0 * v
    k = np.where(m == UNSET, band_modes(t, u, x, d, m, start, end), m)
    return np.where(k > 0, v - end, np.where(k < 0, v - start, 0.0))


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
        hi, lo = scalar_or_array(self.upper), scalar_or_array(self.lower)
        self.add_input("in")
        shape = _shape_with(self, ["upper", "lower"])
        self.add_output("out", shape=shape, unit="in")
        self.add_modes(UNSET, shape=shape)    # +1 at the upper limit, −1 at the lower, 0 within
        self.add_kernel("modes", band_modes, lo, hi)
        self.add_kernel("outputs", saturation_outputs, lo, hi)
        if self.detect_crossings:
            self.add_zero_crossings(lambda s: 2 * size_of(shape(s)), "either")
            self.add_kernel("zero_crossings", level_crossings, hi, lo)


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
        s, e = scalar_or_array(self.start), scalar_or_array(self.end)
        self.add_input("in")
        shape = _shape_with(self, ["start", "end"])
        self.add_output("out", shape=shape, unit="in")
        self.add_modes(UNSET, shape=shape)    # +1 above the zone, −1 below, 0 inside
        self.add_kernel("modes", band_modes, s, e)
        self.add_kernel("outputs", dead_zone_outputs, s, e)
        if self.detect_crossings:
            self.add_zero_crossings(lambda s: 2 * size_of(shape(s)), "either")
            self.add_kernel("zero_crossings", level_crossings, s, e)


def rate_limiter_outputs(t, u, x, d, rising, falling):
    v = u[0]
    if d[0] == 0.0:
        return v
    dt = t - d[1]
    if isinstance(v, float):
        y = d[2]
        return float(min(max(v, y + falling * dt), y + rising * dt))
    y = d[2:].reshape(v.shape)
    return np.clip(v, y + falling * dt, y + rising * dt)


def rate_limiter_update(t, u, x, d, rising, falling):
    y = rate_limiter_outputs(t, u, x, d, rising, falling)
    return np.concatenate((np.array([1.0, t]), flat(y)))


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
        rates = scalar_or_array(self.rising), scalar_or_array(self.falling)
        self.add_input("in")
        self.add_output("out", shape="in", unit="in")
        # work state: [started, t_last, y_last ...]
        self.add_discrete_state(0.0, shape=lambda s: (2 + size_of(s["in"]),))
        self.add_kernel("outputs", rate_limiter_outputs, *rates)
        self.add_kernel("update", rate_limiter_update, *rates)


CRITERIA = ("u2 >= threshold", "u2 > threshold", "u2 ~= 0")


def _mode(c, passes):
    """The mode (1.0 while the control passes, else 0.0) from the test's result."""
    if isinstance(c, float):
        return 1.0 if passes else 0.0
    return passes.astype(np.float64)


def _switch(u, m, passes):
    """in1 where the held mode (or, undecided, the test's result) passes, else in3."""
    a, c, b = u
    if isinstance(m, float):
        if m != UNSET:
            passes = m > 0
        if isinstance(a, float):
            if isinstance(b, float):
                return a if passes else b
        return np.where(passes, a, b)
    return np.where(np.where(m == UNSET, passes, m > 0), a, b)


# one kernel per criterion (CRITERIA), the test written out in each
def switch_modes_at_least(t, u, x, d, m, threshold):
    return _mode(u[1], u[1] >= threshold)


def switch_modes_above(t, u, x, d, m, threshold):
    return _mode(u[1], u[1] > threshold)


def switch_modes_nonzero(t, u, x, d, m, threshold):
    return _mode(u[1], u[1] != 0)


def switch_outputs_at_least(t, u, x, d, m, threshold):
    return _switch(u, m, u[1] >= threshold)


def switch_outputs_above(t, u, x, d, m, threshold):
    return _switch(u, m, u[1] > threshold)


def switch_outputs_nonzero(t, u, x, d, m, threshold):
    return _switch(u, m, u[1] != 0)


SWITCH_KERNELS = {"u2 >= threshold": (switch_modes_at_least, switch_outputs_at_least),
                  "u2 > threshold": (switch_modes_above, switch_outputs_above),
                  "u2 ~= 0": (switch_modes_nonzero, switch_outputs_nonzero)}


def switch_crossings(t, u, x, d, m, threshold):
    return flat(u[1]) - threshold


class Switch(Block):
    """out = in1 where the control in2 passes the criterion, else in3.

    Criteria: 'u2 >= threshold', 'u2 > threshold', 'u2 ~= 0' (nonzero). Element-wise
    when the control is an array; switching instants are zero crossings of u2 − threshold."""

    threshold = Param(Number(), 0.0, "switching threshold of the control", unit="in2")
    criterion = Param(Text(CRITERIA), "u2 >= threshold", "when in1 is passed")
    detect_crossings = Param(Flag(), True, "locate switching instants by zero crossings")

    def setup(self):
        threshold = 0.0 if self.criterion == "u2 ~= 0" else float(self.threshold)
        modes, outputs = SWITCH_KERNELS[self.criterion]
        self.add_input("in1")
        self.add_input("in2", doc="the control")
        self.add_input("in3")
        self.add_output("out", shape=self._out_shape, unit="in1")
        self.add_modes(UNSET, shape="in2")   # 1 while the control passes, else 0
        self.add_kernel("modes", modes, threshold)
        self.add_kernel("outputs", outputs, threshold)
        if self.detect_crossings:
            self.add_zero_crossings("in2", "either")
            self.add_kernel("zero_crossings", switch_crossings, threshold)

    def _out_shape(self, shapes):
        try:
            return broadcast_shape(shapes["in1"], shapes["in2"], shapes["in3"])
        except ValueError:
            raise shape_error(self, f"inputs of shapes {shapes['in1']}, {shapes['in2']}, "
                                    f"{shapes['in3']} do not broadcast together") from None


def relay_modes(t, u, x, d, m, on, off, on_value, off_value):
    """The mode after seeing the input, from the held mode m (1 on, 0 off, or UNSET)."""
    v = u[0]
    if isinstance(m, float):
        if m == UNSET:
            return 1.0 if v >= on else 0.0
        if m:
            return 0.0 if v <= off else 1.0
        return 1.0 if v >= on else 0.0
    on_now = v >= on
    return np.where(m == UNSET, on_now,
                    np.where(m > 0, np.logical_not(v <= off), on_now)).astype(np.float64)


def relay_outputs(t, u, x, d, m, on, off, on_value, off_value):
    if isinstance(m, float):
        k = relay_modes(t, u, x, d, m, on, off, on_value, off_value) if m == UNSET else m
        return on_value if k else off_value
    if np.any(m == UNSET):
        is_on = relay_modes(t, u, x, d, m, on, off, on_value, off_value) > 0
    else:
        is_on = m > 0
    return np.where(is_on, on_value, off_value)


def relay_crossings(t, u, x, d, m, on, off, on_value, off_value):
    # off: u − on_point rises through 0 to switch on; on: off_point − u does to switch off
    v = u[0]
    if isinstance(m, float):
        return (off - v if m > 0 else v - on,)
    return flat(np.where(m > 0, off - v, v - on))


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
        levels = tuple(scalar_or_array(getattr(self, name)) for name in
                       ("on_point", "off_point", "on_value", "off_value"))
        self.add_input("in")
        shape = _shape_with(self, ["on_point", "off_point", "on_value", "off_value"])
        self.add_output("out", shape=shape)
        self.add_modes(UNSET, shape=shape)
        self.add_zero_crossings(lambda s: size_of(shape(s)), "rising")
        self.add_kernel("modes", relay_modes, *levels)
        self.add_kernel("outputs", relay_outputs, *levels)
        self.add_kernel("zero_crossings", relay_crossings, *levels)


def backlash_modes(t, u, x, d, m, h):
    """+1 while the input pushes the output up, −1 down, 0 inside the band."""
    v = u[0]
    if isinstance(d, float):
        return 1.0 if v - h >= d else -1.0 if v + h <= d else 0.0
    v = np.broadcast_to(v, d.shape)
    return np.where(v - h >= d, 1.0, np.where(v + h <= d, -1.0, 0.0))


def backlash_outputs(t, u, x, d, m, h):
    v = u[0]
    if isinstance(m, float):
        k = backlash_modes(t, u, x, d, m, h) if m == UNSET else m
        return v - h if k > 0 else v + h if k < 0 else d
    k = np.where(m == UNSET, backlash_modes(t, u, x, d, m, h), m)
    return np.where(k > 0, v - h, np.where(k < 0, v + h, d))


def backlash_crossings(t, u, x, d, m, h):
    # while released: the input reaching either side of the band; engaged: nothing
    if isinstance(d, float):
        released = m == 0
        return np.array([u[0] - h - d if released else -1.0,
                         u[0] + h - d if released else 1.0])
    v = flat(np.broadcast_to(u[0], d.shape))
    held, k = flat(d), flat(m)
    up = np.where(k == 0, v - h - held, -1.0)
    down = np.where(k == 0, v + h - held, 1.0)
    return np.concatenate((up, down))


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
        h = scalar_or_array(self.width / 2.0)
        self.add_input("in")
        shape = None if self.initial_output.ndim == 0 else self.initial_output.shape
        self.add_output("out", shape=shape or "in", unit="in")
        self.add_discrete_state(self.initial_output, shape=shape or "in")
        self.add_modes(UNSET, shape=shape or "in")
        self.add_kernel("modes", backlash_modes, h)
        self.add_kernel("outputs", backlash_outputs, h)
        self.add_kernel("update", backlash_outputs, h)   # the output is the held one
        if self.detect_crossings:   # engaging upward, engaging downward
            self.add_zero_crossings(lambda s: 2 * size_of(shape or s["in"]),
                                    lambda s: ["rising"] * size_of(shape or s["in"])
                                    + ["falling"] * size_of(shape or s["in"]))
            self.add_kernel("zero_crossings", backlash_crossings, h)


def quantizer_modes(t, u, x, d, m, q):
    """The level index k (out = k·q): in/q rounded half away from zero."""
    v = u[0]
    if isinstance(v, float):
        return math.copysign(math.floor(abs(v) / q + 0.5), v)
    return np.sign(v) * np.floor(np.abs(v) / q + 0.5)


def quantizer_outputs(t, u, x, d, m, q):
    if isinstance(m, float):
        return q * (quantizer_modes(t, u, x, d, m, q) if m == UNSET else m)
    return q * np.where(m == UNSET, quantizer_modes(t, u, x, d, m, q), m)


def quantizer_crossings(t, u, x, d, m, q):
    # the input reaching the half-way point above the level, or the one below it
    v, k = flat(u[0]), flat(m)
    return np.concatenate((v - (k + 0.5) * q, v - (k - 0.5) * q))


class Quantizer(Block):
    """out = interval·round(in/interval), rounding half away from zero.

    The level (per element) is a mode: the jumps between levels are located by zero
    crossings of the input through the half-way points."""

    interval = Param(Number(min=0, min_exclusive=True), 0.5, "quantization interval",
                     unit="in")
    detect_crossings = Param(Flag(), True, "locate the jumps between levels by zero crossings")

    def setup(self):
        q = float(self.interval)
        self.add_input("in")
        self.add_output("out", shape="in", unit="in")
        self.add_modes(UNSET, shape="in")    # the level index k: out = k·interval
        self.add_kernel("modes", quantizer_modes, q)
        self.add_kernel("outputs", quantizer_outputs, q)
        if self.detect_crossings:
            self.add_zero_crossings(lambda s: 2 * size_of(s["in"]),
                                    lambda s: ["rising"] * size_of(s["in"])
                                    + ["falling"] * size_of(s["in"]))
            self.add_kernel("zero_crossings", quantizer_crossings, q)


def sign_modes(t, u, x, d, m, *params):
    """sign(in), sign(0) = 0."""
    v = u[0]
    if isinstance(v, float):
        return 1.0 if v > 0 else -1.0 if v < 0 else 0.0
    return np.sign(v)


def friction_outputs(t, u, x, d, m, offset, gain):
    v = u[0]
    if isinstance(m, float):
        k = sign_modes(t, u, x, d, m) if m == UNSET else m
        return k * offset + gain * v
    return np.where(m == UNSET, np.sign(v), m) * offset + gain * v


def input_crossings(t, u, x, d, m, *params):
    """Zero crossings: the input itself, flattened."""
    return flat(u[0])


class CoulombViscousFriction(Block):
    """out = sign(in)·(offset + gain·|in|): Coulomb plus viscous friction of a velocity.

    The jump at zero velocity is located by a zero crossing; sign(0) = 0."""

    offset = Param(Array(), 1.0, "Coulomb friction level", unit="out")
    gain = Param(Array(), 1.0, "viscous friction coefficient", unit="out/in")
    detect_crossings = Param(Flag(), True, "locate sign changes of the input")

    def setup(self):
        c, k = scalar_or_array(self.offset), scalar_or_array(self.gain)
        self.add_input("in")
        shape = _shape_with(self, ["offset", "gain"])
        self.add_output("out", shape=shape)
        self.add_modes(UNSET, shape="in")    # sign(in)
        self.add_kernel("modes", sign_modes)
        self.add_kernel("outputs", friction_outputs, c, k)
        if self.detect_crossings:
            self.add_zero_crossings("in", "either")
            self.add_kernel("zero_crossings", input_crossings)


def hit_crossing_outputs(t, u, x, d, offset, direction):
    if d.ndim == 1:
        return float(d[0])
    return d[..., 0].copy()


def hit_crossing_update(t, u, x, d, offset, direction):
    new = d.copy()
    now = u[0] - offset
    new[..., 0] = 0.0
    last = d[..., 1]
    jumped = (last != UNSET) & (d[..., 2] == UNSET) & crossed_toward(last, now, direction)
    new[..., 2] = np.where(jumped, t, d[..., 2])
    new[..., 1] = now
    return new


def hit_crossing_crossings(t, u, x, d, offset, direction):
    pending = flat(d[..., 2])
    late = np.where(pending == UNSET, -1.0,
                    t - pending - 1e-12 * np.maximum(1.0, np.abs(pending)))
    return np.concatenate((flat(u[0]) - offset, late))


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
        rule = float(self.offset), DIRECTIONS[self.direction]
        self.add_kernel("outputs", hit_crossing_outputs, *rule)
        self.add_kernel("update", hit_crossing_update, *rule)
        self.add_kernel("zero_crossings", hit_crossing_crossings, *rule)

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
