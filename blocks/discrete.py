"""Discrete-time blocks (Simulink's Discrete library).

Each runs at its sample time (period > 0, or [period, offset]); its memory is the
block's discrete state, updated at its hits after all outputs. Memory runs at the rate
it inherits (every major step when driven by a continuous signal).
"""

from __future__ import annotations

import numpy as np

from blocksim import REQUIRED, Array, Block, Number, Param, ParameterError, Rate, Text

from ._linear import LinearBlock
from ._util import (broadcast_params, broadcast_shape, check_state_space, clip, discrete_state,
                    first_input, like_input, proper_tf, require_discrete, scalar_or_array,
                    shape_error, tf_to_ss)


class UnitDelay(Block):
    """out[n] = in[n−1]: holds its input for one sample period."""

    x0 = Param(Array(), 0.0, "initial output (broadcast to the input's shape)", unit="in")
    sample_time = Param(Rate(), 1.0, "sample period, or [period, offset]", unit="s")

    def check(self):
        require_discrete(self)

    def setup(self):
        self.add_input("in")
        shape = None if self.x0.ndim == 0 else self.x0.shape
        self.add_discrete_state(self.x0, shape=shape or "in")
        self.add_output("out", shape=shape or like_input(), feedthrough=False, unit="in")
        self.set_sample_time(self.sample_time)
        self.add_kernel("outputs", discrete_state)
        self.add_kernel("update", first_input)


class Memory(Block):
    """out = the input at the previous major step (x0 at the first): Simulink's Memory.

    It inherits its rate: driven by a discrete signal it is a unit delay at that rate,
    driven by a continuous one it delays by one major (solver) step."""

    x0 = Param(Array(), 0.0, "initial output (broadcast to the input's shape)", unit="in")

    def setup(self):
        self.add_input("in")
        shape = None if self.x0.ndim == 0 else self.x0.shape
        self.add_discrete_state(self.x0, shape=shape or "in")
        self.add_output("out", shape=shape or like_input(), feedthrough=False, unit="in")
        self.add_kernel("outputs", discrete_state)
        self.add_kernel("update", first_input)


class ZeroOrderHold(Block):
    """Samples its input at each sample hit and holds it until the next."""

    sample_time = Param(Rate(), 1.0, "sample period, or [period, offset]", unit="s")

    def check(self):
        require_discrete(self)

    def setup(self):
        self.add_input("in")
        self.add_output("out", shape="in", unit="in")
        self.set_sample_time(self.sample_time)
        self.add_kernel("outputs", first_input)


# ---- linear systems ---------------------------------------------------------------------

def _discrete_dt(sys, who, params):
    dt = getattr(sys, "dt", None)
    if dt in (None, 0, 0.0, False):
        raise ParameterError(f"{who}.from_control: the system is continuous-time; use "
                             f"{who.replace('Discrete', '')}.from_control")
    if "sample_time" not in params:
        if dt is True:
            raise ParameterError(f"{who}.from_control: the system's sample time is "
                                 f"unspecified (dt = True); pass sample_time=")
        params["sample_time"] = float(dt)
    return params


class _DiscreteLinear(LinearBlock):
    """Base of the discrete LTI blocks: x[n+1] = A·x[n] + B·u[n], y[n] = C·x[n] + D·u[n]
    (see _linear.py)."""

    def setup(self):
        require_discrete(self)
        self._declare(self.add_discrete_state)
        self.set_sample_time(self.sample_time)

    def has_update(self):
        return self._n > 0

    def outputs(self, t, u, x, d):
        return self._output(d, u)

    def update(self, t, u, x, d):
        return self._state_map(d, u)


