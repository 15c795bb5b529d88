"""The general library's kernels (block contract point 11) compiled by numba give the
plain Python value (tests/kernel_check.py): one test per library file, every kernel
its blocks declare, with scalar and array signals where a block takes both. The
expected value is the same function run as Python — the normal mode, whose values the
blocks' own tests check against analytic ones."""

import numpy as np
import pytest

from blocks import (PID, Abs, Assertion, Chirp, Clock, Constant, Derivative, DotProduct,
                    FromTable, Gain, Integrator, Lookup1D, LookupND, MathFunction,
                    MatrixMultiply, MinMax, Product, PulseGenerator, Ramp, SignalGenerator, Sine,
                    StateSpace, Step, Stop, Sum, TransferFunction, TransportDelay, Trig,
                    WhiteNoise, ZeroPole)
from blocks.discrete import DiscreteStateSpace, DiscreteTransferFunction
from blocks._util import UNSET
from blocksim import SimulationError
from kernel_check import assert_compiled_equals_python, kernels_of

check = assert_compiled_equals_python

V = np.array([0.5, -2.0, 3.0])


def test_sources():
    check = assert_compiled_equals_python
    check(Constant(value=2.5), "outputs", 0.0, (), None, None)
    check(Constant(value=[1.0, 2.0]), "outputs", 0.0, (), None, None)
    check(Clock(), "outputs", 1.25, (), None, None)
    check(Sine(amplitude=2.0, frequency=3.0, phase=0.1, bias=1.0), "outputs", 0.7, (), None, None)
    check(Sine(amplitude=[1.0, 2.0], frequency=3.0), "outputs", 0.7, (), None, None)
    check(Chirp(amplitude=1.5), "outputs", 4.0, (), None, None)
    check(Chirp(amplitude=[1.0, 3.0]), "outputs", 4.0, (), None, None)
    step = Step(step_time=1.0, initial=-1.0, final=2.0)
    for t, m in ((0.5, UNSET), (1.5, UNSET), (0.5, 1.0), (1.5, 0.0)):   # held, or first decided
        check(step, "outputs", t, (), None, None, m)
        check(step, "modes", t, (), None, None, m)
    check(Step(step_time=1.0, initial=[0.0, 1.0], final=[2.0, 3.0]), "outputs", 2.0, (), None,
          None, 1.0)
    ramp = Ramp(slope=2.0, start_time=1.0, initial_output=0.5)
    for t, m in ((0.5, UNSET), (3.0, UNSET), (3.0, 1.0)):
        check(ramp, "outputs", t, (), None, None, m)
        check(ramp, "modes", t, (), None, None, m)
    check(Ramp(slope=[1.0, -1.0], start_time=0.0), "outputs", 2.0, (), None, None, 1.0)


def test_periodic_sources():
    check = assert_compiled_equals_python
    pulse = PulseGenerator(amplitude=2.0, period=0.5, pulse_width=30.0, phase_delay=0.1)
    for t in (0.05, 0.1, 0.2, 0.3, 1.17, 7.61):   # before, on, in and after pulses
        check(pulse, "modes", t, (), None, None, UNSET)
        check(pulse, "outputs", t, (), None, None, UNSET)
    check(pulse, "outputs", 1.0, (), None, None, 3.0)   # the held segment wins
    check(PulseGenerator(amplitude=[1.0, 3.0]), "outputs", 0.2, (), None, None, UNSET)
    for waveform in ("square", "sawtooth"):
        wave = SignalGenerator(waveform=waveform, amplitude=1.5, frequency=2.0)
        for t in (0.0, 0.9, 2.5, 10.3):
            check(wave, "modes", t, (), None, None, UNSET)
            check(wave, "outputs", t, (), None, None, UNSET)
        check(wave, "outputs", 2.5, (), None, None, 1.0)
        check(SignalGenerator(waveform=waveform, amplitude=[1.0, 2.0]), "outputs", 0.4, (),
              None, None, UNSET)
    check(SignalGenerator(amplitude=1.5, frequency=2.0), "outputs", 0.7, (), None, None)
    check(SignalGenerator(amplitude=[1.5, 2.0]), "outputs", 0.7, (), None, None)


