"""Continuous-time blocks (Simulink's Continuous library).

Integrator, Derivative, linear systems (TransferFunction, StateSpace, ZeroPole),
TransportDelay and PID. Memory such as a delay's history or a derivative's last input
is work state, changed only at major steps.
"""

from __future__ import annotations

import numpy as np

from blocksim import (REQUIRED, Array, Block, Data, Flag, Kernel, Number, Param,
                      ParameterError, SimulationError, Text)
from blocksim.block import DIRECTIONS

from ._jit import jitable
from ._linear import LinearBlock
from ._util import (UNSET, broadcast_params, broadcast_shape, check_state_space, clip,
                    crossed_toward, flat, like_input, pending_signal, proper_tf, scalar_or_array,
                    shape_error, size_of, tf_to_ss)

RESETS = ("none", "rising", "falling", "either")


def state_out(t, u, x, d):
    """The state itself (an Integrator's output)."""
    return x


def input_rate(t, u, x, d):
    """dx/dt = the input (an Integrator without limits)."""
    return u[0]


def state_of_modes(t, u, x, d, m):
    """The state itself, for a block with modes (a limited Integrator's state port)."""
    return x


def limited_state(t, u, x, d, m, lo, hi):
    """The state within [lo, hi] (a limited Integrator's output)."""
    if isinstance(x, float):
        return float(min(max(x, lo), hi))
    return np.minimum(np.maximum(x, lo), hi)


def limit_modes(t, u, x, d, m, lo, hi):
    """+1 at the upper limit while the input pushes outward, −1 at the lower, else 0."""
    v = u[0]
    if isinstance(x, float):
        if isinstance(v, float):
            return 1.0 if x >= hi and v > 0 else -1.0 if x <= lo and v < 0 else 0.0
    v = x * 0.0 + v
    return np.where((x >= hi) & (v > 0), 1.0, np.where((x <= lo) & (v < 0), -1.0, 0.0))


def limited_rate(t, u, x, d, m):
    """dx/dt = the input while free, 0 at a limit."""
    v = u[0]
    if isinstance(m, float):
        return v if m == 0 else 0.0 * v
    return np.where(m == 0, v, 0.0)


def limit_crossings(t, u, x, d, m, lo, hi):
    """x − upper (rising), x − lower (falling), and at a limit the input turning inward
    (rising): Integrator.zero_crossings without a reset."""
    xs = flat(x)
    v = xs * 0.0 + flat(u[0])
    k = flat(m)
    leave = np.empty(xs.size)   # a loop and one concatenate: numba compiles np.where and
    for i in range(xs.size):    # slice assignments several times slower
        leave[i] = -v[i] if k[i] > 0 else (v[i] if k[i] < 0 else -1.0)
    return np.concatenate((xs - flat(hi), xs - flat(lo), leave))


def reset_crossings(t, u, x, d):
    """The reset input (one per state element; it crosses 0 in the reset's direction),
    then the pending reset's signal (rises just after an instant update() noticed)."""
    trigger = flat(u[1]) * np.ones(flat(x).size)   # (a slice assignment compiles slowly)
    return np.concatenate((trigger, np.array((pending_signal(t, d[0]),))))


def limited_reset_crossings(t, u, x, d, m, lo, hi):
    """A limited Integrator's crossings (limit_crossings), then the reset's."""
    return np.concatenate((limit_crossings(t, u, x, d, m, lo, hi), reset_crossings(t, u, x, d)))


def reset_update(t, u, x, d, sign):
    """The reset's work state after a major step: the reset input now (each element's,
    for the next step's comparison), and a reset it jumped over since the last major
    step (at a sample hit or another block's event) noted as pending at t (s)."""
    n = (d.size - 1) // 2
    now = flat(u[1]) * np.ones(n)
    new = d.copy()
    new[1 + n:] = now
    if d[1 + n] != UNSET and d[0] == UNSET:
        jumped = crossed_toward(d[1 + n:], now, sign)
        if jumped.any():
            new[0] = t
            new[1:1 + n] = jumped * 1.0
    return new


def limited_reset_update(t, u, x, d, m, sign):
    """reset_update of a limited Integrator (whose callbacks receive its modes m)."""
    return reset_update(t, u, x, d, sign)