class DiscreteTransferFunction(_DiscreteLinear):
    """out = num(z)/den(z)·in: a discrete SISO transfer function (element-wise on vectors).

    Coefficients in descending powers of z (a shorter numerator is aligned to the right,
    as Simulink's Discrete Transfer Fcn); controllable or observable canonical form;
    direct feedthrough iff deg num = deg den."""

    num = Param(Array(ndim=1, allow_empty=False), [1.0], "numerator coefficients, "
                "descending powers of z", unit="out/in")
    den = Param(Array(ndim=1, allow_empty=False), [1.0, -0.5], "denominator coefficients, "
                "descending powers of z", unit="1")
    sample_time = Param(Rate(), 1.0, "sample period, or [period, offset]", unit="s")
    x0 = Param(Array(), 0.0, "initial state of the realisation (scalar or one per state)",
               unit="any")
    realization = Param(Text(("controllable", "observable")), "controllable",
                        "canonical state-space form")

    channels = True

    def check(self):
        self._realise_transfer_function()

    @classmethod
    def from_control(cls, sys, **params):
        """From a python-control (or scipy.signal) discrete SISO transfer function."""
        from .continuous import _siso_coefficients
        params = _discrete_dt(sys, "DiscreteTransferFunction", params)
        return cls(num=_siso_coefficients(sys.num, "numerators"),
                   den=_siso_coefficients(sys.den, "denominators"), **params)


class DiscreteFilter(DiscreteTransferFunction):
    """out = num(z⁻¹)/den(z⁻¹)·in, coefficients in ascending powers of z⁻¹ (DSP style).

    Simulink's Discrete Filter: [b0, b1, ...] / [a0, a1, ...] means
    (b0 + b1·z⁻¹ + ...)/(a0 + a1·z⁻¹ + ...); direct feedthrough iff b0 ≠ 0."""

    num = Param(Array(ndim=1, allow_empty=False), [1.0], "numerator coefficients, "
                "ascending powers of z⁻¹", unit="out/in")
    den = Param(Array(ndim=1, allow_empty=False), [1.0, -0.5], "denominator coefficients, "
                "ascending powers of z⁻¹", unit="1")

    def check(self):
        if self.den[0] == 0:
            self.fail("den", f"must have a nonzero first coefficient a0, got "
                             f"{self.den.tolist()}")
        n = max(self.num.size, self.den.size)
        num = np.concatenate([self.num, np.zeros(n - self.num.size)])
        den = np.concatenate([self.den, np.zeros(n - self.den.size)])
        num, den = proper_tf(self, num, den)
        A, B, C, D = tf_to_ss(num, den, self.realization)
        self._abcd = (A, B, C, D)
        self._x0 = check_state_space(self, A, B, C, D, self.x0)[4]


class DiscreteStateSpace(_DiscreteLinear):
    """x[n+1] = A·x[n] + B·in[n], out[n] = C·x[n] + D·in[n]: a discrete MIMO system.

    Input: a vector of B's columns (a scalar when there is one); output: a vector of C's
    rows (a scalar when there is one); direct feedthrough iff D ≠ 0."""

    A = Param(Array(), REQUIRED, "state matrix (n×n)", unit="1")
    B = Param(Array(), REQUIRED, "input matrix (n×m)", unit="x/in")
    C = Param(Array(), REQUIRED, "output matrix (p×n)", unit="out/x")
    D = Param(Array(), 0.0, "feedthrough matrix (p×m), or a scalar for all", unit="out/in")
    x0 = Param(Array(), 0.0, "initial state (scalar or n values)", unit="x")
    sample_time = Param(Rate(), 1.0, "sample period, or [period, offset]", unit="s")

    example = {"A": [[1.0, 0.1], [0.0, 1.0]], "B": [0.005, 0.1], "C": [1.0, 0.0]}

    def check(self):
        A, B, C, D, x0 = check_state_space(self, self.A, self.B, self.C, self.D, self.x0)
        self._abcd, self._x0 = (A, B, C, D), x0

    @classmethod
    def from_control(cls, sys, **params):
        """From a python-control (or scipy.signal) discrete state-space system."""
        params = _discrete_dt(sys, "DiscreteStateSpace", params)
        return cls(A=np.asarray(sys.A), B=np.asarray(sys.B), C=np.asarray(sys.C),
                   D=np.asarray(sys.D), **params)