def test_continuous():
    check = assert_compiled_equals_python
    check(Integrator(), "outputs", 0.0, (0.0,), 1.5, None)
    check(Integrator(), "derivatives", 0.0, (-0.25,), 1.5, None)
    check(Integrator(x0=[0.0, 1.0, 2.0]), "derivatives", 0.0, (V,), V * 0, None)
    x = np.array([0.3, -0.1])
    ss = StateSpace(A=[[0.0, 1.0], [-2.0, -0.5]], B=[[0.0, 1.0], [1.0, 0.0]],
                    C=[[1.0, 0.0], [0.0, 1.0], [1.0, 1.0]], D=[[0.0, 0.0]] * 3)
    check(ss, "outputs", 0.0, (np.zeros(2),), x, None)
    check(ss, "derivatives", 0.0, (np.array([1.0, -1.0]),), x, None)
    check(StateSpace(A=np.zeros((0, 0)), B=np.zeros((0, 1)), C=np.zeros((1, 0)), D=[[3.0]]),
          "outputs", 0.0, (2.0,), None, None)           # a static gain


def test_limited_integrator():
    check = assert_compiled_equals_python
    limited = Integrator(upper=1.0, lower=-1.0)
    for x, v, m in ((1.0, 0.5, 0.0), (1.0, -0.5, 1.0), (-1.0, -0.5, 0.0), (0.2, 3.0, 0.0)):
        for callback in ("outputs", "modes", "derivatives", "zero_crossings"):
            check(limited, callback, 0.0, (v,), x, None, m)


@pytest.mark.slow   # as the other vector variants here: the scalar one is test_limited_integrator
def test_limited_integrator_of_a_vector():
    check = assert_compiled_equals_python
    vector = Integrator(x0=[0.0, 0.5, 0.0], upper=[1.0, 2.0, 3.0], lower=-1.0)
    xs, ms = np.array([1.0, 0.5, -1.0]), np.array([1.0, 0.0, -1.0])
    for callback in ("outputs", "modes", "derivatives", "zero_crossings"):
        check(vector, callback, 0.0, (V,), xs, None, ms)


def test_reset_integrator_crossings():
    """The reset input's crossing signal (one per element) and the pending reset's, after
    the limits' ones when limited; the pending one rises just after d[0] (pending_signal)."""
    check = assert_compiled_equals_python
    reset = Integrator(reset="rising")
    for d in (np.array([UNSET, 0.0, -0.5]), np.array([0.25, 1.0, 0.5])):   # none or pending
        check(reset, "zero_crossings", 0.5, (1.0, -0.5), 0.3, d)
    limited = Integrator(upper=1.0, lower=-1.0, reset="falling")
    for x, m in ((1.0, 1.0), (0.2, 0.0)):
        check(limited, "zero_crossings", 0.5, (0.5, -0.25), x, np.array([0.1, 1.0, 0.0]), m)
    # the update: the first step (no last value), no jump, a jump over the trigger's 0
    # (pending at t), a pending one kept
    for d in (np.full(3, UNSET), np.array([UNSET, 0.0, 0.5]), np.array([UNSET, 0.0, -0.5]),
              np.array([0.25, 1.0, -0.5])):
        check(reset, "update", 0.5, (1.0, 0.75), 0.3, d)
    check(limited, "update", 0.5, (0.5, -0.25), 0.2, np.array([UNSET, 0.0, 0.5]), 0.0)


@pytest.mark.slow
def test_reset_integrator_crossings_of_a_vector():
    check = assert_compiled_equals_python
    vector = Integrator(x0=[0.0, 1.0, 2.0], reset="either")
    check(vector, "zero_crossings", 0.5, (V, 0.5), V, np.full(7, UNSET))      # a scalar trigger
    check(vector, "zero_crossings", 0.5, (V, V), V, np.full(7, UNSET))        # one per element
    limited = Integrator(x0=[0.0, 0.5, 0.0], upper=1.0, lower=-1.0, reset="rising")
    check(limited, "zero_crossings", 0.5, (V, V), np.array([1.0, 0.5, -1.0]), np.full(7, UNSET),
          np.array([1.0, 0.0, -1.0]))


