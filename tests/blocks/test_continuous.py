"""Continuous blocks against closed forms and scipy.signal."""

from types import SimpleNamespace

import numpy as np
import pytest
from scipy import signal

import blocks
from blocksim import AlgebraicLoopError, ParameterError, SimulationError

from stdlib_helpers import away_from, event_times, run

TIGHT = dict(solver="rk45", rtol=1e-10, atol=1e-12)


def relative_error(y, ref):
    return np.max(np.abs(np.asarray(y) - ref)) / np.max(np.abs(ref))


# ---- Integrator --------------------------------------------------------------------------

def test_integrator_limit_is_located_and_held():
    # in = cos(t): x = sin(t) until it reaches 0.5 at t = π/6, held while cos > 0,
    # then leaves the limit at t = π/2 as x = 0.5 + sin(t) − 1
    r = run({"c": blocks.Sine(phase=np.pi / 2), "i": blocks.Integrator(upper=0.5)},
            [("c", "i")], 3.0, **TIGHT)
    assert abs(event_times(r)[0] - np.pi / 6) < 1e-8
    t = r.t
    expect = np.where(t < np.pi / 6, np.sin(t), np.where(t < np.pi / 2, 0.5, np.sin(t) - 0.5))
    np.testing.assert_allclose(r["i.out"], expect, atol=1e-8)


@pytest.mark.parametrize("direction, resets", [
    ("rising", [1.0, 2.0]), ("falling", [1.5, 2.5]), ("either", [1.0, 1.5, 2.0, 2.5])])
def test_integrator_external_reset(direction, resets):
    # a square wave resets the state to x0 = 0.2 on its edges; the input is 1
    pulse = blocks.PulseGenerator(amplitude=1.0, period=1.0, pulse_width=50.0, phase_delay=1.0)
    r = run({"one": blocks.Constant(1.0), "p": pulse,
             "i": blocks.Integrator(x0=0.2, reset=direction)},
            [("one", "i.in"), ("p", "i.reset")], 2.9, solver="rk45")
    # the pulse jumps in its own event, so the reset comes 1e-12 s after each edge
    t = r.t
    since = t - np.array([max([s for s in resets if s <= tk], default=0.0) for tk in t])
    keep = away_from(t, resets, 1e-9)
    np.testing.assert_allclose(r["i.out"][keep], 0.2 + since[keep], atol=1e-9)


def test_integrator_limits_must_bracket_x0():
    with pytest.raises(ParameterError, match=r"Integrator: parameter 'x0' must lie within "
                                             r"\[lower, upper\]"):
        blocks.Integrator(x0=2.0, upper=1.0)


# ---- Derivative --------------------------------------------------------------------------

def test_derivative_is_the_difference_quotient_of_major_steps():
    r = run({"s": blocks.Sine(frequency=3.0), "dv": blocks.Derivative(),
             "i": blocks.Integrator()}, [("s", "dv"), ("dv", "i")], 1.0, solver="rk4", dt=1e-3)
    u, y, t = r["s.out"], r["dv.out"], r.t
    assert y[0] == 0.0            # Simulink: 0 at the first step
    np.testing.assert_allclose(y[1:], np.diff(u) / np.diff(t), rtol=1e-9)
    # ≈ 3·cos(3t) up to the backward difference's error 9·h/2
    np.testing.assert_allclose(y[1:], 3 * np.cos(3 * t[1:]), atol=9 * 1e-3 / 2 + 1e-6)


# ---- linear systems ------------------------------------------------------------------------

def lsim_of_sine(num_or_sys, t, w=1.3, x0=None):
    """scipy's lsim of the response to sin(w·t) on a fine grid, read at times t."""
    tf = np.linspace(0.0, t[-1], 40_001)     # output times lie on this grid
    _, y, _ = signal.lsim(num_or_sys, np.sin(w * tf), tf, X0=x0)
    return np.interp(t, tf, y) if np.ndim(y) == 1 else \
        np.column_stack([np.interp(t, tf, y[:, k]) for k in range(y.shape[1])])


