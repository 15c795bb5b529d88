"""The discrete blocks' kernels (block contract point 11) compiled by numba give the values
of the same functions run as plain Python (the normal mode), for every integration
method, limit and anti-windup branch. The spot values beside them are worked by hand
from the blocks' difference equations (Simulink's Discrete library). Scalar signals in
the fast tier; array signals compile numpy's broadcasting, seconds each: slow tier."""

import numpy as np
import pytest

from blocks import DiscreteIntegrator, DiscretePID, Memory, UnitDelay, ZeroOrderHold
from tests.kernel_check import assert_compiled_equals_python as check

A = np.array


def test_delays_and_hold_pass_state_and_input():
    for block in (UnitDelay(x0=1.0, sample_time=0.1), Memory(x0=1.0)):
        assert check(block, "outputs", 0.0, (2.0,), None, 1.0) == 1.0     # the held value
        assert check(block, "update", 0.0, (2.0,), None, 1.0) == 2.0      # the new input
    assert check(ZeroOrderHold(sample_time=0.1), "outputs", 0.0, (2.0,), None, None) == 2.0


@pytest.mark.slow
def test_delays_and_hold_arrays():
    delay = UnitDelay(x0=[1.0, 2.0], sample_time=0.1)
    np.testing.assert_array_equal(
        check(delay, "outputs", 0.0, (A([3.0, 4.0]),), None, A([1.0, 2.0])), [1.0, 2.0])
    check(delay, "update", 0.0, (A([3.0, 4.0]),), None, A([1.0, 2.0]))
    check(ZeroOrderHold(sample_time=0.1), "outputs", 0.0, (A([3.0, 4.0]),), None, None)


@pytest.mark.parametrize("method, expected", [
    ("forward_euler", 2.3),      # y + K·Ts·in[n−1] = 2 + 0.1·3
    ("backward_euler", 2.4),     # y + K·Ts·in[n]   = 2 + 0.1·4
    ("trapezoidal", 2.35)])      # y + K·Ts·(in[n] + in[n−1])/2
def test_discrete_integrator_each_method(method, expected):
    integ = DiscreteIntegrator(method=method, sample_time=0.1)
    d = A([1.0, 2.0, 3.0])       # started, out[n−1], in[n−1]
    assert check(integ, "outputs", 0.0, (4.0,), None, d) == pytest.approx(expected, 1e-14)
    assert check(integ, "outputs", 0.0, (4.0,), None, A([0.0, 2.0, 3.0])) == 2.0  # first: x0
    new = check(integ, "update", 0.0, (4.0,), None, d)
    np.testing.assert_allclose(new, [1.0, expected, 4.0], rtol=1e-14)


def test_discrete_integrator_limits():
    integ = DiscreteIntegrator(upper=2.2, lower=-1.0, sample_time=0.1)
    assert check(integ, "outputs", 0.0, (0.0,), None, A([1.0, 2.0, 3.0])) == 2.2
    assert check(integ, "outputs", 0.0, (0.0,), None, A([1.0, -0.9, -3.0])) == -1.0


@pytest.mark.slow
def test_discrete_integrator_arrays():
    d = A([[1.0, 2.0, 3.0], [0.0, 5.0, 1.0]])
    for method in ("forward_euler", "trapezoidal"):
        integ = DiscreteIntegrator(method=method, upper=2.2, sample_time=0.1)
        np.testing.assert_allclose(check(integ, "outputs", 0.0, (A([4.0, 1.0]),), None, d)[1],
                                   5.0)     # not started: its x0
        check(integ, "update", 0.0, (A([4.0, 1.0]),), None, d)


# the work state (started, I, f, e[n−1], c[n−1], gate[n−1]) after a hit with e = 1, I = 0.5
STARTED = A([1.0, 0.5, 0.0, 1.0, 0.0, 1.0])