def test_derivative():
    """Before the first major step (0), between steps, and at the last step's instant
    (the last value), for a scalar and a vector; the update's work state after it."""
    check = assert_compiled_equals_python
    block = Derivative()
    for d in (np.zeros(4), np.array([2.0, 0.5, 1.0, -3.0])):
        for t in (0.5, 0.75):
            check(block, "outputs", t, (1.5,), None, d)
            check(block, "update", t, (1.5,), None, d)


@pytest.mark.slow
def test_derivative_of_a_vector():
    check = assert_compiled_equals_python
    block = Derivative()
    dv = np.concatenate(([3.0, 0.5], V, -V))
    for d in (np.zeros(8), dv):
        for t in (0.5, 0.75):
            check(block, "outputs", t, (2 * V,), None, d)
            check(block, "update", t, (2 * V,), None, d)


def delay_history(block, times, signal):
    """TransportDelay's work state after major steps at `times` (its own update)."""
    d = np.zeros(3 + block.buffer_size * (1 + block.initial_output.size))
    for t in times:
        d = block.update(t, (signal(t),), None, d)
    return d


def test_transport_delay():
    """Before the start (initial_output), interpolated, extrapolated beyond the history,
    and with one stored point; the crossing before and after the start."""
    check = assert_compiled_equals_python
    block = TransportDelay(delay=0.5, initial_output=-1.0, buffer_size=8)
    empty = np.zeros(3 + 8 * 2)
    check(block, "outputs", 0.2, (0.0,), None, empty)
    check(block, "zero_crossings", 0.2, (0.0,), None, empty)
    one = delay_history(block, [0.0], np.sin)
    check(block, "zero_crossings", 0.2, (0.0,), None, one)
    history = delay_history(block, [0.0, 0.2, 0.4, 0.6], np.sin)
    for t in (0.55, 0.8, 1.05, 1.3):     # at the first point, between, beyond the last
        check(block, "outputs", t, (0.0,), None, history)
    check(block, "zero_crossings", 0.7, (0.0,), None, history)
    one[1] = 1.0        # started on a single point (a delay shorter than the first step)
    check(block, "outputs", 0.7, (0.0,), None, one)
    # the update: appending, replacing a point at the same instant, dropping the points
    # before the last one at or before t − delay
    for t, d in ((0.0, empty), (0.2, one), (0.6, history), (0.8, history), (1.3, history)):
        check(block, "update", t, (np.sin(t),), None, d)


def test_transport_delay_refuses_a_full_history():
    # 3 points within one delay of 0.5 s do not fit a buffer of 2 (the message: Python's)
    block = TransportDelay(delay=0.5, buffer_size=2)
    with pytest.raises(SimulationError, match=r"^TransportDelay: the history needs more "
                       r"than buffer_size = 2 samples at t = 0\.2 s \(delay 0\.5 s\); raise "
                       r"parameter 'buffer_size'$"):
        delay_history(block, [0.0, 0.1, 0.2], np.sin)


@pytest.mark.slow
def test_transport_delay_of_a_vector():
    check = assert_compiled_equals_python
    block = TransportDelay(delay=0.5, initial_output=[1.0, 2.0, 3.0], buffer_size=8)
    check(block, "outputs", 0.2, (V,), None, np.zeros(3 + 8 * 4))
    history = delay_history(block, [0.0, 0.2, 0.4, 0.6], lambda t: V * t)
    for t in (0.55, 0.8, 1.3):
        check(block, "outputs", t, (V,), None, history)
    matrix = TransportDelay(delay=0.5, initial_output=[[1.0, 2.0], [3.0, 4.0]], buffer_size=4)
    check(matrix, "outputs", 0.2, (np.ones((2, 2)),), None, np.zeros(3 + 4 * 5))
    check(matrix, "outputs", 0.8, (np.ones((2, 2)),), None,
          delay_history(matrix, [0.0, 0.4], lambda t: np.eye(2) * t))