def sine_into(block, t_final=8.0, w=1.3):
    times = np.linspace(0.0, t_final, 161)
    return run({"s": blocks.Sine(frequency=w), "b": block}, [("s", "b")], t_final,
               output_times=times, **TIGHT)


@pytest.mark.parametrize("realization", ["controllable", "observable"])
def test_transfer_function_matches_lsim(realization):
    num, den = [2.0, 3.0], [1.0, 0.8, 4.0]
    r = sine_into(blocks.TransferFunction(num, den, realization=realization))
    assert relative_error(r["b.out"], lsim_of_sine((num, den), r.t)) < 1e-6


def test_biproper_transfer_function_has_feedthrough_and_matches_lsim():
    num, den = [3.0, 1.0, 2.0], [2.0, 1.0, 5.0]     # D = 1.5
    tf = blocks.TransferFunction(num, den)
    assert tf.output_ports[0].feedthrough is True
    r = sine_into(tf)
    assert relative_error(r["b.out"], lsim_of_sine((num, den), r.t)) < 1e-6


def test_transfer_function_initial_state_matches_lsim():
    num, den = [1.0], [1.0, 0.5, 2.0]
    x0 = [0.3, -0.2]
    r = sine_into(blocks.TransferFunction(num, den, x0=x0))
    # scipy's tf2ss gives the same controllable canonical form, so X0 means the same
    A, B, C, D = signal.tf2ss(num, den)
    assert relative_error(r["b.out"], lsim_of_sine((A, B, C, D), r.t, x0=x0)) < 1e-6


def test_transfer_function_acts_on_each_channel():
    num, den = [1.0, 2.0], [1.0, 3.0, 1.0]
    times = np.linspace(0.0, 5.0, 51)
    r = run({"s": blocks.Sine(amplitude=[1.0, -2.0], frequency=1.3),
             "b": blocks.TransferFunction(num, den)}, [("s", "b")], 5.0, output_times=times,
            **TIGHT)
    ref = lsim_of_sine((num, den), r.t)
    assert relative_error(r["b.out"][:, 0], ref) < 1e-6
    assert relative_error(r["b.out"][:, 1], -2.0 * ref) < 1e-6


def test_state_space_mimo_matches_lsim():
    A = np.array([[0.0, 1.0], [-2.0, -0.4]])
    B = np.array([[0.0, 1.0], [1.0, 0.5]])
    C = np.array([[1.0, 0.0], [0.5, 1.0]])
    D = np.array([[0.0, 0.2], [0.0, 0.0]])
    times = np.linspace(0.0, 6.0, 121)
    r = run({"s": blocks.Sine(amplitude=[1.0, 0.5], frequency=[1.3, 0.7]),
             "b": blocks.StateSpace(A, B, C, D, x0=[0.1, 0.0])}, [("s", "b")], 6.0,
            output_times=times, **TIGHT)
    tf = np.linspace(0.0, 6.0, 120_001)
    U = np.column_stack([np.sin(1.3 * tf), 0.5 * np.sin(0.7 * tf)])
    _, y, _ = signal.lsim((A, B, C, D), U, tf, X0=[0.1, 0.0])
    ref = np.column_stack([np.interp(r.t, tf, y[:, k]) for k in range(2)])
    assert relative_error(r["b.out"], ref) < 1e-6


def test_zero_pole_matches_its_polynomials():
    # 3(s + 2) / ((s + 1 − 2j)(s + 1 + 2j)) = (3s + 6) / (s² + 2s + 5)
    zp = blocks.ZeroPole(zeros=[-2.0], poles=[-1 + 2j, -1 - 2j], gain=3.0)
    r = sine_into(zp)
    assert relative_error(r["b.out"], lsim_of_sine(([3.0, 6.0], [1.0, 2.0, 5.0]), r.t)) < 1e-6


def feedback_loop(plant):
    """r − y → plant → y, with a unit step reference."""
    return {"r": blocks.Step(0.0), "e": blocks.Sum("+-"), "p": plant}, \
        [("r", "e.in1"), ("e", "p"), ("p", "e.in2")]