def test_pid_proportional_and_integral():
    pid = DiscretePID(Kp=1.0, Ki=2.0, sample_time=0.1)
    # forward Euler: I = 0.5 + Ts·Ki·e[n−1] = 0.7; out = Kp·e + I = 3 + 0.7
    assert check(pid, "outputs", 0.0, (3.0,), None, STARTED) == pytest.approx(3.7, 1e-14)
    new = check(pid, "update", 0.0, (3.0,), None, STARTED)
    # the filter, a = Ts·N = 10: f = f[n−1]·(1 − a) + a·e[n−1] = 10
    np.testing.assert_allclose(new, [1.0, 0.7, 10.0, 3.0, 0.0, 1.0], rtol=1e-14)


def test_pid_without_feedthrough_reads_no_input():
    pid = DiscretePID(Kp=0.0, Ki=2.0, sample_time=0.1)       # forward Euler, no Kp, no Kd
    assert not pid.output_ports[0].feedthrough
    assert check(pid, "outputs", 0.0, (0.0,), None, STARTED) == pytest.approx(0.7, 1e-14)
    new = check(pid, "update", 0.0, (3.0,), None, STARTED)
    assert new[3] == 3.0                                      # the error is stored


@pytest.mark.parametrize("anti_windup, c, gate", [
    ("none", 0.0, 1.0),
    ("clamping", 0.0, 0.0),               # saturated above and Ki·e > 0: stop integrating
    ("back_calculation", -0.7, 1.0)])     # Kb·(y − v) = 1·(3 − 3.7)
def test_pid_anti_windup_at_the_upper_limit(anti_windup, c, gate):
    pid = DiscretePID(Kp=1.0, Ki=2.0, upper=3.0, anti_windup=anti_windup, sample_time=0.1)
    assert check(pid, "outputs", 0.0, (3.0,), None, STARTED) == 3.0
    new = check(pid, "update", 0.0, (3.0,), None, STARTED)
    assert new[4] == pytest.approx(c, 1e-14) and new[5] == gate


def test_pid_derivative_filter_backward_euler():
    pid = DiscretePID(Kp=0.0, Kd=1.0, N=10.0, method="backward_euler", sample_time=0.1)
    # a = Ts·N = 1: f = (f[n−1] + a·e)/(1 + a) = 1.5; out = I + Kd·N·(e − f) = 0.5 + 10·1.5
    assert check(pid, "outputs", 0.0, (3.0,), None, STARTED) == pytest.approx(15.5, 1e-14)


@pytest.mark.slow
def test_pid_arrays():
    pid = DiscretePID(Kp=[1.0, 2.0], Ki=2.0, upper=3.0, anti_windup="clamping",
                      sample_time=0.1)
    d = np.stack([STARTED, STARTED])
    np.testing.assert_allclose(check(pid, "outputs", 0.0, (3.0,), None, d), [3.0, 3.0])
    check(pid, "update", 0.0, (A([3.0, -1.0]),), None, d)


@pytest.mark.slow
@pytest.mark.parametrize("anti_windup", ["none", "clamping", "back_calculation"])
def test_pid_anti_windup_kernels_without_feedthrough(anti_windup):
    """Each anti-windup method has its own update kernel (chosen in setup), with and
    without feedthrough. Without (Ki alone, forward Euler): out = I = 0.5 + 0.1·2·1 =
    0.7, above upper = 0.6: clamping stops integrating (Ki·e > 0), back-calculation
    stores Kb·(0.6 − 0.7)."""
    pid = DiscretePID(Kp=0.0, Ki=2.0, upper=0.6, anti_windup=anti_windup, sample_time=0.1)
    assert not pid.output_ports[0].feedthrough
    assert check(pid, "outputs", 0.0, (0.0,), None, STARTED) == 0.6
    new = check(pid, "update", 0.0, (3.0,), None, STARTED)
    c, gate = {"none": (0.0, 1.0), "clamping": (0.0, 0.0),
               "back_calculation": (-0.1, 1.0)}[anti_windup]
    assert new[4] == pytest.approx(c, abs=1e-14) and new[5] == gate