def test_continuous_channels():
    """TransferFunction and ZeroPole act element-wise: one state row per element."""
    check = assert_compiled_equals_python
    tf = TransferFunction(num=[1.0, 2.0], den=[1.0, 3.0, 2.0])
    x = np.array([0.3, -0.1])
    check(tf, "outputs", 0.0, (0.0,), x, None)          # strictly proper: no feedthrough
    check(tf, "derivatives", 0.0, (0.7,), x, None)
    check(TransferFunction(num=[2.0, 1.0], den=[1.0, 4.0]), "outputs", 0.0, (0.7,),
          np.array([0.2]), None)                       # biproper: feedthrough
    xs = np.array([[0.3, -0.1], [0.0, 1.0], [2.0, 0.5]])   # one state row per element
    check(tf, "outputs", 0.0, (0.0,), xs, None)
    check(tf, "derivatives", 0.0, (V,), xs, None)
    check(TransferFunction(num=[2.0, 1.0], den=[1.0, 4.0]), "outputs", 0.0, (V,),
          np.array([[0.2], [0.1], [-0.3]]), None)
    check(TransferFunction(num=[3.0], den=[1.0]), "outputs", 0.0, (V,), None, None)  # a gain
    check(ZeroPole(zeros=[-1.0], poles=[-2.0, -3.0], gain=4.0), "outputs", 0.0, (0.0,), x, None)


def test_discrete_linear_systems_share_the_kernels():
    check = assert_compiled_equals_python
    d = np.array([0.4, 0.1])
    tf = DiscreteTransferFunction(num=[1.0, 0.5], den=[1.0, -0.5, 0.06], sample_time=0.1)
    check(tf, "outputs", 0.0, (0.0,), None, d)
    check(tf, "update", 0.0, (0.3,), None, d)
    ss = DiscreteStateSpace(A=[[0.5, 0.1], [0.0, 0.2]], B=[[1.0], [0.5]], C=[[1.0, -1.0]],
                            D=[[0.25]], sample_time=0.1)
    check(ss, "outputs", 0.0, (0.3,), None, d)
    check(ss, "update", 0.0, (0.3,), None, d)


def test_math_operations():
    check = assert_compiled_equals_python
    check(Gain(gain=-3.0), "outputs", 0.0, (2.0,), None, None)
    check(Gain(gain=[1.0, 2.0, 3.0]), "outputs", 0.0, (V,), None, None)
    check(Gain(gain=[[1.0, 2.0, 0.0], [3.0, 4.0, 1.0]], multiplication="matrix"), "outputs",
          0.0, (V,), None, None)
    check(Sum("-"), "outputs", 0.0, (V,), None, None)             # the sum of the elements
    check(Sum("-"), "outputs", 0.0, (2.0,), None, None)
    check(Sum("+-"), "outputs", 0.0, (1.0, 0.25), None, None)
    check(Sum("+-"), "outputs", 0.0, (V, 1.0), None, None)         # broadcast
    check(Sum("+--"), "outputs", 0.0, (1.0, 0.25, 4.0), None, None)
    check(Sum("-+-+"), "outputs", 0.0, (V, V, 2 * V, 1.0), None, None)
    check(Sum("+-+-+"), "outputs", 0.0, (1.0, V, 3.0, 4.0, 5.5), None, None)   # mixed types
    check(Sum("++++++++-"), "outputs", 0.0, tuple(float(i) for i in range(9)), None, None)


def test_products():
    check = assert_compiled_equals_python
    check(Product("*/"), "outputs", 0.0, (3.0, 4.0), None, None)
    check(Product("/*"), "outputs", 0.0, (V, 2.0), None, None)
    check(Product("**/"), "outputs", 0.0, (V, 1.5, 2 * V), None, None)   # mixed types
    check(Product("*/**"), "outputs", 0.0, (V, V, 2 * V, V), None, None)


def test_abs():
    check = assert_compiled_equals_python
    for m in (UNSET, 1.0, -1.0):
        check(Abs(), "outputs", 0.0, (-2.0,), None, None, m)
    check(Abs(), "outputs", 0.0, (V,), None, None, np.array([UNSET, 1.0, -1.0]))
    check(Abs(), "modes", 0.0, (-2.0,), None, None, UNSET)
    check(Abs(), "modes", 0.0, (V,), None, None, np.ones(3))
    check(Abs(), "zero_crossings", 0.0, (V,), None, None, np.ones(3))


