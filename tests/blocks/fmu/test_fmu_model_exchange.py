"""Model-exchange FMUs in a diagram: their states integrated by blocksim's solvers."""

import math

import numpy as np
import pytest

import blocks
import blocksim
from blocksim import Diagram

from tests.blocks.fmu.diagrams import msd_blocks, msd_fmu, vanderpol_blocks

# (solver, options, bound): the explicit solvers do the same arithmetic on the same state
# vector; radau's finite-difference Jacobian sees the states in another order, so its
# Newton iterates differ at the solver tolerance (rtol 1e-8 → 1e-6 m over the run)
SOLVERS = [("rk4", {"dt": 2e-3}, 1e-12), ("rk45", {"rtol": 1e-8, "atol": 1e-10}, 1e-12),
           ("radau", {"rtol": 1e-8, "atol": 1e-10}, 1e-6)]


@pytest.mark.parametrize("fmi", [2, 3])
@pytest.mark.parametrize("solver,options,bound", SOLVERS, ids=[s[0] for s in SOLVERS])
def test_msd_fmu_equals_the_block_built_model(fmu, fmi, solver, options, bound):
    # independent implementation: the same equations from Integrators and Gains
    t = np.linspace(0.0, 1.0, 51)
    a = blocksim.simulate(msd_fmu(fmu("msd", fmi, ("me", "cs"))), t_final=1.0, solver=solver,
                          output_times=t, **options)
    b = blocksim.simulate(msd_blocks(), t_final=1.0, solver=solver, output_times=t, **options)
    assert abs(a.stats["steps"] - b.stats["steps"]) <= 1
    np.testing.assert_allclose(a["plant.y"], b["x.out"], rtol=0, atol=bound)
    np.testing.assert_allclose(a["plant.a"], b["acc.out"], rtol=0, atol=40 * bound)


@pytest.mark.parametrize("fmi", [2, 3])
def test_bouncing_ball_impacts_at_the_analytic_times(fmu, fmi):
    # free fall from h0 = 1 m: t1 = sqrt(2 h0 / g), then each flight lasts 2 e^n v1 / g
    # with v1 = g t1 (restitution e = 0.7, g = 9.81 m/s², the FMU's defaults)
    d = Diagram("ball")
    d.add("ball", blocks.FMU(fmu("bouncing_ball", fmi)))
    r = blocksim.simulate(d, t_final=2.0, solver="rk45")
    falls = [t for t, sign in zip(r.events["time"], r.events["direction"]) if sign < 0]
    g, e = 9.81, 0.7
    t1 = math.sqrt(2.0 / g)
    expected = [t1 + sum(2 * e ** k * t1 for k in range(1, n)) for n in range(1, 5)]
    assert len(falls) == 4
    np.testing.assert_allclose(falls, expected, rtol=0, atol=1e-9)
    assert np.min(r["ball.height"]) > -1e-9   # never through the floor


def _vanderpol_steps(path, t_final):
    d = Diagram("vdp")
    d.add("vdp", blocks.FMU(path))
    a = blocksim.simulate(d, t_final=t_final, solver="radau", rtol=1e-6, atol=1e-6)
    b = blocksim.simulate(vanderpol_blocks(), t_final=t_final, solver="radau", rtol=1e-6,
                          atol=1e-6)
    return a, b


def test_vanderpol_mu_1000_under_radau_short(fmu):
    # the block-built model with the same equations is the reference for the step count
    a, b = _vanderpol_steps(fmu("vanderpol", 3), 300.0)
    assert abs(a.stats["steps"] - b.stats["steps"]) <= 0.1 * b.stats["steps"]
    assert a["vdp.y"][-1] == pytest.approx(b["x0.out"][-1], abs=1e-6)


