"""Discrete blocks against scipy.signal (lfilter, dlsim) and the Simulink recurrences."""

from types import SimpleNamespace

import numpy as np
import pytest
from scipy import signal

import blocks
from blocksim import AlgebraicLoopError, ParameterError

from stdlib_helpers import at, run

TS = 0.1


def sampled(block, t_final=3.0, w=1.7, source=None):
    """Drive `block` with sin(w·t); returns (hit times, u[n], y[n]) at the block's hits."""
    src = source or blocks.Sine(frequency=w)
    r = run({"s": src, "b": block, "i": blocks.Integrator()}, [("s", "b"), ("s", "i")],
            t_final, solver="rk4", dt=TS)
    t = np.arange(int(round(t_final / TS)) + 1) * TS     # the hits, as the engine computes them
    return t, at(r, "s.out", t), at(r, "b.out", t)


def test_unit_delay_and_zero_order_hold():
    t, u, y = sampled(blocks.UnitDelay(x0=0.7, sample_time=TS))
    assert y[0] == 0.7
    np.testing.assert_array_equal(y[1:], u[:-1])
    r = run({"s": blocks.Sine(), "z": blocks.ZeroOrderHold(0.25), "i": blocks.Integrator()},
            [("s", "z"), ("s", "i")], 2.0, solver="rk4", dt=0.05)
    # held: the value at the latest hit k·0.25 <= t
    hold = np.sin(np.floor(r.t / 0.25 + 1e-9) * 0.25)
    np.testing.assert_allclose(r["z.out"], hold, atol=1e-15)


def test_memory_delays_by_one_major_step():
    r = run({"s": blocks.Sine(), "m": blocks.Memory(x0=-1.0), "i": blocks.Integrator()},
            [("s", "m"), ("s", "i")], 1.0, solver="rk4", dt=0.1)
    assert r["m.out"][0] == -1.0
    np.testing.assert_array_equal(r["m.out"][1:], r["s.out"][:-1])
    # driven by a discrete signal it is a unit delay at that rate
    t, u, y = sampled(blocks.Memory(), source=blocks.WhiteNoise(1.0, TS, seed=4))
    np.testing.assert_array_equal(y[1:], u[:-1])


@pytest.mark.parametrize("realization", ["controllable", "observable"])
def test_discrete_transfer_function_matches_lfilter(realization):
    num, den = [0.5, 0.2], [1.0, -1.2, 0.5]
    t, u, y = sampled(blocks.DiscreteTransferFunction(num, den, TS, realization=realization))
    # in powers of z^-1: (0.5 z^-1 + 0.2 z^-2) / (1 − 1.2 z^-1 + 0.5 z^-2)
    ref = signal.lfilter([0.0, 0.5, 0.2], den, u)
    np.testing.assert_allclose(y, ref, rtol=1e-12, atol=1e-14)


def test_biproper_discrete_transfer_function_has_feedthrough():
    num, den = [2.0, -1.0, 0.3], [1.0, -0.4, 0.1]
    blk = blocks.DiscreteTransferFunction(num, den, TS)
    assert blk.output_ports[0].feedthrough is True
    t, u, y = sampled(blk)
    np.testing.assert_allclose(y, signal.lfilter(num, den, u), rtol=1e-12, atol=1e-14)


def test_discrete_filter_uses_ascending_powers_of_inverse_z():
    b, a = [0.2, 0.3, 0.1], [2.0, -1.0]
    t, u, y = sampled(blocks.DiscreteFilter(b, a, TS))
    np.testing.assert_allclose(y, signal.lfilter(b, a, u), rtol=1e-12, atol=1e-14)
    with pytest.raises(ParameterError, match=r"DiscreteFilter: parameter 'den' must have a "
                                             r"nonzero first coefficient a0"):
        blocks.DiscreteFilter([1.0], [0.0, 1.0])


def test_discrete_state_space_matches_dlsim():
    A = np.array([[0.9, 0.1], [-0.2, 0.8]])
    B = np.array([[0.0], [0.1]])
    C = np.array([[1.0, 0.0], [0.3, 1.0]])
    D = np.array([[0.0], [0.5]])
    t, u, y = sampled(blocks.DiscreteStateSpace(A, B, C, D, x0=[1.0, 0.0], sample_time=TS))
    _, ref, _ = signal.dlsim((A, B, C, D, TS), u, x0=[1.0, 0.0])
    np.testing.assert_allclose(y, ref, rtol=1e-12, atol=1e-14)