class Integrator(Block):
    """out = x0 + ∫ in dt, optionally limited to [lower, upper] and reset by a trigger.

    Limits: whether the state rests at a limit is a mode (+1 upper, −1 lower, 0 free),
    held through solver steps: the arrival is located by a zero crossing of the state
    and the state set to the limit; at the limit the state stays put until the input
    turns inward, which is located too (Simulink's limited integrator). Reset: when the input
    `reset` (a scalar, or one per state element) crosses 0 in the chosen direction the
    state goes back to x0 — located by a zero crossing when it crosses within a step,
    and at the instant itself when it jumps at a sample hit or another block's event
    (compared with its value at the last major step, kept in work state, as Simulink
    does).

    `external_x0` adds an input `x0` that supplies the initial value (read once at the
    start of a run, after the first outputs) and the value a reset sets (read at the
    reset's instant); parameter x0 then only gives the state's shape and its value
    while the start value is computed. `state_port` adds an output `state`, Simulink's
    state port: the state itself, without feedthrough, and at a reset's instant the
    state before the reset — so a reset value may be computed from it (the bouncing
    ball: x0 = −e·state) without an algebraic loop.
    """

    x0 = Param(Array(), 0.0, "initial condition (broadcast to the input's shape)", unit="∫in·dt")
    upper = Param(Array(finite=False), np.inf, "upper limit of the state", unit="∫in·dt")
    lower = Param(Array(finite=False), -np.inf, "lower limit of the state", unit="∫in·dt")
    reset = Param(Text(RESETS), "none", "external reset: none, rising, falling or either")
    external_x0 = Param(Flag(), False, "an input x0 supplies the initial and the reset value")
    state_port = Param(Flag(), False, "an output state: the state before a reset at the same "
                                      "instant, without feedthrough (Simulink's state port)")

    def check(self):
        if np.any(self.lower > self.upper):
            self.fail("lower", f"must not exceed 'upper' ({self.upper.tolist()}), "
                               f"got {self.lower.tolist()}")
        if np.any(self.x0 > self.upper) or np.any(self.x0 < self.lower):
            self.fail("x0", f"must lie within [lower, upper], got {self.x0.tolist()}")
        self._limited = bool(np.any(np.isfinite(self.upper)) or np.any(np.isfinite(self.lower)))
        self._hi, self._lo = float(np.max(self.upper)), float(np.min(self.lower))

    def setup(self):
        shape = None if self.x0.ndim == 0 else self.x0.shape
        # an x0 with a shape is the input's too: a scalar fed to x0=[1.0] is a ShapeError
        self.add_input("in", shape=shape)
        self.add_continuous_state(self.x0, shape=shape or "in")
        # a scalar x0 takes the input's shape; in a loop of unknown shapes it is scalar
        out_shape = self._with_x0_check(shape) if self.external_x0 else shape or like_input()
        self.add_output("out", shape=out_shape, feedthrough=False, unit="∫in·dt")

        def size(shapes):
            return size_of(shape or shapes["in"])
        zc = []
        if self._limited:
            self.add_modes(0.0, shape=shape or "in")
            zc += [("upper", "rising"), ("lower", "falling"), ("leave", "rising")]
        if self.reset != "none":
            self.add_input("reset", doc="trigger: crossing 0 resets the state to x0")
            zc += [("reset", self.reset)]
        if self.external_x0:
            self.add_input("x0", doc="the initial value and the value a reset sets",
                           unit="∫in·dt")
        if self.state_port:
            self.add_output("state", shape=out_shape, feedthrough=False,
                            calc=Kernel(state_of_modes if self._limited else state_out),
                            doc="the state (before a reset at this instant)",
                            unit="∫in·dt")
        if self.reset != "none":
            # work state: [pending instant, which elements reset then (n), reset at the
            # last major step (n)]
            self.add_discrete_state(UNSET, shape=lambda s: (1 + 2 * size(s),))
        self._zc = [name for name, _ in zc]
        if not self._limited:
            self.add_kernel("outputs", state_out)
            self.add_kernel("derivatives", input_rate)
        else:
            limits = (scalar_or_array(self.lower), scalar_or_array(self.upper))
            self.add_kernel("outputs", limited_state, *limits)
            self.add_kernel("modes", limit_modes, *limits)
            self.add_kernel("derivatives", limited_rate)
            self.add_kernel("zero_crossings", limit_crossings if self.reset == "none"
                            else limited_reset_crossings, *limits)
        if self.reset != "none" and not self._limited:
            self.add_kernel("zero_crossings", reset_crossings)
        if self.reset != "none":
            self.add_kernel("update", limited_reset_update if self._limited else reset_update,
                            DIRECTIONS[self.reset])
        if zc:
            extra = 1 if self.reset != "none" else 0
            self.add_zero_crossings(
                lambda s: len(zc) * size(s) + extra,
                lambda s: [dirn for _, dirn in zc for _ in range(size(s))] + ["rising"] * extra)

    def outputs(self, t, u, x, d, m=None):
        if not self._limited:
            return x
        return np.clip(x, self.lower, self.upper) if np.ndim(x) else \
            float(min(max(x, self.lower), self.upper))

    def _with_x0_check(self, shape):
        """The output-shape spec, refusing an x0 input that does not broadcast to it."""
        def spec(shapes):
            out = tuple(shape) if shape else shapes.get("in", ())
            if "x0" in shapes:
                try:
                    fits = broadcast_shape(shapes["x0"], out) == out
                except ValueError:
                    fits = False
                if not fits:
                    raise shape_error(self, f"input 'x0' of shape {shapes['x0']} does not "
                                            f"broadcast to the state's shape {out}")
            return out
        return spec

    def _start_value(self, u, x):
        """The x0 input (external_x0) or parameter, in the shape of the state x, within
        the limits."""
        value = u[2 if self.reset != "none" else 1] if self.external_x0 else self.x0
        return np.clip(np.broadcast_to(value, np.shape(x)), self.lower, self.upper)

    def has_initial_conditions(self):
        return self.external_x0

    def initial_conditions(self, t, u, x, d):
        return self._start_value(u, x), None

    def modes(self, t, u, x, d, m):
        """At a limit while the input pushes outward, else free."""
        v = u[0]
        if isinstance(x, float) and isinstance(v, float) and self.upper.ndim == 0 \
                and self.lower.ndim == 0:
            return 1.0 if x >= self._hi and v > 0 else -1.0 if x <= self._lo and v < 0 else 0.0
        v = np.broadcast_to(v, np.shape(x))
        return np.where((x >= self.upper) & (v > 0), 1.0,
                        np.where((x <= self.lower) & (v < 0), -1.0, 0.0))

    def derivatives(self, t, u, x, d, m=None):
        v = u[0]
        if not self._limited:
            return v
        if isinstance(m, float):
            return v if m == 0 else 0.0 * v
        return np.where(m == 0, v, 0.0)

    def jacobian(self, t, u, x, d):
        if self._limited:
            return None   # at a limit the derivative depends on the input's sign
        n = int(np.size(x))
        B = np.zeros((n, sum(int(np.size(v)) for v in u)))
        B[:, :n] = np.eye(n)
        return np.zeros((n, n)), B, np.eye(n), np.zeros((n, B.shape[1]))

    def _reset_signal(self, u, x):
        return np.ravel(u[1]) * np.ones(np.size(x))

    def has_update(self):
        return self.reset != "none"

    def event(self, t, u, x, d, *m_fired):
        fired = m_fired[-1]
        n = np.size(x)
        new = np.array(x, dtype=float).reshape(n)
        k = len(self._zc)
        hits = fired[:k * n].reshape(k, n)
        new_d = None
        if self.reset != "none":
            new_d = d.copy()
            if fired[-1]:                      # a reset noticed at a hit or event
                hits[-1] |= d[1:1 + n] > 0
            if hits[-1].any():   # a reset now settles a pending one (noticed by the update
                new_d[0], new_d[1:1 + n] = UNSET, 0.0   # on this event's left side)
            new_d[1 + n:] = self._reset_signal(u, x)
        for j, name in enumerate(self._zc):
            if name == "upper":
                new = np.where(hits[j], np.broadcast_to(self.upper, new.shape), new)
            elif name == "lower":
                new = np.where(hits[j], np.broadcast_to(self.lower, new.shape), new)
            elif name == "reset":
                new = np.where(hits[j], np.ravel(self._start_value(u, x)), new)
        return new, new_d