def test_math_functions():
    check = assert_compiled_equals_python
    positive = np.array([0.5, 2.0, 3.0])
    for name in ("exp", "log", "log10", "pow10", "sqrt", "square", "reciprocal"):
        check(MathFunction(function=name), "outputs", 0.0, (0.7,), None, None)
        check(MathFunction(function=name), "outputs", 0.0, (positive,), None, None)
    for name in ("pow", "mod", "rem", "hypot"):
        check(MathFunction(function=name), "outputs", 0.0, (2.5, -0.75), None, None)
        check(MathFunction(function=name), "outputs", 0.0, (positive, -0.75), None, None)
    for name in ("sin", "cos", "tan", "asin", "acos", "atan", "sinh", "cosh", "tanh", "asinh",
                 "atanh"):
        check(Trig(function=name), "outputs", 0.0, (0.3,), None, None)
        check(Trig(function=name), "outputs", 0.0, (V / 4,), None, None)
    check(Trig(function="acosh"), "outputs", 0.0, (1.5,), None, None)
    check(Trig(function="acosh"), "outputs", 0.0, (positive + 1,), None, None)
    check(Trig(function="atan2"), "outputs", 0.0, (1.0, -2.0), None, None)
    check(Trig(function="atan2"), "outputs", 0.0, (V, -2.0), None, None)


# ---- lookup tables, MinMax, matrix products, FromTable, WhiteNoise ---------------------------

BP, TAB = [0.0, 1.0, 2.0, 4.0], [0.0, 1.0, 4.0, 2.0]
BELOW_INSIDE_ABOVE = (-1.0, 0.0, 0.5, 1.0, 3.0, 4.0, 6.0)   # and on the breakpoints


def test_lookup_1d_linear_below_inside_and_above_the_table():
    """Spot values from the table's definition: linear between breakpoints, held (clip)
    or the end segment continued (extrapolate) outside."""
    clip = Lookup1D(breakpoints=BP, table=TAB)
    ext = Lookup1D(breakpoints=BP, table=TAB, extrapolation="extrapolate")
    for v in BELOW_INSIDE_ABOVE:
        check(clip, "outputs", 0.0, (v,), None, None)
        check(ext, "outputs", 0.0, (v,), None, None)
    assert [clip.outputs(0.0, (v,), None, None) for v in (-1.0, 0.5, 3.0, 6.0)] == [
        0.0, 0.5, 3.0, 2.0]
    assert ext.outputs(0.0, (-1.0,), None, None) == -1.0 and \
        ext.outputs(0.0, (6.0,), None, None) == 0.0


@pytest.mark.slow
def test_lookup_1d_nearest_and_cubic():
    """nearest: the closest breakpoint's value; cubic: scipy's not-a-knot CubicSpline,
    which the kernel evaluates bit for bit, at the clipped input or beyond."""
    from scipy.interpolate import CubicSpline
    spline = CubicSpline(BP, TAB)
    for extrapolation in ("clip", "extrapolate"):
        nearest = Lookup1D(breakpoints=BP, table=TAB, method="nearest",
                           extrapolation=extrapolation)
        cubic = Lookup1D(breakpoints=BP, table=TAB, method="cubic", extrapolation=extrapolation)
        for v in BELOW_INSIDE_ABOVE:
            check(nearest, "outputs", 0.0, (v,), None, None)
            at = min(max(v, 0.0), 4.0) if extrapolation == "clip" else v
            assert check(cubic, "outputs", 0.0, (v,), None, None) == float(spline(at))
        assert nearest.outputs(0.0, (2.9,), None, None) == 4.0


@pytest.mark.slow
def test_lookup_1d_arrays():
    v = np.array([[-1.0, 0.5, 1.0], [3.0, 4.0, 6.0]])
    for extrapolation in ("clip", "extrapolate"):
        for method in ("linear", "nearest", "cubic"):
            check(Lookup1D(breakpoints=BP, table=TAB, method=method,
                           extrapolation=extrapolation), "outputs", 0.0, (v,), None, None)