def test_strictly_proper_transfer_function_in_a_loop_is_no_algebraic_loop():
    parts, wires = feedback_loop(blocks.TransferFunction([1.0], [1.0, 1.0]))
    r = run(parts, wires, 3.0, **TIGHT)
    # closed loop 1/(s + 2): unit step response (1 − e^{−2t})/2
    np.testing.assert_allclose(r["p.out"], (1 - np.exp(-2 * r.t)) / 2, atol=1e-9)


def test_proper_transfer_function_in_a_loop_is_an_algebraic_loop():
    parts, wires = feedback_loop(blocks.TransferFunction([1.0, 2.0], [1.0, 1.0]))
    with pytest.raises(AlgebraicLoopError):
        run(parts, wires, 1.0)
    parts, wires = feedback_loop(blocks.StateSpace([[-1.0]], [1.0], [1.0], 0.5))
    with pytest.raises(AlgebraicLoopError):
        run(parts, wires, 1.0)
    parts, wires = feedback_loop(blocks.StateSpace([[-1.0]], [1.0], [1.0]))
    run(parts, wires, 1.0)


@pytest.mark.parametrize("make, message", [
    (lambda: blocks.TransferFunction([1.0, 0.0, 1.0], [1.0, 1.0]),
     r"TransferFunction: parameter 'num' has degree 2 but 'den' has degree 1: an improper "
     r"transfer function cannot be simulated"),
    (lambda: blocks.TransferFunction([1.0], [0.0, 0.0]),
     r"TransferFunction: parameter 'den' must have a nonzero coefficient"),
    (lambda: blocks.TransferFunction([1.0], [1.0, 2.0, 3.0], x0=[1.0, 2.0, 3.0]),
     r"TransferFunction: parameter 'x0' must be a scalar or a vector of 2 values"),
    (lambda: blocks.StateSpace(np.eye(2), np.ones((3, 1)), np.ones((1, 2))),
     r"StateSpace: parameter 'B' must have 2 rows \(the size of A\), got shape \(3, 1\)"),
    (lambda: blocks.StateSpace(np.eye(2), np.ones((2, 1)), np.ones((1, 3))),
     r"StateSpace: parameter 'C' must have 2 columns \(the size of A\), got shape \(1, 3\)"),
    (lambda: blocks.StateSpace(np.eye(2), np.ones((2, 1)), np.ones((1, 2)), np.ones((2, 2))),
     r"StateSpace: parameter 'D' must have shape \(1, 1\) \(rows of C by columns of B\)"),
    (lambda: blocks.StateSpace(np.ones((2, 3)), np.ones((2, 1)), np.ones((1, 2))),
     r"StateSpace: parameter 'A' must be a square matrix, got shape \(2, 3\)"),
    (lambda: blocks.ZeroPole(poles=[-1 + 1j]),
     r"ZeroPole: parameter 'poles' complex values must come in conjugate pairs"),
    (lambda: blocks.ZeroPole(zeros=[1.0, 2.0], poles=[-1.0]),
     r"ZeroPole: parameter 'zeros' has degree 2 but 'poles' has degree 1"),
])
def test_linear_blocks_bad_parameters(make, message):
    with pytest.raises(ParameterError, match=message):
        make()


def test_from_control_with_python_control_like_objects():
    # python-control keeps SISO coefficients as num[0][0]; dt = 0 is continuous
    fake_tf = SimpleNamespace(num=[[np.array([2.0, 3.0])]], den=[[np.array([1.0, 0.8, 4.0])]],
                              dt=0)
    a = blocks.TransferFunction.from_control(fake_tf)
    np.testing.assert_array_equal(a.num, [2.0, 3.0])
    np.testing.assert_array_equal(a.den, [1.0, 0.8, 4.0])
    fake_ss = SimpleNamespace(A=np.array([[0.0, 1.0], [-1.0, -1.0]]), B=np.array([[0.0], [1.0]]),
                              C=np.array([[1.0, 0.0]]), D=np.array([[0.0]]), dt=0)
    s = blocks.StateSpace.from_control(fake_ss, x0=[1.0, 0.0])
    np.testing.assert_array_equal(s.A, fake_ss.A)
    assert s.x0.tolist() == [1.0, 0.0]
    # scipy's own LTI objects have the same attributes
    b = blocks.TransferFunction.from_control(signal.TransferFunction([1.0], [1.0, 2.0]))
    np.testing.assert_array_equal(b.den, [1.0, 2.0])
    with pytest.raises(ParameterError, match=r"TransferFunction.from_control: the system is "
                                             r"discrete-time \(dt = 0.1\); use "
                                             r"DiscreteTransferFunction.from_control"):
        blocks.TransferFunction.from_control(SimpleNamespace(num=[1.0], den=[1.0, 0.5], dt=0.1))
    with pytest.raises(ParameterError, match=r"only SISO systems"):
        blocks.TransferFunction.from_control(SimpleNamespace(
            num=[[[1.0], [2.0]]], den=[[[1.0, 1.0], [1.0, 2.0]]], dt=0))