# ---- Derivative --------------------------------------------------------------------------

def derivative_outputs(t, u, x, d):
    """(u − u_last)/(t − t_last); 0 before the first major step, the last value when t
    equals t_last. d = [major steps so far, t_last, u_last (m), y_last (m)]."""
    v = u[0]
    same = t - d[1] <= 1e-15 * max(1.0, abs(t))
    if isinstance(v, float):
        if d[0] == 0.0:
            return 0.0
        return float(d[3]) if same else (v - d[2]) / (t - d[1])
    if d[0] == 0.0:
        return np.zeros(v.shape)
    m = (d.size - 2) // 2
    if same:
        return d[2 + m:].reshape(v.shape).copy()
    return (v - d[2:2 + m].reshape(v.shape)) / (t - d[1])


def derivative_update(t, u, x, d):
    """The work state at a major step: its count, time, input and output."""
    y = derivative_outputs(t, u, x, d)
    return np.concatenate((np.array((d[0] + 1.0, t)), flat(u[0]), flat(y)))


class Derivative(Block):
    """out ≈ du/dt, Simulink-style: (u(t) − u_last)/(t − t_last) from the last major step.

    The last major step's time, input and output are work state; the output is 0 at
    the first step and keeps the last value when t equals t_last."""

    def setup(self):
        self.add_input("in")
        self.add_output("out", shape="in", unit="in/s")
        self.add_discrete_state(0.0, shape=lambda s: (2 + 2 * size_of(s["in"]),))
        self.add_kernel("outputs", derivative_outputs)
        self.add_kernel("update", derivative_update)


