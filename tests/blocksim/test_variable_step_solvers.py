"""Variable-step solvers (scipy's, driven step by step) on reference problems."""

import numpy as np
import pytest

import blocks
from blocksim import Diagram, simulate
from blocks import SFunction


def van_der_pol(mu):
    d = Diagram("vdp")
    d.add("vdp", SFunction(
        derivative=lambda t, u, x, _d: np.array([x[1], mu * (1 - x[0] ** 2) * x[1] - x[0]]),
        output=lambda t, u, x, _d: x[0], x0=[2.0, 0.0], inports=0, outports={"x1": 0},
        feedthrough=False))
    return d


@pytest.mark.parametrize("solver", ["radau", "bdf"])
def test_van_der_pol_stiff_reference(solver):
    # Reference x1(2000) = 1.706167732170483 for mu = 1000 from (2, 0): the value the
    # issue quotes (computed with a high-accuracy stiff integrator).
    r = simulate(van_der_pol(1000.0), t_final=2000.0, solver=solver, rtol=1e-8, atol=1e-8)
    assert abs(r["vdp.x1"][-1] / 1.706167732170483 - 1) < 1e-4
    assert r.stats["jacobian_evaluations"] > 0


@pytest.mark.parametrize("solver", ["rk23", "rk45", "dop853", "radau", "bdf", "lsoda"])
def test_every_variable_step_solver_integrates_the_lag(solver):
    # y' = -y + 1, y(0) = 0: y = 1 - exp(-t).
    from engine_helpers import first_order_lag_loop
    r = simulate(first_order_lag_loop(), t_final=5.0, solver=solver, rtol=1e-8, atol=1e-10)
    assert abs(r["y.out"][-1] - (1 - np.exp(-5.0))) < 1e-6
    assert r.stats["rhs_evaluations"] > 0 and r.stats["steps"] > 0


def test_simulink_default_tolerances_and_max_step():
    from engine_helpers import first_order_lag_loop
    r = simulate(first_order_lag_loop(), t_final=10.0)
    assert r.stats["solver"] == "rk45"
    assert r.stats["rtol"] == 1e-3 and r.stats["atol"] == 1e-6
    assert r.stats["max_step"] == pytest.approx(10.0 / 50)
    assert np.max(np.diff(r.t)) <= 10.0 / 50 + 1e-12


def test_zoh_p_controller_on_first_order_plant():
    # u_k = Kp (1 - y_k) held over [kT, (k+1)T], plant y' = -y + u. Exactly,
    # y_{k+1} = a y_k + (1 - a) u_k with a = exp(-T): y_20 = 0.6658647996 for T = 0.1,
    # Kp = 2 (the value; closed form y_n = y*(1 - (a - Kp(1-a))^n), y* = Kp(1-a)/(1-a+Kp(1-a))).
    d = Diagram("zoh")
    d.add("r", blocks.Constant(1.0))
    d.add("e", blocks.Sum("+-"))
    d.add("zoh", blocks.ZeroOrderHold(0.1))
    d.add("kp", blocks.Gain(2.0))
    d.add("plant_sum", blocks.Sum("+-"))
    d.add("y", blocks.Integrator(0.0))
    d.connect("r", "e.in1")
    d.connect("y", "e.in2")
    d.connect("e", "zoh")
    d.connect("zoh", "kp")
    d.connect("kp", "plant_sum.in1")
    d.connect("y", "plant_sum.in2")
    d.connect("plant_sum", "y")
    a = np.exp(-0.1)
    lam = a - 2 * (1 - a)
    closed_form = 2 * (1 - a) / (1 - lam) * (1 - lam ** 20)
    assert abs(closed_form - 0.6658647996) < 1e-10
    r = simulate(d, t_final=2.0, solver="rk45", rtol=1e-12, atol=1e-12)
    i = np.flatnonzero(np.isclose(r.t, 2.0))[-1]
    assert abs(r["y.out"][i] - 0.6658647996) < 1e-8
    # the variable-step solver landed on every sample hit
    for k in range(21):
        assert np.min(np.abs(r.t - 0.1 * k)) < 1e-12


def test_rejected_steps_are_counted_for_explicit_methods():
    # A stiff-ish pendulum at loose tolerance forces rejections. The count must equal
    # (RHS calls − 2 start-up calls) / stages − accepted steps, checked here against a
    # direct scipy run that counts its own calls the same way.
    from scipy.integrate import RK45
    import math
    fn = lambda t, u, x, d: np.array([x[1], -1000 * math.sin(x[0])])  # noqa: E731
    d = Diagram("pend")
    d.add("p", SFunction(derivative=fn, output=lambda t, u, x, d: x[0], x0=[1.0, 0.0],
                         inports=0, feedthrough=False))
    r = simulate(d, t_final=5.0, solver="rk45", rtol=1e-3, max_step=np.inf)
    s = RK45(lambda t, y: fn(t, (), y, None), 0.0, [1.0, 0.0], 5.0, rtol=1e-3, atol=1e-6)
    n_steps = 0
    while s.status == "running":
        s.step()
        n_steps += 1
    assert r.stats["steps"] == n_steps
    rejected = (s.nfev - 2) // 6 - n_steps
    assert rejected > 0
    assert r.stats["rejected_steps"] == rejected


# ---- stateless max step (was test_found_stateless_max_step.py) ----
# Found by the block-library work: a model without continuous states ignores max_step.
#
# With no continuous state the run uses the NoStates stepper, which jumps from one
# sample hit (or t_final) to the next in a single step. A continuous-time output
# (Sine → Abs) is then recorded only at t_start and t_final, and zero crossings
# between them are missed when the signal has the same sign at both ends.
# Workaround in the block tests: put an Integrator in the diagram.
# Fixed: the NoStates stepper now advances at most max_step (variable-step runs).


def test_stateless_model_steps_at_most_max_step():
    d = Diagram("stateless")
    d.add("s", blocks.Sine(frequency=2.0, phase=0.1))
    d.add("a", blocks.Abs())
    d.connect("s", "a")
    r = simulate(d, t_final=4.0, solver="rk45")
    # max_step defaults to (t_final - t_start)/50 = 0.08 s
    assert np.max(np.diff(r.t)) <= 0.08 + 1e-12
    # sin(2t + 0.1) = 0 at t = (kπ − 0.1)/2: two crossings in (0, 4)
    assert r.stats["events"] == 2