def test_from_control_with_python_control_if_installed():
    control = pytest.importorskip("control")
    if not hasattr(control, "tf"):       # another module of that name on the path
        pytest.skip("python-control is not installed")
    sys = control.tf([2.0, 3.0], [1.0, 0.8, 4.0])
    np.testing.assert_allclose(blocks.TransferFunction.from_control(sys).den, [1.0, 0.8, 4.0])


# ---- TransportDelay ----------------------------------------------------------------------

def test_transport_delay_is_the_shifted_input():
    tau = 0.35
    r = run({"s": blocks.Sine(frequency=2.0), "dl": blocks.TransportDelay(tau, 0.25),
             "i": blocks.Integrator()}, [("s", "dl"), ("dl", "i")], 4.0, solver="rk45",
            rtol=1e-9, atol=1e-12, max_step=0.01, refine=1)   # a row per stored point
    assert abs(event_times(r)[0] - tau) < 1e-8
    t, y = r.t, r["dl.out"]
    before = t < tau - 1e-9
    assert np.all(y[before] == 0.25)
    after = t > tau + 1e-9
    # linear interpolation of stored points h apart errs by at most h²/8·max|u''| (= 4)
    h = np.max(np.diff(t))
    err = np.abs(y[after] - np.sin(2.0 * (t[after] - tau)))
    assert err.max() <= h ** 2 / 8 * 4.0 + 1e-9


def test_transport_delay_shorter_than_the_step_extrapolates():
    # fixed step 0.1 s, delay 0.04 s: t − τ lies in the step not yet stored
    r = run({"s": blocks.Sine(frequency=2.0), "dl": blocks.TransportDelay(0.04),
             "i": blocks.Integrator()}, [("s", "dl"), ("dl", "i")], 1.0, solver="rk4", dt=0.1)
    # the history holds the input at each major step (the grid and the event at 0.04 s)
    ts, first = np.unique(r.t, return_index=True)
    us = r["s.out"][first]
    for k in range(3, len(ts)):
        # at ts[k] the history ends at ts[k-1]: extrapolate its last two points
        s = ts[k] - 0.04
        expect = us[k - 1] + (s - ts[k - 1]) / (ts[k - 1] - ts[k - 2]) * (us[k - 1] - us[k - 2])
        assert r["dl.out"][r.t == ts[k]][-1] == pytest.approx(expect, rel=1e-12)


def test_transport_delay_in_a_feedback_loop():
    # x' = −x(t − 1), x = 1 for t <= 0: by the method of steps x(t) = 1 − t on [0, 1] and
    # 1 − t + (t − 1)²/2 on [1, 2]
    r = run({"dl": blocks.TransportDelay(1.0, 1.0), "g": blocks.Gain(-1.0),
             "x": blocks.Integrator(1.0)}, [("x", "dl"), ("dl", "g"), ("g", "x")], 2.0,
            solver="rk45", rtol=1e-9, atol=1e-12, max_step=0.01)
    t = r.t
    expect = np.where(t <= 1.0, 1.0 - t, 1.0 - t + (t - 1.0) ** 2 / 2)
    # history interpolation error ≤ h²/8·max|x''| (= 1) integrated over 1 s
    h = np.max(np.diff(t))
    np.testing.assert_allclose(r["x.out"], expect, atol=h ** 2 / 8 + 1e-8)