@pytest.mark.slow
@pytest.mark.parametrize("fmi", [2, 3])
def test_vanderpol_mu_1000_under_radau_full_period(fmu, fmi):
    a, b = _vanderpol_steps(fmu("vanderpol", fmi), 3000.0)
    assert abs(a.stats["steps"] - b.stats["steps"]) <= 0.1 * b.stats["steps"]
    assert a["vdp.y"][-1] == pytest.approx(b["x0.out"][-1], abs=1e-5)


@pytest.mark.parametrize("fmi", [2, 3])
def test_linearize_through_the_msd_fmu_gives_its_analytic_poles(fmu, fmi):
    # m s² + c s + k = 0: s = −c/2m ± j sqrt(k/m − (c/2m)²), m = 2 kg, k = 40 N/m, c = 0.8 N·s/m
    lm = blocksim.linearize(msd_fmu(fmu("msd", fmi, ("me", "cs"))), ["force.out"], ["plant.y"])
    sigma, wd = -0.8 / 4.0, math.sqrt(40.0 / 2.0 - 0.04)
    poles = sorted(lm.poles(), key=lambda p: p.imag)
    np.testing.assert_allclose(poles, [complex(sigma, -wd), complex(sigma, wd)], atol=1e-5)
    # the static gain 1/k (m/N), from the same linear model
    assert (lm.C @ np.linalg.solve(-lm.A, lm.B) + lm.D)[0, 0] == pytest.approx(1 / 40.0,
                                                                              rel=1e-5)


def test_output_feedthrough_comes_from_the_model_structure(fmu):
    # the model description: y depends on the state x only, a = (F − c v − k x)/m on F
    block = blocks.FMU(fmu("msd", 3, ("me", "cs")))
    feeds = {p.name: p.feedthrough for p in block.output_ports}
    assert feeds == {"y": [], "a": ["F"]}


def test_two_runs_of_one_model_each_have_their_own_instance(fmu):
    # the instance is per run: a second run of the same compiled Model (and one
    # interleaved through a saved state) gives the first run's values exactly
    model = msd_fmu(fmu("msd", 2, ("me", "cs"))).compile()
    first = blocksim.simulate(model, t_final=0.4, solver="rk4", dt=2e-3)
    half = blocksim.simulate(model, t_final=0.2, solver="rk4", dt=2e-3)
    again = blocksim.simulate(model, t_final=0.4, solver="rk4", dt=2e-3)
    rest = blocksim.simulate(model, t_final=0.4, solver="rk4", dt=2e-3,
                             initial_state=half.final_state)
    np.testing.assert_array_equal(first["plant.y"], again["plant.y"])
    assert rest["plant.y"][-1] == pytest.approx(first["plant.y"][-1], abs=1e-12)


@pytest.mark.slow
def test_accelerated_mode_calls_the_fmu_back_with_the_usual_warning(fmu):
    # the normal mode is the reference; the FMU's callbacks have no kernel
    d = msd_fmu(fmu("msd", 3, ("me", "cs")))
    normal = blocksim.simulate(d, t_final=0.5, solver="rk4", dt=1e-3)
    with pytest.warns(Warning, match=r"block 'plant' \(FMU\) derivatives.*no kernel"):
        fast = blocksim.simulate(d, t_final=0.5, solver="rk4", dt=1e-3, mode="accelerated")
    np.testing.assert_allclose(fast["plant.y"], normal["plant.y"], rtol=0, atol=1e-12)


def test_a_pickled_fmu_block_reopens_its_file_and_runs_the_same(fmu):
    # what a Dask worker receives: the block pickles as its file and settings
    import pickle
    d = msd_fmu(fmu("msd", 3, ("me", "cs")))
    copy = pickle.loads(pickle.dumps(d))
    a = blocksim.simulate(d, t_final=0.2, solver="rk4", dt=2e-3)
    b = blocksim.simulate(copy, t_final=0.2, solver="rk4", dt=2e-3)
    np.testing.assert_array_equal(a["plant.y"], b["plant.y"])