# ---- integrator and PID -----------------------------------------------------------------

METHODS = ("forward_euler", "backward_euler", "trapezoidal")
_WEIGHTS = {"forward_euler": (0.0, 1.0), "backward_euler": (1.0, 0.0), "trapezoidal": (0.5, 0.5)}


def discrete_integrator_outputs(t, u, x, d, kt, w0, w1, lo, hi):
    """Work state per element (started, out[n−1], in[n−1]); w1 = 0: in[n] is not read."""
    if d.ndim == 1:
        if not d[0]:
            return float(d[1])
        inc = w0 * d[2] + (w1 * u[0] if w1 else 0.0)
        return float(min(max(d[1] + kt * inc, lo), hi))
    inc = w0 * d[..., 2]
    if w1:
        inc = inc + w1 * u[0]
    return np.where(d[..., 0] > 0, np.clip(d[..., 1] + kt * inc, lo, hi), d[..., 1])


def discrete_integrator_update(t, u, x, d, kt, w0, w1, lo, hi):
    new = np.empty(d.shape)
    new[..., 0] = 1.0
    new[..., 1] = discrete_integrator_outputs(t, u, x, d, kt, w0, w1, lo, hi)
    new[..., 2] = u[0]
    return new


class DiscreteIntegrator(Block):
    """out[n] = out[n−1] + K·Ts·(integrand): Simulink's Discrete-Time Integrator.

    out[0] = x0; then forward Euler uses in[n−1] (no direct feedthrough), backward
    Euler in[n], trapezoidal (in[n] + in[n−1])/2. The output is clipped to
    [lower, upper]. Work state per element: (started, out[n−1], in[n−1])."""

    method = Param(Text(METHODS), "forward_euler", "integration method")
    gain = Param(Number(), 1.0, "gain K multiplying the input", unit="out/(in·s)")
    x0 = Param(Array(), 0.0, "initial output", unit="out")
    upper = Param(Array(finite=False), np.inf, "upper limit of the output", unit="out")
    lower = Param(Array(finite=False), -np.inf, "lower limit of the output", unit="out")
    sample_time = Param(Rate(), 1.0, "sample period, or [period, offset]", unit="s")

    def check(self):
        require_discrete(self)
        if np.any(self.lower > self.upper):
            self.fail("lower", f"must not exceed 'upper' ({self.upper.tolist()}), "
                               f"got {self.lower.tolist()}")
        broadcast_params(self, ["x0", "upper", "lower"])

    def setup(self):
        w1, w0 = _WEIGHTS[self.method]
        rule = (float(self.gain * self.sample_time.period), w0, w1,
                scalar_or_array(self.lower), scalar_or_array(self.upper))
        x0 = np.clip(self.x0, self.lower, self.upper)
        self.add_input("in", shape=x0.shape if x0.ndim else None)
        init = np.stack(np.broadcast_arrays(0.0, x0, 0.0), axis=-1)
        if x0.ndim:
            self.add_discrete_state(init)
            self.add_output("out", shape=x0.shape, feedthrough=w1 != 0)
        else:
            self.add_discrete_state(init, shape=lambda s: tuple(s["in"]) + (3,))
            self.add_output("out", shape=like_input(), feedthrough=w1 != 0)
        self.set_sample_time(self.sample_time)
        self.add_kernel("outputs", discrete_integrator_outputs, *rule)
        self.add_kernel("update", discrete_integrator_update, *rule)

    def running_state(self, d):
        """Started: out[n] = out[n−1] + K·Ts·(integrand), not the first hit's x0."""
        return _started(d)


def _started(d):
    """The work state with its 'started' flag (element 0 of the last axis) set."""
    d = np.array(d, dtype=float)
    d[..., 0] = 1.0
    return d


ANTI_WINDUP = ("none", "clamping", "back_calculation")