# ---- linear systems ---------------------------------------------------------------------

def _siso_coefficients(coeffs, what):
    """A 1-D coefficient vector from python-control's nested lists or scipy's arrays."""
    if isinstance(coeffs, np.ndarray) and coeffs.dtype == object:
        if coeffs.size != 1:
            raise ParameterError(f"TransferFunction.from_control: only SISO systems, got a "
                                 f"{coeffs.shape} {what}")
        coeffs = coeffs.reshape(-1)[0]
    while isinstance(coeffs, (list, tuple)) and len(coeffs) and \
            isinstance(coeffs[0], (list, tuple, np.ndarray)) and np.ndim(coeffs[0]) >= 1 \
            and not np.isscalar(coeffs[0]):
        if len(coeffs) != 1:
            raise ParameterError(f"TransferFunction.from_control: only SISO systems, got "
                                 f"{len(coeffs)} rows of {what}")
        coeffs = coeffs[0]
    return np.asarray(coeffs, dtype=float).ravel()


def _continuous_dt(sys, who):
    dt = getattr(sys, "dt", None)
    if dt not in (None, 0, 0.0, False):
        raise ParameterError(f"{who}.from_control: the system is discrete-time (dt = {dt}); "
                             f"use Discrete{who}.from_control")


class _Linear(LinearBlock):
    """Base of the continuous LTI blocks: x' = A·x + B·u, y = C·x + D·u (see _linear.py)."""

    def setup(self):
        self._declare(self.add_continuous_state)

    # a system that is not `channels` computes both by its kernels (_linear.py)
    def outputs(self, t, u, x, d):
        return self._output(x, u)

    def derivatives(self, t, u, x, d):
        return self._state_map(x, u)


REALIZATIONS = ("controllable", "observable")


class TransferFunction(_Linear):
    """out = num(s)/den(s)·in: a linear SISO transfer function (element-wise on vectors).

    Coefficients are in descending powers of s. Realised in controllable (Simulink's)
    or observable canonical state-space form; direct feedthrough iff the function is
    proper but not strictly proper (deg num = deg den)."""

    num = Param(Array(ndim=1, allow_empty=False), [1.0], "numerator coefficients, "
                "descending powers of s", unit="out/in·sᵏ")
    den = Param(Array(ndim=1, allow_empty=False), [1.0, 1.0], "denominator coefficients, "
                "descending powers of s", unit="sᵏ")
    x0 = Param(Array(), 0.0, "initial state of the realisation (scalar or one per state)",
               unit="any")
    realization = Param(Text(REALIZATIONS), "controllable", "canonical state-space form")

    channels = True

    def check(self):
        self._realise_transfer_function()

    @classmethod
    def from_control(cls, sys, **params):
        """A TransferFunction from a python-control (or scipy.signal) SISO transfer function."""
        _continuous_dt(sys, "TransferFunction")
        return cls(num=_siso_coefficients(sys.num, "numerators"),
                   den=_siso_coefficients(sys.den, "denominators"), **params)


