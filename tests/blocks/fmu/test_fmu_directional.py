"""An FMU's directional derivatives (fmi2/fmi3GetDirectionalDerivative, in the test FMUs'
C code) in `linearize` and in the implicit solvers' Jacobian; finite differences where
the model description does not offer them."""

import math

import numpy as np
import pytest

import blocks
import blocksim
from blocksim import Diagram

from tests.blocks.fmu.diagrams import msd_fmu

MU = 1000.0   # the Van der Pol FMU's default μ


@pytest.fixture
def directional_calls(monkeypatch):
    """The number of FMU directional-derivative calls (one per seed column) made so far."""
    from blocks.fmu.instance import Instance
    calls = [0]
    real = Instance.directional

    def counted(self, unknowns, knowns):
        calls[0] += len(knowns) if unknowns else 0
        return real(self, unknowns, knowns)
    monkeypatch.setattr(Instance, "directional", counted)
    return calls


@pytest.mark.parametrize("fmi", [2, 3])
def test_linearize_through_the_msd_fmu_gives_the_analytic_state_space(fmu, fmi):
    # m x'' + c x' + k x = F with x = [x, v], u = F, y = [x, a]:
    # A = [[0, 1], [−k/m, −c/m]], B = [[0], [1/m]], C = [[1, 0], [−k/m, −c/m]], D = [[0], [1/m]]
    # (m = 2 kg, k = 40 N/m, c = 0.8 N·s/m); the FMU's partials are exact, so is the model
    lm = blocksim.linearize(msd_fmu(fmu("msd", fmi, ("me", "cs"))), ["force.out"],
                            ["plant.y", "plant.a"])
    assert lm.report["plant"] == "exact"
    np.testing.assert_allclose(lm.A, [[0.0, 1.0], [-20.0, -0.4]], rtol=0, atol=1e-15)
    np.testing.assert_allclose(lm.B, [[0.0], [0.5]], rtol=0, atol=1e-15)
    np.testing.assert_allclose(lm.C, [[1.0, 0.0], [-20.0, -0.4]], rtol=0, atol=1e-15)
    np.testing.assert_allclose(lm.D, [[0.0], [0.5]], rtol=0, atol=1e-15)
    wd = math.sqrt(20.0 - 0.04)
    np.testing.assert_allclose(sorted(lm.poles(), key=lambda p: p.imag),
                               [complex(-0.2, -wd), complex(-0.2, wd)], rtol=0, atol=1e-12)


def test_without_the_offer_linearize_differences_the_fmu(fmu):
    # the same binary, its model description not offering directional derivatives
    lm = blocksim.linearize(msd_fmu(fmu("msd", 3, ("me", "cs"), directional=False)),
                            ["force.out"], ["plant.y"])
    assert lm.report["plant"] != "exact"
    np.testing.assert_allclose(lm.A, [[0.0, 1.0], [-20.0, -0.4]], rtol=0, atol=1e-7)


@pytest.mark.parametrize("fmi", [2, 3])
def test_the_vanderpol_fmus_directional_derivatives_are_its_jacobian(fmu, fmi):
    # x0' = x1, x1' = μ (1 − x0²) x1 − x0, y = x0, differentiated by hand at a point
    from blocks.fmu.instance import new_instance
    block = blocks.FMU(fmu("vanderpol", fmi))
    assert block.solver_jacobian()
    x0, x1 = 0.3, -0.7
    A, B, C, D = block.jacobian(0.0, (), np.array([x0, x1]),
                                np.array([new_instance(block.spec, 0.0)]))
    np.testing.assert_array_equal(A, [[0.0, 1.0], [-2 * MU * x0 * x1 - 1, MU * (1 - x0 ** 2)]])
    np.testing.assert_array_equal(C, [[1.0, 0.0]])
    assert B.shape == (2, 0) and D.shape == (1, 0)


def _vanderpol(path, solver):
    d = Diagram("vdp")
    d.add("vdp", blocks.FMU(path))
    return blocksim.simulate(d, t_final=800.0, solver=solver, rtol=1e-6, atol=1e-6)


def _scipy(method, jac):
    """scipy's own run of the same equations, settings and max_step (t_final/50)."""
    from scipy.integrate import solve_ivp

    def f(t, x):
        return np.array([x[1], MU * (1 - x[0] ** 2) * x[1] - x[0]])

    def J(t, x):
        return np.array([[0.0, 1.0], [-2 * MU * x[0] * x[1] - 1, MU * (1 - x[0] ** 2)]])
    return solve_ivp(f, (0.0, 800.0), [2.0, 0.0], method=method, rtol=1e-6, atol=1e-6,
                     max_step=16.0, jac=J if jac else None)


@pytest.mark.parametrize("solver,fmi", [("radau", 2), ("radau", 3), ("bdf", 3)])
def test_implicit_solvers_take_the_fmus_directional_derivatives(fmu, directional_calls,
                                                                solver, fmi):
    # the reference: scipy's solver given the analytic Jacobian. Its counts are ours: every
    # derivative evaluation is a step's (no difference columns: rhs = scipy's nfev), and
    # each Jacobian evaluation seeds the FMU's 2 states twice (the state map and outputs)
    r = _vanderpol(fmu("vanderpol", fmi), solver)
    ref = _scipy({"radau": "Radau", "bdf": "BDF"}[solver], jac=True)
    assert ref.njev > 5   # the Jacobian is re-evaluated along the limit cycle
    assert r.stats["steps"] == len(ref.t) - 1
    assert r.stats["jacobian_evaluations"] == ref.njev
    assert r.stats["rhs_evaluations"] == ref.nfev
    assert directional_calls[0] == 4 * ref.njev
    assert r["vdp.y"][-1] == pytest.approx(ref.y[0, -1], abs=1e-8)


def test_without_the_offer_radau_differences_the_whole_model(fmu, directional_calls):
    # scipy's Radau differencing the model itself: its nfev plus n = 2 columns per Jacobian
    r = _vanderpol(fmu("vanderpol", 3, directional=False), "radau")
    ref = _scipy("Radau", jac=False)
    assert r.stats["steps"] == len(ref.t) - 1
    assert r.stats["jacobian_evaluations"] == ref.njev
    assert r.stats["rhs_evaluations"] == ref.nfev + 2 * ref.njev
    assert directional_calls[0] == 0


def test_the_joined_jacobian_of_a_loop_around_the_fmu_is_the_analytic_one(fmu):
    # the PI loop of diagrams.py around the MSD FMU (m = 1 kg, k = 40 N/m, c = 0.8 N·s/m,
    # kp = 20, ki = 40): i' = r − x, x' = v, v' = (kp (r − x) + ki i − c v − k x) / m
    from blocksim.linear.solver_jacobian import build
    from tests.blocks.fmu.diagrams import pi_loop
    model = pi_loop(blocks.FMU(fmu("msd", 3, ("me", "cs"))), "y").compile()
    assert model.state_names() == ["i", "plant[0]", "plant[1]"]
    ctx = model.new_context()
    t, x = 0.1, np.array([0.3, -0.2, 0.5])
    ctx.checked_major_modes()(t, x, model.hits_at(t, init=True))   # the held constant
    np.testing.assert_allclose(build(model, ctx)(t, x), [[0.0, -1.0, 0.0], [0.0, 0.0, 1.0],
                                                         [40.0, -60.0, -0.8]],
                               rtol=0, atol=1e-12)
