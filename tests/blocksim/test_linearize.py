"""linearize(): analytic linear models, python-control as an independent implementation,
and the errors. Expected values are derived in each test's comment."""

import math
import os
import sys
import warnings

import numpy as np
import pytest

import blocks
import blocksim
from blocksim import Diagram, LinearizationError, linearize, load, simulate

HERE = os.path.dirname(__file__)
DIAGRAMS = os.path.join(HERE, "..", "..", "diagrams")
sys.path.insert(0, os.path.join(HERE, "..", "..", "examples"))
from engine_helpers import first_order_lag_loop  # noqa: E402
from msd_api import build as build_msd  # noqa: E402


def test_mass_spring_damper_transfer_function_and_poles():
    # m x'' + c x' + k x = u: X/U = 1/(m s² + c s + k), poles −c/2m ± j·sqrt(k/m − (c/2m)²)
    m, c, k = 2.0, 0.6, 8.0
    lin = linearize(build_msd(m, c, k), ["u.out"], ["x.out"])
    num, den = lin.transfer_function()
    np.testing.assert_allclose(den, [1.0, c / m, k / m], rtol=1e-12)
    np.testing.assert_allclose(num, [0.0, 0.0, 1.0 / m], atol=1e-12)
    sigma, wd = -c / (2 * m), math.sqrt(k / m - (c / (2 * m)) ** 2)
    np.testing.assert_allclose(sorted(lin.poles(), key=lambda p: p.imag),
                               [sigma - 1j * wd, sigma + 1j * wd], rtol=1e-12)
    w = np.array([0.1, 1.0, 2.0, 10.0])
    np.testing.assert_allclose(lin.frequency_response(w)[0, 0], 1 / (k - m * w ** 2 + 1j * c * w),
                               rtol=1e-12)
    assert lin.zeros().size == 0
    assert lin.states == ["v", "x"] and lin.inputs == ["u.out"] and lin.outputs == ["x.out"]
    assert lin.report["k"] == "exact" and lin.report["u"] == "held (source)"


def _feedback_loop(K=3.0):
    d = Diagram("loop")
    d.add("ref", blocks.Constant(0.0))
    d.add("err", blocks.Sum(signs="+-"))
    d.add("k", blocks.Gain(K))
    d.add("plant", blocks.TransferFunction(num=[2.0, 1.0], den=[1.0, 3.0, 2.0]))
    d.connect("ref", "err.in1")
    d.connect("err", "k")
    d.connect("k", "plant")
    d.connect("plant", "err.in2")
    return d


def test_feedback_around_a_transfer_function_is_the_closed_loop_tf():
    # G = (2s + 1)/(s² + 3s + 2) with gain K in unity negative feedback:
    # T = K G/(1 + K G) = K(2s + 1)/(s² + (3 + 2K)s + 2 + K)
    K = 3.0
    lin = linearize(_feedback_loop(K), ["ref.out"], ["plant.out"])
    num, den = lin.transfer_function()
    np.testing.assert_allclose(den, [1.0, 3 + 2 * K, 2 + K], rtol=1e-12)
    np.testing.assert_allclose(num, [0.0, 2 * K, K], atol=1e-12)
    np.testing.assert_allclose(lin.zeros(), [-0.5], rtol=1e-10)
    assert lin.report["plant"] == "exact"


def test_pid_loop_on_a_first_order_plant():
    # C = Kp + Ki/s + Kd N s/(s + N) (blocks.PID's law), P = Kg/(tau s + 1); the loop from the
    # reference to the plant output is C P/(1 + C P). PID is differentiated numerically.
    Kp, Ki, Kd, N, Kg, tau = 2.0, 1.5, 0.3, 50.0, 2.0, 0.8
    d = Diagram("pid")
    d.add("ref", blocks.Step(step_time=1.0, final=1.0))
    d.add("err", blocks.Sum(signs="+-"))
    d.add("pid", blocks.PID(Kp=Kp, Ki=Ki, Kd=Kd, N=N))
    d.add("plant", blocks.TransferFunction(num=[Kg], den=[tau, 1.0]))
    d.connect("ref", "err.in1")
    d.connect("err", "pid")
    d.connect("pid", "plant")
    d.connect("plant", "err.in2")
    lin = linearize(d, ["ref.out"], ["plant.out"])
    s = 1j * np.array([0.01, 0.3, 1.0, 5.0, 40.0, 300.0])
    CP = (Kp + Ki / s + Kd * N * s / (s + N)) * Kg / (tau * s + 1)
    np.testing.assert_allclose(lin.frequency_response(s.imag)[0, 0], CP / (1 + CP), rtol=1e-7)
    assert lin.report["pid"] in ("complex step", "central differences")
    assert len(lin.states) == 3