def test_transport_delay_buffer_overflow_names_the_parameter():
    with pytest.raises(SimulationError, match=r"TransportDelay: the history needs more than "
                                              r"buffer_size = 16 samples.*raise parameter "
                                              r"'buffer_size'"):
        run({"s": blocks.Sine(), "dl": blocks.TransportDelay(1.0, buffer_size=16),
             "i": blocks.Integrator()}, [("s", "dl"), ("dl", "i")], 2.0, solver="rk4", dt=0.01)


def test_transport_delay_vector_signal_needs_a_vector_initial_output():
    r = run({"s": blocks.Sine(amplitude=[1.0, 2.0]),
             "dl": blocks.TransportDelay(0.5, [0.0, 0.0]), "i": blocks.Integrator()},
            [("s", "dl"), ("dl", "i")], 2.0, solver="rk4", dt=0.01)
    late = r.t > 0.6
    np.testing.assert_allclose(r["dl.out"][late, 1], 2 * np.sin(r.t[late] - 0.5), atol=1e-4)


# ---- PID ---------------------------------------------------------------------------------

def pid_on(pid, error, t_final=3.0, **options):
    return run({"e": error, "c": pid, "i": blocks.Integrator()}, [("e", "c"), ("c", "i")],
               t_final, **{**TIGHT, **options})


def test_pid_step_response_is_analytic():
    Kp, Ki, Kd, N = 2.0, 1.5, 0.4, 20.0
    r = pid_on(blocks.PID(Kp, Ki, Kd, N), blocks.Constant(1.0))
    t = r.t
    # e = 1: Kp + Ki·t + Kd·N·e^{−N t} (the filter state starts at 0)
    np.testing.assert_allclose(r["c.out"], Kp + Ki * t + Kd * N * np.exp(-N * t),
                               rtol=1e-8, atol=1e-9)


def test_pid_starts_in_equilibrium_from_its_initial_integral():
    r = pid_on(blocks.PID(Kp=400.0, Ki=1200.0, Kd=20.0, initial_integral=7.5),
               blocks.Constant(0.0), 1.0)
    assert np.all(r["c.out"] == 7.5)


def saturating_pid(anti_windup, **extra):
    # e = +1 until 3 s, then −1; v = 0.5·e + I; limits ±1. The switching instants (0.5,
    # 3, 4, 4.5 s) lie on the rk4 grid, which integrates the piecewise-constant I' exactly.
    error = blocks.Step(3.0, initial=1.0, final=-1.0)
    pid = blocks.PID(Kp=0.5, Ki=1.0, upper=1.0, lower=-1.0, anti_windup=anti_windup, **extra)
    return pid_on(pid, error, 6.0, solver="rk4", dt=0.01)


def test_pid_without_anti_windup_winds_up():
    r = saturating_pid("none")
    t, y, i = r.t, r["c.out"], r.state("c")
    # I = t up to 3 s, then 6 − t; out = clip(±0.5 + I) stays at 1 until 0.5 + ... = 1 at 4.5 s
    np.testing.assert_allclose(i, np.where(t < 3.0, t, 6.0 - t), atol=1e-9)
    late = away_from(t, [0.5, 3.0, 4.5], 1e-6)
    expect = np.clip(np.where(t < 3.0, 0.5 + t, -0.5 + 6.0 - t), -1.0, 1.0)
    np.testing.assert_allclose(y[late], expect[late], atol=1e-9)


def test_pid_clamping_stops_the_integral_while_saturated():
    r = saturating_pid("clamping")
    t, y, i = r.t, r["c.out"], r.state("c")
    # saturates at I = 0.5 (t = 0.5 s), I holds; at 3 s v = −0.5 + 0.5 = 0 at once, and
    # I falls until v = −0.5 + I = −1 (t = 4 s), where it holds again at −0.5
    assert abs(event_times(r)[0] - 0.5) < 1e-8
    expect_i = np.where(t < 0.5, t, np.where(t < 3.0, 0.5, np.maximum(0.5 - (t - 3.0), -0.5)))
    np.testing.assert_allclose(i, expect_i, atol=1e-9)
    keep = away_from(t, [0.5, 3.0, 4.0], 1e-6)
    expect_y = np.clip(np.where(t < 3.0, 0.5 + expect_i, -0.5 + expect_i), -1.0, 1.0)
    np.testing.assert_allclose(y[keep], expect_y[keep], atol=1e-9)