def _pid_step(e, d, step):
    """(v, I[n], f[n]) at this hit from the stored previous values (work state d);
    step = (Ts, w0, w1, Kp, Ki, Kd, N, a, 1 + w1·a)."""
    ts, w0, w1, kp, ki, kd, n, fa, fden = step
    started, i_prev, f_prev = d[..., 0], d[..., 1], d[..., 2]
    e_prev, c_prev, gate = d[..., 3], d[..., 4], d[..., 5]
    integ = i_prev + ts * (gate * ki * (w1 * e + w0 * e_prev) + c_prev)
    # f[n] = (f[n-1]·(1 − w0·a) + a·(w1·e[n] + w0·e[n-1])) / (1 + w1·a), a = Ts·N
    filt = (f_prev * (1.0 - w0 * fa) + fa * (w1 * e + w0 * e_prev)) / fden
    integ = np.where(started > 0, integ, i_prev)
    filt = np.where(started > 0, filt, f_prev)
    v = kp * e + integ + kd * n * (e - filt)
    return v, integ, filt


def _pid_record(e_step, e, d, step):
    """(the new work state (started, I, f, e, c, gate) without anti-windup, the
    unlimited output v); the step reads e_step."""
    v, integ, filt = _pid_step(e_step, d, step)
    new = np.empty(d.shape)
    new[..., 0] = 1.0
    new[..., 1] = integ
    new[..., 2] = filt
    new[..., 3] = e
    new[..., 4] = 0.0     # the back-calculation term c
    new[..., 5] = 1.0     # the integration gate
    return new, v


def _clamped(new, v, e, step, limits):
    """Clamping: the integration stops while saturated and Ki·e pushes further."""
    lo, hi, kb = limits
    push = step[4] * e
    new[..., 5] = np.where(((v >= hi) & (push > 0)) | ((v <= lo) & (push < 0)), 0.0, 1.0)
    return new


def _back_calculated(new, v, limits):
    """Back-calculation: c = Kb·(y − v) feeds the integral."""
    lo, hi, kb = limits
    new[..., 4] = kb * (clip(v, lo, hi) - v)
    return new


def pid_outputs(t, u, x, d, step, limits):
    y = clip(_pid_step(u[0], d, step)[0], limits[0], limits[1])
    if d.ndim == 1:
        return float(y)
    return y


def pid_outputs_no_feedthrough(t, u, x, d, step, limits):
    """The output when it reads no input (Kp = Kd = 0, and Ki = 0 or forward Euler)."""
    y = clip(_pid_step(0.0, d, step)[0], limits[0], limits[1])
    if d.ndim == 1:
        return float(y)
    return y


# the updates, one per anti-windup method (ANTI_WINDUP), with feedthrough or without
# (the step then reads no input: 0.0)
def pid_update(t, u, x, d, step, limits):
    return _pid_record(u[0], u[0], d, step)[0]


def pid_update_clamping(t, u, x, d, step, limits):
    new, v = _pid_record(u[0], u[0], d, step)
    return _clamped(new, v, u[0], step, limits)


def pid_update_back_calculation(t, u, x, d, step, limits):
    new, v = _pid_record(u[0], u[0], d, step)
    return _back_calculated(new, v, limits)


def pid_update_no_feedthrough(t, u, x, d, step, limits):
    return _pid_record(0.0, u[0], d, step)[0]


def pid_update_no_feedthrough_clamping(t, u, x, d, step, limits):
    new, v = _pid_record(0.0, u[0], d, step)
    return _clamped(new, v, u[0], step, limits)


def pid_update_no_feedthrough_back_calculation(t, u, x, d, step, limits):
    new, v = _pid_record(0.0, u[0], d, step)
    return _back_calculated(new, v, limits)


PID_UPDATES = {  # (anti_windup, feedthrough) -> update kernel
    ("none", True): pid_update, ("clamping", True): pid_update_clamping,
    ("back_calculation", True): pid_update_back_calculation,
    ("none", False): pid_update_no_feedthrough,
    ("clamping", False): pid_update_no_feedthrough_clamping,
    ("back_calculation", False): pid_update_no_feedthrough_back_calculation}