def test_lookup_nd_linear_of_scalars_is_a_kernel():
    """Bilinear on a 2×3 grid: at (0.5, 1.5) the mean of the cell's corners 1, 2, 2, 3 is
    2.0; clipped outside the grid, or the edge cells continued (extrapolate)."""
    grid = dict(breakpoints=[[0.0, 1.0], [0.0, 1.0, 2.0]],
                table=[[0.0, 1.0, 2.0], [1.0, 2.0, 3.0]])
    clip, ext = LookupND(**grid), LookupND(**grid, extrapolation="extrapolate")
    assert check(clip, "outputs", 0.0, (0.5, 1.5), None, None) == 2.0
    assert check(clip, "outputs", 0.0, (-1.0, 5.0), None, None) == 2.0    # held at (0, 2)
    assert check(ext, "outputs", 0.0, (-1.0, 5.0), None, None) == 4.0     # −1 + 5
    assert check(ext, "outputs", 0.0, (2.0, 0.25), None, None) == 2.25
    assert LookupND(**grid, method="nearest").shape_kernels(((), ())) == {}   # scipy's


def test_minmax_each_function_of_one_input():
    """The selected element (a mode) and its value; each other element's zero-crossing
    signal is how far it is from overtaking (−1 for the selected one). min and max share
    the kernels (a sign)."""
    for function, best, pick in (("max", 2, 3.0), ("min", 1, -2.0)):
        one = MinMax(function=function)
        assert check(one, "modes", 0.0, (V,), None, None, UNSET) == best
        for m in (UNSET, float(best), 0.0):        # undecided, decided, held elsewhere
            check(one, "outputs", 0.0, (V,), None, None, m)
            check(one, "zero_crossings", 0.0, (V,), None, None, m)
        assert check(one, "outputs", 0.0, (V,), None, None, UNSET) == pick
    np.testing.assert_array_equal(
        check(MinMax(function="max"), "zero_crossings", 0.0, (V,), None, None, 2.0),
        [-2.5, -5.0, -1.0])


@pytest.mark.slow
def test_minmax_of_two_scalars():
    for function in ("max", "min"):
        two = MinMax(function=function, inputs=2)
        assert check(two, "modes", 0.0, (1.0, -2.0), None, None, UNSET) == (
            0.0 if function == "max" else 1.0)
        for m in (UNSET, 0.0, 1.0):
            check(two, "outputs", 0.0, (1.0, -2.0), None, None, m)
            check(two, "zero_crossings", 0.0, (1.0, -2.0), None, None, m)
        assert check(MinMax(function=function), "outputs", 0.0, (-4.0,), None, None,
                     UNSET) == -4.0


@pytest.mark.slow
def test_minmax_of_mixed_and_many_inputs():
    M = np.array([[1.0, -1.0, 0.0], [2.0, 5.0, -3.0]])
    for function in ("max", "min"):
        for n, u in ((2, (V, 1.0)), (3, (0.5, M, V)), (4, (1.0, 3.0, -1.0, 2.0))):
            block = MinMax(function=function, inputs=n)
            shape = np.broadcast_shapes(*(np.shape(v) for v in u))
            m = check(block, "modes", 0.0, u, None, None,
                      np.full(shape, UNSET) if shape else UNSET)
            for held in (m, np.zeros(np.shape(m)) if np.ndim(m) else 0.0):
                check(block, "outputs", 0.0, u, None, None, held)
                check(block, "zero_crossings", 0.0, u, None, None, held)


def test_dot_product():
    assert check(DotProduct(), "outputs", 0.0, (V, V), None, None) == 13.25   # Σ v·v


@pytest.mark.slow
def test_matrix_products():
    """M⁻¹·v solves M·y = v; v·v and M @ v by the definitions."""
    M, v = np.array([[2.0, 1.0], [0.5, 3.0]]), np.array([1.0, 2.0])
    y = check(Product("/*", multiplication="matrix"), "outputs", 0.0, (M, v), None, None)
    np.testing.assert_allclose(M @ y, v, rtol=1e-14)
    assert check(DotProduct(), "outputs", 0.0, (2.0, 3.0), None, None) == 6.0
    np.testing.assert_array_equal(check(MatrixMultiply(), "outputs", 0.0, (M, v), None, None),
                                  [4.0, 6.5])
    assert MatrixMultiply().shape_kernels(((2, 2, 2), (2, 2))) == {}   # stacks: numpy's
    check(Product("*", multiplication="matrix"), "outputs", 0.0, (M,), None, None)
    check(Product("/", multiplication="matrix"), "outputs", 0.0, (M,), None, None)
    check(Product("**/", multiplication="matrix"), "outputs", 0.0, (M, M, M), None, None)
    check(Product("*//*", multiplication="matrix"), "outputs", 0.0, (M, M, M, M), None, None)
    check(Product("**", multiplication="matrix"), "outputs", 0.0, (v, M), None, None)
    check(MatrixMultiply(), "outputs", 0.0, (v, v), None, None)
    check(MatrixMultiply(), "outputs", 0.0, (M, M), None, None)
    check(DotProduct(), "outputs", 0.0, (M, M), None, None)