def test_zero_order_hold_into_a_plant_equals_its_zoh_discretisation():
    # 1/(s + 1) behind a ZeroOrderHold is, at the hits, c2d(zoh): 0.0952/(z − 0.9048)
    r = run({"s": blocks.Sine(frequency=1.7), "z": blocks.ZeroOrderHold(TS),
             "p": blocks.TransferFunction([1.0], [1.0, 1.0])}, [("s", "z"), ("z", "p")], 3.0,
            solver="rk45", rtol=1e-11, atol=1e-13)
    num, den, _ = signal.cont2discrete(([1.0], [1.0, 1.0]), TS, method="zoh")
    t = np.arange(31) * TS
    u = np.sin(1.7 * t)
    ref = signal.lfilter(np.ravel(num), den, u)
    np.testing.assert_allclose(at(r, "p.out", t), ref, rtol=1e-8, atol=1e-12)


def feedback(plant):
    return {"r": blocks.Constant(1.0), "e": blocks.Sum("+-"), "p": plant}, \
        [("r", "e.in1"), ("e", "p"), ("p", "e.in2")]


def test_discrete_feedthrough_flags():
    parts, wires = feedback(blocks.DiscreteTransferFunction([0.5], [1.0, -0.5], TS))
    r = run(parts, wires, 1.0)
    # y[n+1] = 0.5·y[n] + 0.5·(1 − y[n]) = 0.5: from y[0] = 0, y[n] = 0.5·(1 − 0^n)
    assert r["p.out"][-1] == pytest.approx(0.5)
    parts, wires = feedback(blocks.DiscreteTransferFunction([1.0, 0.5], [1.0, -0.5], TS))
    with pytest.raises(AlgebraicLoopError):
        run(parts, wires, 1.0)


def integrator_reference(method, u, k=1.0, x0=0.0, lo=-np.inf, hi=np.inf):
    """Simulink's Discrete-Time Integrator output equations, y[0] = x0."""
    y = np.empty_like(u)
    y[0] = np.clip(x0, lo, hi)
    for n in range(1, len(u)):
        rate = {"forward_euler": u[n - 1], "backward_euler": u[n],
                "trapezoidal": (u[n] + u[n - 1]) / 2}[method]
        y[n] = np.clip(y[n - 1] + k * TS * rate, lo, hi)
    return y


@pytest.mark.parametrize("method", ["forward_euler", "backward_euler", "trapezoidal"])
def test_discrete_integrator_methods(method):
    blk = blocks.DiscreteIntegrator(method, gain=2.0, x0=0.3, sample_time=TS)
    assert blk.output_ports[0].feedthrough is (method != "forward_euler")
    t, u, y = sampled(blk)
    np.testing.assert_allclose(y, integrator_reference(method, u, 2.0, 0.3), rtol=1e-13)
    blk = blocks.DiscreteIntegrator(method, x0=0.0, upper=0.2, lower=-0.05, sample_time=TS)
    t, u, y = sampled(blk)
    np.testing.assert_allclose(y, integrator_reference(method, u, 1.0, 0.0, -0.05, 0.2),
                               rtol=1e-13)
    assert y.max() == 0.2


def pid_reference_tf(Kp, Ki, Kd, N, method):
    """Kp + Ki·I(z) + Kd·N/(1 + N·I(z)) as num/den in z, by polynomial algebra."""
    ts = TS
    i_num, i_den = {"forward_euler": ([ts], [1.0, -1.0]),
                    "backward_euler": ([ts, 0.0], [1.0, -1.0]),
                    "trapezoidal": ([ts / 2, ts / 2], [1.0, -1.0])}[method]
    # Kd·N/(1 + N·I) = Kd·N·i_den / (i_den + N·i_num)
    d_num, d_den = Kd * N * np.array(i_den), np.polyadd(i_den, N * np.array(i_num))
    num = np.polyadd(np.polyadd(Kp * np.polymul(i_den, d_den),
                                Ki * np.polymul(i_num, d_den)),
                     np.polymul(d_num, i_den))
    den = np.polymul(i_den, d_den)
    return num, den