def test_dc_motor_against_its_hand_derived_state_space():
    # diagrams/dc_motor.yaml: L di/dt = V − R i − K w, J dw/dt = K i − b w, so with x = [i, w]
    # A = [[−R/L, −K/L], [K/J, −b/J]], B = [1/L, 0]ᵀ; outputs w and i.
    J, b, K, R, L = 0.01, 0.1, 0.01, 1.0, 0.5
    d = Diagram("top")
    d.add("V", blocks.Constant(0.0))
    d.add("motor", load(os.path.join(DIAGRAMS, "dc_motor.yaml")))
    d.connect("V", "motor.V")
    lin = linearize(d, ["V.out"], ["motor.omega", "motor.current"])
    assert lin.states == ["motor/current", "motor/speed"]
    np.testing.assert_allclose(lin.A, [[-R / L, -K / L], [K / J, -b / J]], rtol=1e-14)
    np.testing.assert_allclose(lin.B, [[1 / L], [0.0]], rtol=1e-14)
    np.testing.assert_allclose(lin.C, [[0.0, 1.0], [1.0, 0.0]])
    np.testing.assert_allclose(lin.D, [[0.0], [0.0]])
    # DC gain: w/V = K/(R b + K²), i/V = b/(R b + K²)
    np.testing.assert_allclose(lin.dcgain()[:, 0], [K / (R * b + K ** 2), b / (R * b + K ** 2)],
                               rtol=1e-12)


def test_python_control_agrees_with_a_hand_built_state_space():
    # the same DC motor built by hand in python-control: its dcgain, poles and bode data
    control = pytest.importorskip("control")
    J, b, K, R, L = 0.01, 0.1, 0.01, 1.0, 0.5
    d = Diagram("top")
    d.add("V", blocks.Constant(0.0))
    d.add("motor", load(os.path.join(DIAGRAMS, "dc_motor.yaml")))
    d.connect("V", "motor.V")
    lin = linearize(d, ["V.out"], ["motor.omega"])
    hand = control.ss([[-R / L, -K / L], [K / J, -b / J]], [[1 / L], [0]], [[0, 1]], [[0]])
    sys_ = lin.to_control()
    assert list(sys_.input_labels) == ["V:out"] and list(sys_.output_labels) == ["motor:omega"]
    assert list(sys_.state_labels) == ["motor/current", "motor/speed"]
    np.testing.assert_allclose(control.dcgain(sys_), control.dcgain(hand), rtol=1e-12)
    np.testing.assert_allclose(lin.dcgain()[0, 0], control.dcgain(hand), rtol=1e-12)
    np.testing.assert_allclose(np.sort_complex(lin.poles()), np.sort_complex(control.poles(hand)),
                               rtol=1e-12)
    w = np.logspace(-2, 3, 50)
    resp = control.frequency_response(hand, w)
    H = lin.frequency_response(w)[0, 0]
    np.testing.assert_allclose(np.abs(H), np.ravel(resp.magnitude), rtol=1e-10)
    np.testing.assert_allclose(np.angle(H), np.ravel(resp.phase), atol=1e-10)