class StateSpace(_Linear):
    """x' = A·x + B·in, out = C·x + D·in: a linear MIMO system.

    The input is a vector of B's columns (a scalar when there is one), the output a
    vector of C's rows (a scalar when there is one); direct feedthrough iff D ≠ 0."""

    A = Param(Array(), REQUIRED, "state matrix (n×n)", unit="1/s")
    B = Param(Array(), REQUIRED, "input matrix (n×m)", unit="x/(in·s)")
    C = Param(Array(), REQUIRED, "output matrix (p×n)", unit="out/x")
    D = Param(Array(), 0.0, "feedthrough matrix (p×m), or a scalar for all", unit="out/in")
    x0 = Param(Array(), 0.0, "initial state (scalar or n values)", unit="x")

    example = {"A": [[0.0, 1.0], [-1.0, -0.5]], "B": [0.0, 1.0], "C": [1.0, 0.0]}

    def check(self):
        A, B, C, D, x0 = check_state_space(self, self.A, self.B, self.C, self.D, self.x0)
        self._abcd, self._x0 = (A, B, C, D), x0

    @classmethod
    def from_control(cls, sys, **params):
        """A StateSpace from a python-control (or scipy.signal) state-space system."""
        _continuous_dt(sys, "StateSpace")
        return cls(A=np.asarray(sys.A), B=np.asarray(sys.B), C=np.asarray(sys.C),
                   D=np.asarray(sys.D), **params)


def _complex_vector(value):
    try:
        arr = np.atleast_1d(np.array(value, dtype=complex))
    except (TypeError, ValueError):
        raise ValueError(f"expected a list of real or complex numbers, got {value!r}") from None
    if arr.ndim != 1 or not np.all(np.isfinite(arr)):
        raise ValueError(f"expected a list of finite numbers, got {value!r}")
    return arr


class ZeroPole(_Linear):
    """out = gain·Π(s − zeros)/Π(s − poles)·in (element-wise on vectors).

    Complex zeros and poles must come in conjugate pairs; realised as a
    TransferFunction in controllable canonical form."""

    zeros = Param(Data(check=_complex_vector, description="vector (complex allowed)"), [],
                  "zeros", unit="rad/s")
    poles = Param(Data(check=_complex_vector, description="vector (complex allowed)"), [-1.0],
                  "poles", unit="rad/s")
    gain = Param(Number(), 1.0, "gain multiplying the numerator", unit="out/in·sᵏ")

    channels = True

    def check(self):
        coeffs = []
        for name in ("zeros", "poles"):
            p = np.poly(getattr(self, name)) if getattr(self, name).size else np.ones(1)
            if np.max(np.abs(p.imag), initial=0.0) > 1e-9 * np.max(np.abs(p)):
                self.fail(name, f"complex values must come in conjugate pairs, got "
                                f"{getattr(self, name).tolist()}")
            coeffs.append(p.real)
        num, den = proper_tf(self, self.gain * coeffs[0], coeffs[1], "zeros", "poles")
        A, B, C, D = tf_to_ss(num, den)
        self._abcd, self._x0 = (A, B, C, D), np.zeros(A.shape[0])


# ---- TransportDelay ----------------------------------------------------------------------

def delay_outputs(t, u, x, d, delay, initial, shape, N):
    """in(t − delay) from the history in d = [count n, started, t_first, times (N),
    values (N × m)]: initial (a float or an array of the signal's shape) until started,
    else interpolated linearly (extrapolated beyond the last point from the last two)."""
    if d[1] == 0.0:
        return initial
    n = int(d[0])
    m = (d.size - 3) // N - 1
    times = d[3:3 + n]
    vals = d[3 + N:3 + N + n * m].reshape(n, m)
    s = t - delay
    if n == 1 or s <= times[0]:
        y = vals[0]
    else:   # interpolate, or extrapolate from the last two points beyond the last
        i = min(int(np.searchsorted(times, s, side="right")) - 1, n - 2)
        t0, t1 = times[i], times[i + 1]
        y = vals[i] + (s - t0) / (t1 - t0) * (vals[i + 1] - vals[i])
    if isinstance(initial, float):
        return float(y[0])
    return y.reshape(shape)


def delay_crossings(t, u, x, d, delay):
    """Rises through 0 when t − delay reaches the first stored time (d[2]), until then."""
    if d[1] != 0.0 or d[0] == 0.0:
        return (-1.0,)
    return (t - delay - d[2],)


def _history_full_compiled(t, N, delay):
    raise ValueError("TransportDelay: the history needs more than buffer_size samples; "
                     "raise parameter 'buffer_size'")