@pytest.mark.parametrize("method", ["forward_euler", "backward_euler", "trapezoidal"])
def test_discrete_pid_matches_its_transfer_function(method):
    Kp, Ki, Kd, N = 2.0, 3.0, 0.2, 5.0
    t, u, y = sampled(blocks.DiscretePID(Kp, Ki, Kd, N, TS, method))
    num, den = pid_reference_tf(Kp, Ki, Kd, N, method)
    num = np.concatenate([np.zeros(len(den) - len(num)), num])
    np.testing.assert_allclose(y, signal.lfilter(num, den, u), rtol=1e-10, atol=1e-12)


def test_discrete_pid_clamping():
    # e = 1 until 3.05 s, then −1 (between hits: see test_sample_times.py, event at sample hit);
    # v = 0.5·e + I with I[n] = I[n−1] + Ts·e[n−1] (forward Euler) unless clamped
    r = run({"e": blocks.Step(3.05, 1.0, -1.0),
             "c": blocks.DiscretePID(0.5, 1.0, sample_time=TS, upper=1.0, lower=-1.0,
                                     anti_windup="clamping"), "i": blocks.Integrator()},
            [("e", "c"), ("e", "i")], 4.0, solver="rk4", dt=TS)
    n = np.arange(41)
    y = at(r, "c.out", n * TS)
    # I reaches 0.5 at n = 5 (v = 1, saturated), then holds; at n = 31 v = −0.5 + 0.5
    expect = np.where(n <= 30, np.minimum(0.5 + TS * n, 1.0), -0.5 + 0.5 - TS * (n - 31))
    np.testing.assert_allclose(y, np.clip(expect, -1.0, 1.0), atol=1e-12)


def test_discrete_from_control_objects():
    fake = SimpleNamespace(num=[[np.array([0.5])]], den=[[np.array([1.0, -0.5])]], dt=0.2)
    blk = blocks.DiscreteTransferFunction.from_control(fake)
    assert blk.sample_time.period == 0.2
    fake_ss = SimpleNamespace(A=[[0.5]], B=[[1.0]], C=[[1.0]], D=[[0.0]], dt=True)
    with pytest.raises(ParameterError, match=r"DiscreteStateSpace.from_control: the system's "
                                             r"sample time is unspecified \(dt = True\); pass "
                                             r"sample_time="):
        blocks.DiscreteStateSpace.from_control(fake_ss)
    assert blocks.DiscreteStateSpace.from_control(fake_ss, sample_time=0.5).A.tolist() == [[0.5]]
    with pytest.raises(ParameterError, match=r"DiscreteTransferFunction.from_control: the "
                                             r"system is continuous-time; use "
                                             r"TransferFunction.from_control"):
        blocks.DiscreteTransferFunction.from_control(SimpleNamespace(num=[1.0], den=[1.0, 1.0],
                                                                     dt=0))


@pytest.mark.parametrize("make, message", [
    (lambda: blocks.UnitDelay(sample_time=-0.5),
     r"UnitDelay: parameter 'sample_time' must be > 0 \(discrete\), 0 \(continuous\), inf "
     r"\(constant\) or -1 \(inherited\), got period -0.5"),
    (lambda: blocks.UnitDelay(sample_time=0.0),
     r"UnitDelay: parameter 'sample_time' must be a discrete period > 0 s"),
    (lambda: blocks.DiscreteTransferFunction([1.0, 2.0, 3.0], [1.0, 0.5]),
     r"DiscreteTransferFunction: parameter 'num' has degree 2 but 'den' has degree 1"),
    (lambda: blocks.DiscreteStateSpace(np.eye(2), np.ones((2, 1)), np.ones((2, 3))),
     r"DiscreteStateSpace: parameter 'C' must have 2 columns"),
    (lambda: blocks.DiscretePID(sample_time=[0.1, 0.2]),
     r"DiscretePID: parameter 'sample_time' offset must satisfy 0 <= offset < period"),
    (lambda: blocks.DiscreteIntegrator(upper=0.0, lower=1.0),
     r"DiscreteIntegrator: parameter 'lower' must not exceed 'upper'"),
])
def test_discrete_bad_parameters(make, message):
    with pytest.raises(ParameterError, match=message):
        make()