class DiscretePID(Block):
    """A discrete parallel PID: Kp + Ki·I(z) + Kd·N/(1 + N·I(z)) on the error `in`.

    I(z) is the integration method's Ts/(z−1) (forward Euler), Ts·z/(z−1) (backward
    Euler) or Ts/2·(z+1)/(z−1) (trapezoidal), used for the integral and for the
    derivative filter. Output limits with anti-windup as in PID (the anti-windup terms
    act one sample late). Work state per element: (started, I, f, e[n−1], c[n−1],
    gate[n−1])."""

    Kp = Param(Array(), 1.0, "proportional gain", unit="out/in")
    Ki = Param(Array(), 0.0, "integral gain", unit="out/(in·s)")
    Kd = Param(Array(), 0.0, "derivative gain", unit="out·s/in")
    N = Param(Array(), 100.0, "derivative filter coefficient", unit="1/s")
    sample_time = Param(Rate(), 0.01, "sample period, or [period, offset]", unit="s")
    method = Param(Text(METHODS), "forward_euler", "integration method of I and the filter")
    upper = Param(Array(finite=False), np.inf, "upper output limit", unit="out")
    lower = Param(Array(finite=False), -np.inf, "lower output limit", unit="out")
    anti_windup = Param(Text(ANTI_WINDUP), "none",
                        "anti-windup method while saturated")
    Kb = Param(Array(), 1.0, "back-calculation gain", unit="1/s")
    initial_integral = Param(Array(), 0.0, "initial integral term I[0], in output units",
                             unit="out")
    initial_filter = Param(Array(), 0.0, "initial derivative-filter state f[0]", unit="in")

    _names = ("Kp", "Ki", "Kd", "N", "upper", "lower", "Kb", "initial_integral",
              "initial_filter")

    def check(self):
        require_discrete(self)
        self._pshape = broadcast_params(self, list(self._names))
        if np.any(self.lower > self.upper):
            self.fail("lower", f"must not exceed 'upper' ({self.upper.tolist()}), got "
                               f"{self.lower.tolist()}")
        if np.any(self.N < 0):
            self.fail("N", f"must be >= 0, got {self.N.tolist()}")
        if np.any(self.Kb < 0):
            self.fail("Kb", f"must be >= 0, got {self.Kb.tolist()}")

    def setup(self):
        ts = self.sample_time.period
        w1, w0 = _WEIGHTS[self.method]
        b = {n: scalar_or_array(np.broadcast_to(getattr(self, n), self._pshape))
             for n in self._names}
        a = ts * b["N"]
        step = (float(ts), w0, w1, b["Kp"], b["Ki"], b["Kd"], b["N"], a, 1.0 + w1 * a)
        limits = (b["lower"], b["upper"], b["Kb"])
        feed = bool(np.any(self.Kp != 0) or np.any(self.Kd != 0)
                    or (w1 and np.any(self.Ki != 0)))
        zeros = np.zeros(self._pshape)
        init = np.stack([zeros, np.broadcast_to(self.initial_integral, self._pshape),
                         np.broadcast_to(self.initial_filter, self._pshape), zeros, zeros,
                         zeros + 1.0], axis=-1)
        self.add_input("in", doc="the error e")
        out = self._out_shape
        self.add_output("out", shape=out, feedthrough=feed)
        self.add_discrete_state(init, shape=lambda s: tuple(out(s)) + (6,))
        self.set_sample_time(self.sample_time)
        self.add_kernel("outputs", pid_outputs if feed else pid_outputs_no_feedthrough,
                        step, limits)
        self.add_kernel("update", PID_UPDATES[self.anti_windup, feed], step, limits)

    def running_state(self, d):
        """Started: the integral and filter advance, as after the first hit."""
        return _started(d)

    def _out_shape(self, shapes):
        try:
            return broadcast_shape(self._pshape, shapes.get("in", ()))
        except ValueError:
            raise shape_error(self, f"gains of shape {self._pshape} do not broadcast with an "
                                    f"error of shape {shapes['in']}") from None