T3, V3 = [0.0, 1.0, 3.0], [1.0, 3.0, 2.0]


def test_from_table_below_inside_and_after_the_samples():
    """Linear between samples (2.5 at t = 0.75), the last sample held or the last segment
    continued (extrapolate: 2 − 0.5·(t − 3)), zero-order: the last sample at or before t."""
    held = FromTable(T3, V3)
    ext = FromTable(T3, V3, after_end="extrapolate")
    zoh = FromTable(T3, V3, interpolation="zero_order")
    for t in (-0.5, 0.0, 0.75, 1.0, 2.0, 3.0, 5.0):
        for block in (held, ext, zoh):
            check(block, "modes", t, (), None, None, UNSET)
            check(block, "outputs", t, (), None, None, UNSET)
    assert check(held, "outputs", 0.75, (), None, None, UNSET) == 2.5
    assert check(held, "outputs", 5.0, (), None, None, UNSET) == 2.0
    assert check(ext, "outputs", 5.0, (), None, None, UNSET) == 1.0
    assert check(zoh, "outputs", 2.0, (), None, None, UNSET) == 3.0
    assert check(zoh, "outputs", 2.0, (), None, None, 1.0) == 1.0          # the held segment
    assert check(held, "outputs", 3.5, (), None, None, 2.0) == 1.75        # segment 2 continued


@pytest.mark.slow
def test_from_table_unlocated_and_of_vectors():
    for kind in ({}, {"after_end": "extrapolate"}, {"interpolation": "zero_order"}):
        unlocated = FromTable(T3, V3, locate_breakpoints=False, **kind)
        rows = FromTable(T3, [[1.0, 0.0], [3.0, 1.0], [2.0, 2.0]], **kind)
        for t in (-0.5, 0.75, 2.0, 5.0):
            check(unlocated, "outputs", t, (), None, None)
            check(rows, "outputs", t, (), None, None, UNSET)


def test_white_noise_reads_the_samples_drawn_at_the_hits():
    """The kernel gives the work state's sample: the start's before t_start, sample n from
    it on; the samples themselves are the seeded sequence (drawn in Python)."""
    noise = WhiteNoise(power=0.02, sample_time=0.01, seed=5)
    d = np.array([3.0, 0.02, noise.sample(2), noise.sample(3)])
    assert check(noise, "outputs", 0.02, (), None, d) == noise.sample(2)
    assert check(noise, "outputs", 0.03, (), None, d) == noise.sample(3)
    assert "update" not in kernels_of(noise)                 # it draws: Python
    np.testing.assert_array_equal(noise.update(0.03, (), None, d),
                                  [4.0, 0.02, noise.sample(2), noise.sample(4)])


@pytest.mark.slow
def test_white_noise_vector():
    noise = WhiteNoise(power=[0.01, 0.04], sample_time=0.5, seed=9)
    d = np.concatenate([[1.0, 0.0], noise.sample(0), noise.sample(1)])
    np.testing.assert_array_equal(check(noise, "outputs", 0.5, (), None, d), noise.sample(1))