@jitable(compiled=_history_full_compiled)
def history_full(t, N, delay):
    raise SimulationError(
        f"TransportDelay: the history needs more than buffer_size = {N} samples at "
        f"t = {t:.9g} s (delay {delay:g} s); raise parameter 'buffer_size'", time=float(t))


def delay_update(t, u, x, d, delay, N):
    """The history after a major step at t (s): the input appended (replacing a point
    at the same instant), the points before the last one at or before t − delay dropped."""
    n_old = int(d[0])
    m = (d.size - 3) // N - 1
    times = d[3:3 + n_old]
    n = n_old
    if n > 0 and t <= times[n - 1]:       # the same instant again: replace it
        n -= 1
    # later outputs read t' − delay >= t − delay: keep one point at or before it
    keep = max(int(np.searchsorted(times[:n], t - delay, side="right")) - 1, 0)
    k = n - keep
    if k >= N:
        history_full(t, N, delay)
    new = np.zeros_like(d)
    new[0] = k + 1
    new[2] = d[2] if d[0] > 0 else t
    new[1] = 1.0 if d[1] != 0.0 or t - delay >= new[2] else 0.0
    new[3:3 + k] = times[keep:n]
    new[3 + k] = t
    new[3 + N:3 + N + k * m] = d[3 + N + keep * m:3 + N + n * m]
    u0 = u[0]
    if isinstance(u0, float):
        new[3 + N + k * m] = u0
    else:
        new[3 + N + k * m:3 + N + (k + 1) * m] = u0.ravel()
    return new


class TransportDelay(Block):
    """out(t) = in(t − delay), from a history of the input at major steps (work state).

    Between stored points the history is interpolated linearly. Until t − delay reaches
    the start of the run the output is initial_output (the switch is located by a zero
    crossing). When the delay is shorter than the current step, t − delay lies beyond
    the last stored point and the output is extrapolated linearly from the last two;
    keep max_step (or dt) below the delay to avoid that. No direct feedthrough, so the
    block breaks algebraic loops. The signal has initial_output's shape."""

    delay = Param(Number(min=0, min_exclusive=True), 1.0, "the time delay", unit="s")
    initial_output = Param(Array(), 0.0, "output until t − delay reaches the start; its "
                           "shape is the signal's (a vector for a vector signal)", unit="in")
    buffer_size = Param(Number(min=2, integer=True), 1024,
                        "major steps the history can hold within one delay", unit="1")

    def setup(self):
        self._init = scalar_or_array(self.initial_output)
        self._shape = self.initial_output.shape
        m, N = self.initial_output.size, self.buffer_size
        self.add_input("in", shape=self._shape)
        self.add_output("out", shape=self._shape, feedthrough=False, unit="in")
        # work state: [count, started, t_first, times (N), values (N × m)]
        self.add_discrete_state(np.zeros(3 + N * (1 + m)))
        self.add_zero_crossings(1, "rising")
        self.add_kernel("outputs", delay_outputs, float(self.delay), self._init, self._shape, N)
        self.add_kernel("zero_crossings", delay_crossings, float(self.delay))
        self.add_kernel("update", delay_update, float(self.delay), N)

    def linear_delay(self):
        return self.delay

    def event(self, t, u, x, d, fired):
        new = np.array(d, dtype=float)
        new[1] = 1.0
        return None, new


# ---- PID ---------------------------------------------------------------------------------

ANTI_WINDUP = ("none", "clamping", "back_calculation")


# PID kernels: x is the state [I, f] on its last axis; a scalar controller's x is 1-d
def pid_sum(e, x, kp, kd, n, filtered):
    """v = Kp·e + I + Kd·N·(e − f), before the limits."""
    if x.ndim == 1:
        return kp * e + x[0] + (kd * n * (e - x[1]) if filtered else 0.0)
    v = kp * e + x[..., 0]
    return v + kd * n * (e - x[..., 1]) if filtered else v


def pid_saturation(v, lo, hi):
    """+1 at or above the upper limit, −1 at or below the lower, 0 within."""
    if isinstance(v, float):
        return 1.0 if v >= hi else (-1.0 if v <= lo else 0.0)
    return np.where(v >= hi, 1.0, np.where(v <= lo, -1.0, 0.0))