def test_margins_equal_python_controls():
    # the loop K/(s (s + 1)(s + 2)) with K = 2 (as blocks): one phase crossover at √2 rad/s
    # (gain margin 6/K = 3) and one gain crossover; python-control's stability_margins
    control = pytest.importorskip("control")
    d = Diagram("open")
    d.add("e", blocks.Constant(0.0))
    d.add("L", blocks.TransferFunction(num=[2.0], den=[1.0, 3.0, 2.0, 0.0]))
    d.connect("e", "L")
    lin = linearize(d, ["e.out"], ["L.out"])
    gm, pm, w_gm, w_pm = lin.margins()
    ref = control.stability_margins(control.tf([2.0], [1.0, 3.0, 2.0, 0.0]))
    # python-control returns (gm, pm, sm, w_phase_crossover, w_gain_crossover, w_sm)
    np.testing.assert_allclose([gm, pm, w_gm, w_pm], [ref[0], ref[1], ref[3], ref[4]], rtol=1e-8)
    np.testing.assert_allclose([gm, w_gm], [3.0, math.sqrt(2)], rtol=1e-10)


def test_a_model_is_unchanged_by_linearize():
    # linearising mid-run must not disturb the Model's run state: the same run twice
    path = os.path.join(DIAGRAMS, "sampled_p.yaml")
    model = load(path).compile()
    first = simulate(model, t_final=1.0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        linearize(model, ["ref.out"], ["y.out"], at=first.final_state)
        linearize(model, ["ref.out"], ["y.out"], at=0.6)
    again = simulate(model, t_final=2.0, initial_state=first.final_state)
    fresh = simulate(load(path).compile(), t_final=2.0, initial_state=first.final_state)
    np.testing.assert_array_equal(again["y.out"], fresh["y.out"])


def test_discrete_blocks_are_held_with_a_warning():
    # with the sampled controller held, y only sees its own lag: A = −1/tau, B = 0
    model = load(os.path.join(DIAGRAMS, "sampled_p.yaml")).compile()
    with pytest.warns(UserWarning, match=r"discrete blocks held at their values .*: sample, kp"):
        lin = linearize(model, ["ref.out"], ["y.out"])
    np.testing.assert_allclose(lin.A, [[-1.0]])
    np.testing.assert_allclose(lin.B, [[0.0]])
    assert lin.report["sample"] == "held (discrete)"


def test_discrete_time_linearisation_of_a_sampled_loop():
    # sampled_p.yaml's own header: y[n+1] = a y[n] + (1 − a) K_plant Kp (r − y[n]),
    # a = exp(−Ts/tau) (the exact zero-order-hold discretisation)
    tau, K_plant, Kp, Ts = 1.0, 2.0, 1.5, 0.25
    a = math.exp(-Ts / tau)
    lin = linearize(load(os.path.join(DIAGRAMS, "sampled_p.yaml")), ["ref.out"], ["y.out"],
                    sample_time=Ts)
    assert lin.dt == Ts and lin.states == ["y"]
    np.testing.assert_allclose(lin.A, [[a - (1 - a) * K_plant * Kp]], rtol=1e-12)
    np.testing.assert_allclose(lin.B, [[(1 - a) * K_plant * Kp]], rtol=1e-12)
    np.testing.assert_allclose(lin.C, [[1.0]])
    np.testing.assert_allclose(lin.D, [[0.0]], atol=1e-15)


def test_discrete_time_with_a_discrete_state():
    # a DiscreteTransferFunction Ts/(z − 1) (forward-Euler integrator) in unity feedback:
    # y[n+1] = y[n] + Ts (r − y[n]), so y/r = Ts/(z − 1 + Ts): pole 1 − Ts
    Ts = 0.1
    d = Diagram("dloop")
    d.add("r", blocks.Constant(0.0))
    d.add("e", blocks.Sum(signs="+-"))
    d.add("i", blocks.DiscreteTransferFunction(num=[Ts], den=[1.0, -1.0], sample_time=Ts))
    d.connect("r", "e.in1")
    d.connect("e", "i")
    d.connect("i", "e.in2")
    lin = linearize(d, ["r.out"], ["i.out"], sample_time=Ts)
    np.testing.assert_allclose(lin.A, [[1 - Ts]], rtol=1e-12)
    num, den = lin.transfer_function()
    np.testing.assert_allclose(num, [0.0, Ts], atol=1e-15)
    np.testing.assert_allclose(den, [1.0, Ts - 1.0], rtol=1e-12)
    assert lin.states == ["i"] and lin.report["i"] == "exact"


def _lag_into(block):
    """x' = 1 − x (rest at x = 1) feeding `block`."""
    d = Diagram("nl")
    d.add("one", blocks.Constant(1.0))
    d.add("sub", blocks.Sum(signs="+-"))
    d.add("x", blocks.Integrator(x0=0.0))
    d.add("f", block)
    d.connect("one", "sub.in1")
    d.connect("sub", "x")
    d.connect("x", "sub.in2", "f")
    return d


def test_operating_points_of_a_nonlinear_block():
    # out = sin(x): C = cos(x) at the point. Trig carries complex numbers, so complex step
    # is used: exact to rounding.
    d = _lag_into(blocks.Trig("sin"))
    lin = linearize(d, ["one.out"], ["f.out"], at="steady")
    assert lin.point.x[0] == pytest.approx(1.0, abs=1e-9)
    np.testing.assert_allclose(lin.C, [[math.cos(lin.point.x[0])]], rtol=1e-15)
    np.testing.assert_allclose(lin.A, [[-1.0]])
    assert lin.report["f"] == "complex step"
    lin0 = linearize(d, ["one.out"], ["f.out"])            # the initial state, x = 0
    np.testing.assert_allclose(lin0.C, [[1.0]], rtol=1e-15)
    run = simulate(d, t_final=2.0, rtol=1e-10, atol=1e-12)
    lin_t = linearize(d, ["one.out"], ["f.out"], at=run.final_state)   # x(2) = 1 − e^−2
    np.testing.assert_allclose(lin_t.C, [[math.cos(1 - math.exp(-2))]], rtol=1e-8)
    lin_2 = linearize(d, ["one.out"], ["f.out"], at=2.0)   # a run to t = 2 s (default rtol)
    np.testing.assert_allclose(lin_2.C, [[math.cos(1 - math.exp(-2))]], rtol=1e-3)


def test_central_differences_where_complex_step_is_refused():
    # Fcn casts its result to float, so complex step is refused; central differences with
    # per-variable steps are accurate to ~1e-8 relative on a smooth function
    lin = linearize(_lag_into(blocks.Fcn(expression="exp(2 * u)")), ["one.out"], ["f.out"],
                    at="steady")
    x = lin.point.x[0]
    np.testing.assert_allclose(lin.C, [[2 * math.exp(2 * x)]], rtol=1e-8)
    assert lin.report["f"] == "central differences"


def test_transport_delay_refused_without_pade_and_pade_coefficients():
    d = Diagram("delay")
    d.add("u", blocks.Constant(0.0))
    d.add("dly", blocks.TransportDelay(delay=0.4))
    d.connect("u", "dly")
    with pytest.raises(LinearizationError, match=r"block 'dly' \(TransportDelay\) is a pure "
                                                 r"delay of 0\.4 s.*pade=N"):
        linearize(d, ["u.out"], ["dly.out"])
    # Padé [2/2] of e^(−sτ): (1 − sτ/2 + (sτ)²/12)/(1 + sτ/2 + (sτ)²/12)
    tau = 0.4
    lin = linearize(d, ["u.out"], ["dly.out"], pade=2)
    num, den = lin.transfer_function()
    np.testing.assert_allclose(num / den[0], [tau ** 2 / 12, -tau / 2, 1.0][::1] /
                               np.array(tau ** 2 / 12), rtol=1e-12)
    np.testing.assert_allclose(den / den[0], [1.0, 6 / tau, 12 / tau ** 2], rtol=1e-12)
    assert lin.states == ["dly.pade[0]", "dly.pade[1]"]
    assert lin.report["dly"] == "Padé order 2"


def test_unknown_signal_has_did_you_mean():
    with pytest.raises(LinearizationError, match=r"no signal 'x.output' in model 'msd'.*x\.out"):
        linearize(build_msd(), ["u.out"], ["x.output"])
    with pytest.raises(LinearizationError, match=r"signal 'x.out' has 1 elements, so no element \[2\]"):
        linearize(build_msd(), ["u.out"], ["x.out[2]"])


def unit_gain_loop(u0):
    """y = u0 + y, an algebraic loop solved at every evaluation."""
    d = Diagram("loop")
    d.add("u", blocks.Constant(u0))
    d.add("s", blocks.Sum(signs="++"))
    d.add("g", blocks.Gain(1.0))
    d.connect("u", "s.in1")
    d.connect("s", "g")
    d.connect("g", "s.in2")
    return d.compile(algebraic_loops="solve")


def test_unsolvable_algebraic_loop_names_its_blocks():
    # y = u + g y with g = 1: I − D is singular, the loop has no unique linearisation
    model = unit_gain_loop(0.0)
    with pytest.raises(LinearizationError, match=r"algebraic loop through 's', 'g' has no "
                                                 r"unique solution"):
        linearize(model, ["u.out"], ["s.out"])


def test_non_finite_jacobian_names_the_block():
    # d sqrt(x)/dx is infinite at x = 0
    d = Diagram("root")
    d.add("u", blocks.Constant(0.0))
    d.add("x", blocks.Integrator(x0=0.0))
    d.add("r", blocks.Fcn(expression="sqrt(u)"))
    d.connect("u", "x")
    d.connect("x", "r")
    with pytest.raises(LinearizationError, match=r"block 'r' \(Fcn\): its Jacobian "
                                                 r"\(central differences\) is not finite"):
        linearize(d, ["u.out"], ["r.out"])


def test_vector_signals_expand_to_elements_and_json():
    d = Diagram("vec")
    d.add("u", blocks.Constant([0.0, 0.0]))
    d.add("g", blocks.Gain([[1.0, 2.0], [3.0, 4.0]], multiplication="matrix"))
    d.add("x", blocks.Integrator(x0=[0.0, 0.0]))
    d.connect("u", "g")
    d.connect("g", "x")
    lin = linearize(d, ["u.out"], ["x.out[1]"])
    assert lin.inputs == ["u.out[0]", "u.out[1]"] and lin.states == ["x[0]", "x[1]"]
    np.testing.assert_allclose(lin.B, [[1.0, 2.0], [3.0, 4.0]])
    np.testing.assert_allclose(lin.C, [[0.0, 1.0]])
    data = lin.to_dict()
    assert data["B"] == [[1.0, 2.0], [3.0, 4.0]] and data["poles"] == [[0.0, 0.0], [0.0, 0.0]]


def test_loop_transfer_cuts_the_loop_open():
    # the loop of _feedback_loop at the gain's output: L = K G = K(2s + 1)/(s² + 3s + 2)
    # (negative-feedback convention); the closed loop there is 1/(1 + L) from a perturbation
    from blocksim.linear import loop_transfer
    K = 3.0
    L = loop_transfer(_feedback_loop(K), "k.out")
    num, den = L.transfer_function()
    np.testing.assert_allclose(den, [1.0, 3.0, 2.0], rtol=1e-12)
    np.testing.assert_allclose(num, [0.0, 2 * K, K], atol=1e-12)
    w = np.array([0.3, 3.0])
    s = 1j * w
    G = (2 * s + 1) / (s * s + 3 * s + 2)
    S = linearize(_feedback_loop(K), ["k.out"], ["k.out"])      # not opened: 1/(1 + L)
    np.testing.assert_allclose(S.frequency_response(w)[0, 0], 1 / (1 + K * G), rtol=1e-12)


def test_loop_transfer_in_discrete_time():
    # sampled_p.yaml opened at the controller output kp.out: the plant seen from the
    # controller, ZOH-sampled: L(z) = Kp·K_plant·(1 − a)/(z − a), a = exp(−Ts/tau)
    from blocksim.linear import loop_transfer
    tau, K_plant, Kp, Ts = 1.0, 2.0, 1.5, 0.25
    a = math.exp(-Ts / tau)
    L = loop_transfer(load(os.path.join(DIAGRAMS, "sampled_p.yaml")), "kp.out", sample_time=Ts)
    num, den = L.transfer_function()
    np.testing.assert_allclose(den, [1.0, -a], rtol=1e-12)
    np.testing.assert_allclose(num, [0.0, Kp * K_plant * (1 - a)], rtol=1e-12, atol=1e-15)


def test_a_simstate_of_another_model_is_refused():
    state = simulate(build_msd(), t_final=0.1).final_state
    with pytest.raises(LinearizationError, match=r"the SimState has 2 continuous and 0 discrete "
                                                 r"states; model 'nl' has 1 and 0"):
        linearize(_lag_into(blocks.Trig("sin")), ["one.out"], ["f.out"], at=state)


def test_bode_plots_magnitude_in_db_and_phase_in_degrees(tmp_path):
    # the mass-spring-damper's 1/(k − m w² + j c w), drawn and saved
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    m, c, k = 1.0, 0.5, 4.0
    lin = linearize(build_msd(m, c, k), ["u.out"], ["x.out"])
    w = np.logspace(-1, 1, 30)
    path = tmp_path / "bode.png"
    fig = lin.bode(path=path, w=w)
    H = 1 / (k - m * w ** 2 + 1j * c * w)
    mag, phase = (ax.get_lines()[0] for ax in fig.axes[:2])
    np.testing.assert_allclose(mag.get_xdata(), w)
    np.testing.assert_allclose(mag.get_ydata(), 20 * np.log10(np.abs(H)), rtol=1e-12)
    np.testing.assert_allclose(phase.get_ydata(), np.degrees(np.unwrap(np.angle(H))), atol=1e-9)
    assert path.read_bytes()[:4] == b"\x89PNG"
    plt.close(fig)


def test_a_loop_without_solution_at_the_point_is_named():
    # y = 1 + y has no solution: the operating point cannot be evaluated
    model = unit_gain_loop(1.0)
    with pytest.raises(LinearizationError, match=r"cannot be evaluated at the operating point "
                                                 r".*algebraic loop \['g', 's'\] did not converge"):
        linearize(model, ["u.out"], ["s.out"])


def test_blocks_with_modes_are_linearised_in_the_mode_of_the_point():
    """x' = −2·sat(u − x): in the linear range A = 2, B = −2 (by hand); with u − x beyond
    the limit the Saturation holds its mode 'at the limit', so the loop has no gain there."""
    import blocks

    def diagram(u):
        d = blocksim.Diagram("sat")
        d.add("u", blocks.Constant(u))
        d.add("s", blocks.Saturation(upper=1.0, lower=-1.0))
        d.add("g", blocks.Gain(-2.0))
        d.add("x", blocks.Integrator(x0=0.0, upper=5.0, lower=-5.0))
        d.add("sum", blocks.Sum(signs="+-"))
        d.connect("u", "sum.in1")
        d.connect("x", "sum.in2")
        d.connect("sum", "s")
        d.connect("s", "g")
        d.connect("g", "x")
        return d
    lin = blocksim.linearize(diagram(0.1), inputs=["u.out"], outputs=["x.out"])
    assert lin.A.tolist() == [[2.0]] and np.allclose(lin.B, [[-2.0]], rtol=1e-8)
    saturated = blocksim.linearize(diagram(10.0), inputs=["u.out"], outputs=["x.out"])
    assert np.allclose(saturated.A, 0.0, atol=1e-12) and np.allclose(saturated.B, 0.0, atol=1e-12)


def test_a_time_point_before_the_files_output_grid_ends():
    # the run to the point records only its end: a file grid reaching past it (to 10 s)
    # used to be refused. Lag y' = 1 − y from 0: y(1) = 1 − e^−1.
    d = first_order_lag_loop()
    d.simulation = {"t_final": 10.0, "output_times": [0.0, 5.0, 10.0]}
    lin = linearize(d, ["u.out"], ["y.out"], at=1.0)
    assert lin.point.x[0] == pytest.approx(1.0 - math.exp(-1.0), rel=1e-5)
    np.testing.assert_allclose(lin.A, [[-1.0]])