def test_the_methods_others_call_give_the_kernels_values():
    """Linearisation and loop solving call a block's bound callbacks: sources whose
    segments are kernels answer through them (values from the definitions)."""
    assert Step(step_time=1.0, initial=-1.0, final=2.0).outputs(0.5, (), None, None) == -1.0
    assert Step(step_time=1.0, final=2.0).outputs(1.5, (), None, None, 1.0) == 2.0
    pulse = PulseGenerator(amplitude=2.0, period=1.0, pulse_width=50.0)
    assert pulse.outputs(0.25, (), None, None) == 2.0 and pulse.outputs(0.75, (), None, None) == 0
    assert Ramp(slope=2.0, start_time=1.0).outputs(3.0, (), None, None, 1.0) == 4.0
    square = SignalGenerator(waveform="square", amplitude=1.5, frequency=np.pi)  # period 2 s
    assert square.outputs(1.5, (), None, None) == -1.5


def test_sinks():
    check = assert_compiled_equals_python
    for block in (Stop(), Assertion()):
        check(block, "zero_crossings", 0.0, (-2.0,), None, None)
        check(block, "zero_crossings", 0.0, (V,), None, None)


def test_every_converted_block_declares_a_kernel_for_each_numeric_callback():
    """The list the report gives: these blocks run with no fallback."""
    names = {type(b).__name__: sorted(kernels_of(b)) for b in (
        Constant(), Clock(), Sine(), Chirp(), Step(), Ramp(), Integrator(), Gain(), Sum(),
        TransferFunction(num=[1.0], den=[1.0, 1.0]), Stop(), Assertion())}
    assert names == {
        "Constant": ["outputs"], "Clock": ["outputs"], "Sine": ["outputs"], "Chirp": ["outputs"],
        "Step": ["modes", "outputs"], "Ramp": ["modes", "outputs"],
        "Integrator": ["derivatives", "outputs"], "Gain": ["outputs"], "Sum": ["outputs"],
        "TransferFunction": ["derivatives", "outputs"], "Stop": ["zero_crossings"],
        "Assertion": ["zero_crossings"]}


def test_pid():
    """Every anti-windup variant, scalar and vector, the clamping mode undecided (UNSET)
    and held. The hand value: Kp·e + I + Kd·N·(e − f) = 2·0.5 + 0.1 + 0.3·10·(0.5 − 0.2)
    = 2.0 is within ±5, so out = 2.0; I' = Ki·e = 0.5, f' = N·(e − f) = 3.0."""
    check = assert_compiled_equals_python
    x = np.array([0.1, 0.2])
    limited = PID(Kp=2.0, Ki=1.0, Kd=0.3, N=10.0, upper=5.0, lower=-5.0)
    assert check(limited, "outputs", 0.0, (0.5,), x, None) == 2.0
    np.testing.assert_allclose(check(limited, "derivatives", 0.0, (0.5,), x, None), [0.5, 3.0])
    for e in (0.5, 4.0, -4.0):   # inside, above and below the limits
        check(limited, "zero_crossings", 0.0, (e,), x, None)
        check(PID(Kp=2.0, Ki=1.0, upper=1.0, anti_windup="back_calculation", Kb=2.0),
              "derivatives", 0.0, (e,), x[:1], None)
        clamped = PID(Kp=2.0, Ki=1.0, upper=1.0, lower=-1.0, anti_windup="clamping")
        for mode in (UNSET, 1.0, -1.0, 0.0):
            check(clamped, "derivatives", 0.0, (e,), x[:1], mode)
        check(clamped, "update", 0.0, (e,), x[:1], UNSET)
    check(PID(Kp=0.0, Ki=2.0, upper=0.05), "outputs", 0.0, (0.5,), x[:1], None)  # I alone


@pytest.mark.slow
def test_pid_of_a_vector():
    """Vector gains and a vector error (numba compiles each array signature anew)."""
    check = assert_compiled_equals_python
    X = np.array([[0.1, 0.2], [0.3, -0.1], [0.0, 0.5]])
    vector = PID(Kp=[1.0, 2.0, 3.0], Ki=0.5, Kd=0.1, upper=[1.0, 2.0, 3.0], lower=-1.0)
    check(vector, "outputs", 0.0, (V,), X, None)
    check(vector, "derivatives", 0.0, (V,), X, None)
    check(vector, "zero_crossings", 0.0, (V,), X, None)
    scalar_gain = PID(Kp=2.0, Ki=1.0, upper=1.0, lower=-1.0, anti_windup="clamping")
    check(scalar_gain, "derivatives", 0.0, (V,), X[:, :1], np.array([UNSET, 1.0, -1.0]))