def pid_outputs(t, u, x, d, kp, kd, n, lo, hi, filtered):
    return clip(pid_sum(u[0], x, kp, kd, n, filtered), lo, hi)


def pid_integral_outputs(t, u, x, d, lo, hi):
    """No feedthrough (Kp = Kd = 0): out = the integral term alone, limited."""
    if x.ndim == 1:
        return min(max(x[0], lo), hi)
    return np.clip(x[..., 0], lo, hi)


def pid_rates(e, x, i_dot, n, filtered):
    """[I', f'] stacked on the state's last axis."""
    if x.ndim == 1:
        return np.array((i_dot, n * (e - x[1]))) if filtered else np.array((i_dot,))
    zero = np.zeros(x.shape[:-1])     # a scalar gain's or input's term to every element
    if filtered:
        return np.stack((i_dot + zero, n * (e - x[..., 1]) + zero), axis=-1)
    return (i_dot + zero).reshape(x.shape)


def pid_derivatives(t, u, x, d, kp, ki, kd, n, lo, hi, kb, filtered, back_calculation):
    e = u[0]
    i_dot = ki * e
    if back_calculation:    # Kb·(out − v) while saturated
        v = pid_sum(e, x, kp, kd, n, filtered)
        i_dot = i_dot + kb * (clip(v, lo, hi) - v)
    return pid_rates(e, x, i_dot, n, filtered)


def pid_clamped_derivatives(t, u, x, d, kp, ki, kd, n, lo, hi, filtered):
    """Clamping: I' = 0 while the saturation mode d (UNSET: not decided yet) and Ki·e
    point the same way."""
    e = u[0]
    i_dot = ki * e
    v = pid_sum(e, x, kp, kd, n, filtered)
    if x.ndim == 1:
        mode = d if d != UNSET else pid_saturation(v, lo, hi)
        if (mode > 0.0 and i_dot > 0.0) or (mode < 0.0 and i_dot < 0.0):
            i_dot = 0.0
        return pid_rates(e, x, i_dot, n, filtered)
    mode = np.where(d == UNSET, pid_saturation(v, lo, hi), d)
    i_dot = i_dot + np.zeros(x.shape[:-1])
    i_dot = np.where(((mode > 0.0) & (i_dot > 0.0)) | ((mode < 0.0) & (i_dot < 0.0)), 0.0, i_dot)
    return pid_rates(e, x, i_dot, n, filtered)


def pid_crossings(t, u, x, d, kp, kd, n, lo, hi, filtered):
    """v − upper and v − lower, every element's upper ones first."""
    v = pid_sum(u[0], x, kp, kd, n, filtered)
    if x.ndim == 1:
        return np.array((v - hi, v - lo))
    v = np.ravel(v + np.zeros(x.shape[:-1]))
    return np.concatenate((v - np.ravel(hi + 0.0 * v), v - np.ravel(lo + 0.0 * v)))


def pid_saturation_update(t, u, x, d, kp, kd, n, lo, hi, filtered):
    """Clamping's saturation mode at a major step."""
    return pid_saturation(pid_sum(u[0], x, kp, kd, n, filtered), lo, hi)