def test_pid_back_calculation_is_analytic():
    kb = 2.0
    r = saturating_pid("back_calculation", Kb=kb)   # rk4, h = 0.01: error ~ (Kb·h)⁴/120
    t, i = r.t, r.state("c")
    # saturated (t in [0.5, 3)): I' = 1 + Kb·(1 − 0.5 − I) → I = 1 − 0.5·e^{−Kb (t − 0.5)}
    sat = (t > 0.5) & (t < 3.0)
    np.testing.assert_allclose(i[sat], 0.5 + 1 / kb * (1 - np.exp(-kb * (t[sat] - 0.5))),
                               atol=1e-9)


def test_pid_elementwise_gains_match_scalar_controllers():
    gains = dict(Kp=[400.0, 250.0], Ki=[1200.0, 750.0], Kd=[20.0, 5.0])
    err = blocks.Sine(amplitude=[0.05, 0.1], frequency=[2.0, 3.0])
    times = np.linspace(0.0, 2.0, 101)
    r = pid_on(blocks.PID(**gains, upper=15.0, lower=-15.0, anti_windup="back_calculation"),
               err, 2.0, output_times=times)
    assert np.abs(r["c.out"]).max() == 15.0           # the limits are reached
    for k in range(2):
        rk = pid_on(blocks.PID(gains["Kp"][k], gains["Ki"][k], gains["Kd"][k], upper=15.0,
                               lower=-15.0, anti_windup="back_calculation"),
                    blocks.Sine(amplitude=[0.05, 0.1][k], frequency=[2.0, 3.0][k]), 2.0,
                    output_times=times)
        # two runs to rtol 1e-10 on their own step sequences; Kd·N = 2000 amplifies the
        # filter state's global error (≲ 1e-9 over a few hundred steps) in the output
        np.testing.assert_allclose(r["c.out"][:, k], rk["c.out"], rtol=0, atol=2000 * 5e-9)


def test_pid_clamping_slides_along_a_limit_without_an_event_storm():
    # Ki·e keeps pushing up while Kp·e pulls v below the limit: the loop slides on it
    err = blocks.Sine(amplitude=0.05, frequency=2.0)
    r = pid_on(blocks.PID(400.0, 1200.0, 20.0, upper=15.0, lower=-15.0,
                          anti_windup="clamping"), err, 2.0, solver="rk45")
    assert r.stats["events"] < 200
    assert np.all(np.abs(r["c.out"]) <= 15.0)


def test_pure_integral_pid_has_no_feedthrough():
    parts, wires = feedback_loop(blocks.PID(Kp=0.0, Ki=2.0))
    r = run(parts, wires, 3.0, **TIGHT)
    # I' = 2(1 − I): I = 1 − e^{−2t}
    np.testing.assert_allclose(r["p.out"], 1 - np.exp(-2 * r.t), atol=1e-9)
    parts, wires = feedback_loop(blocks.PID(Kp=1.0, Ki=2.0))
    with pytest.raises(AlgebraicLoopError):
        run(parts, wires, 1.0)


def test_pid_bad_parameters():
    with pytest.raises(ParameterError, match=r"PID: parameter 'lower' must not exceed 'upper'"):
        blocks.PID(upper=-1.0, lower=1.0)
    with pytest.raises(ParameterError, match=r"PID: parameter 'N' must be > 0 where Kd ≠ 0"):
        blocks.PID(Kd=1.0, N=0.0)
    with pytest.raises(ParameterError, match=r"PID: parameter 'Kp' and the other parameters "
                                             r"must broadcast together"):
        blocks.PID(Kp=[1.0, 2.0], Ki=[1.0, 2.0, 3.0])