class PID(Block):
    """A parallel PID controller Kp + Ki/s + Kd·N·s/(s + N) on the error `in`.

    out = clip(v, lower, upper) with v = Kp·e + I + D, where I is the integral term
    (state, in output units: I' = Ki·e) and D = Kd·N·(e − f) the filtered derivative
    (filter state f' = N·(e − f)). Anti-windup while saturated: 'clamping' stops the
    integral when Ki·e drives further into the limit, 'back_calculation' adds
    Kb·(out − v) to I'. The saturation instants are located by zero crossings. For
    clamping, whether the output is saturated is a mode (work state): entering
    saturation is located (no solver step integrates across the stop of I'), leaving it
    takes effect at the next major step — so when the loop slides along a limit the
    integral alternates step by step instead of chattering within a step. Gains may be
    arrays (element-wise control of a vector error)."""

    Kp = Param(Array(), 1.0, "proportional gain", unit="out/in")
    Ki = Param(Array(), 0.0, "integral gain", unit="out/(in·s)")
    Kd = Param(Array(), 0.0, "derivative gain", unit="out·s/in")
    N = Param(Array(), 100.0, "derivative filter coefficient (filter pole at −N)", unit="1/s")
    upper = Param(Array(finite=False), np.inf, "upper output limit", unit="out")
    lower = Param(Array(finite=False), -np.inf, "lower output limit", unit="out")
    anti_windup = Param(Text(ANTI_WINDUP), "none", "anti-windup method while saturated")
    Kb = Param(Array(), 1.0, "back-calculation gain", unit="1/s")
    initial_integral = Param(Array(), 0.0, "initial integral term I(0), in output units (the "
                             "output a loaded loop needs in equilibrium)", unit="out")
    initial_filter = Param(Array(), 0.0, "initial derivative-filter state f(0) (set it to e(0) "
                           "to avoid a derivative kick)", unit="in")

    _names = ("Kp", "Ki", "Kd", "N", "upper", "lower", "Kb", "initial_integral",
              "initial_filter")

    def check(self):
        self._pshape = broadcast_params(self, list(self._names))
        if np.any(self.lower > self.upper):
            self.fail("lower", f"must not exceed 'upper' ({self.upper.tolist()}), got "
                               f"{self.lower.tolist()}")
        if np.any((self.N <= 0) & (self.Kd != 0)):
            self.fail("N", f"must be > 0 where Kd ≠ 0, got {self.N.tolist()}")
        if np.any(self.Kb < 0):
            self.fail("Kb", f"must be >= 0, got {self.Kb.tolist()}")

    def setup(self):
        self._filter = bool(np.any(self.Kd != 0))
        self._limited = bool(np.any(np.isfinite(self.upper)) or np.any(np.isfinite(self.lower)))
        b = {n: scalar_or_array(np.broadcast_to(getattr(self, n), self._pshape))
             for n in self._names}
        self._kp, self._ki, self._kd, self._n = b["Kp"], b["Ki"], b["Kd"], b["N"]
        self._hi, self._lo, self._kb = b["upper"], b["lower"], b["Kb"]
        self._aw = self.anti_windup
        init = [np.broadcast_to(self.initial_integral, self._pshape)]
        if self._filter:
            init.append(np.broadcast_to(self.initial_filter, self._pshape))
        k = len(init)
        self.add_input("in", doc="the error e")
        out = self._out_shape
        self._feed = feed = bool(np.any(self.Kp != 0) or self._filter)
        self.add_output("out", shape=out, feedthrough=feed)
        self.add_continuous_state(np.stack(init, axis=-1),
                                  shape=lambda s: tuple(out(s)) + (k,))
        self._clamp = self._aw == "clamping" and self._limited
        if self._limited:
            if self._clamp:    # only entering a limit is an event
                dirs = lambda s: ["rising"] * size_of(out(s)) + ["falling"] * size_of(out(s))  # noqa: E731
            else:
                dirs = "either"
            self.add_zero_crossings(lambda s: 2 * size_of(out(s)), dirs)
        if self._clamp:     # saturation mode: +1 upper, −1 lower, 0 within
            self.add_discrete_state(UNSET, shape=out)
        kp, ki, kd, n = self._kp, self._ki, self._kd, self._n
        lo, hi, kb, f = self._lo, self._hi, self._kb, self._filter
        if feed:
            self.add_kernel("outputs", pid_outputs, kp, kd, n, lo, hi, f)
        else:
            self.add_kernel("outputs", pid_integral_outputs, lo, hi)
        if self._clamp:
            self.add_kernel("derivatives", pid_clamped_derivatives, kp, ki, kd, n, lo, hi, f)
            self.add_kernel("update", pid_saturation_update, kp, kd, n, lo, hi, f)
        else:
            back = self._aw == "back_calculation" and self._limited
            self.add_kernel("derivatives", pid_derivatives, kp, ki, kd, n, lo, hi, kb, f, back)
        if self._limited:
            self.add_kernel("zero_crossings", pid_crossings, kp, kd, n, lo, hi, f)

    def _out_shape(self, shapes):
        try:
            return broadcast_shape(self._pshape, shapes.get("in", ()))
        except ValueError:
            raise shape_error(self, f"gains of shape {self._pshape} do not broadcast with an "
                                    f"error of shape {shapes['in']}") from None

    def has_update(self):
        return self._clamp

    def event(self, t, u, x, d, fired):
        if not self._clamp:
            return None, None
        n = fired.size // 2
        shape = np.shape(d)
        up, low = fired[:n].reshape(shape), fired[n:].reshape(shape)
        mode = np.where(up, 1.0, np.where(low, -1.0, d))
        return None, float(mode) if shape == () else mode
