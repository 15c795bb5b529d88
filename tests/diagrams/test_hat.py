"""The flagship HAT diagrams: static equilibrium, return after a displacement, the sea,
reproducibility. Short runs; the 120-s validation is `make validate` (validation/hat.py).

Expected values: the payload 226.7 kg weighs m·g = 2223.9 N; a 100:1 amplifier in static
equilibrium needs the human to hold m·g/α = 22.239 N (the chapter's "2224 N ... 22.4 N",
HAT_MODEL.md). Every other number here is a bound the issue sets.
"""

import os

import numpy as np
import pytest

import blocksim
from blocksim import simulate

HERE = os.path.dirname(__file__)
DIAGRAMS = os.path.join(HERE, "..", "..", "diagrams")
HYDRAULIC = os.path.join(DIAGRAMS, "hat.yaml")
IDEAL = os.path.join(DIAGRAMS, "hat_ideal_actuators.yaml")
STATIC_FORCE = 226.7 * 9.81 / 100.0          # N
CALM = {"sea_state_on": 0, "hand_motion_on": 0}


def run(path, t_final, **overrides):
    return simulate(blocksim.load(path, {**CALM, **overrides}), t_final=t_final)


@pytest.fixture(scope="module")
def calm_runs():
    return {name: run(path, 60.0) for name, path in (("hydraulic", HYDRAULIC), ("ideal", IDEAL))}


@pytest.mark.parametrize("name", ["hydraulic", "ideal"])
def test_calm_water_starts_and_stays_in_static_equilibrium(calm_runs, name):
    r = calm_runs[name]
    force = r["human.force"]
    # 22.24 N vertical from t = 0 on (no start-up transient), nothing sideways
    assert np.all(np.abs(force[:, 2] / STATIC_FORCE - 1) < 0.005)
    assert np.all(np.abs(force[:, :2]) < 1e-3)
    assert abs(force[0, 2] / STATIC_FORCE - 1) < 1e-6
    # the joints do not drift over 60 s
    q = r["arm.q"]
    assert np.max(np.abs(q - q[0])) < 1e-4
    # the home pose of HAT_MODEL.md: q = (0°, 61.64°, −83.97°) puts the tip at (1.88, 0, 1.20)
    assert np.allclose(np.degrees(q[0]), [0.0, 61.64, -83.97], atol=0.01)
    assert np.allclose(r["arm.tip"][0], [1.88, 0.0, 1.20], atol=1e-9)


def test_both_diagrams_agree_in_equilibrium(calm_runs):
    hyd, ideal = calm_runs["hydraulic"], calm_runs["ideal"]
    assert np.max(np.abs(hyd["arm.q"][-1] - ideal["arm.q"][-1])) < 1e-4
    assert abs(hyd["human.force"][-1, 2] / ideal["human.force"][-1, 2] - 1) < 1e-3


def test_hydraulic_rest_state_is_the_design_point(calm_runs):
    # HAT_MODEL.md's feasible design point, checked there in an independent model:
    # chamber pressures (A/B) 10.45/10.45, 12.81/8.09, 11.19/9.71 MPa (its static torques are
    # 1% below this arm's hand-computed ones, which moves them by < 0.04 MPa)
    r = calm_runs["hydraulic"]
    got = [r[f"hydraulics/j{j}.{p}"][0] / 1e6 for j in (1, 2, 3) for p in ("p1", "p2")]
    assert np.allclose(got, [10.45, 10.45, 12.81, 8.09, 11.19, 9.71], atol=0.05)


@pytest.mark.parametrize("stiffness", [100.0, 500.0, 2000.0])
def test_displaced_tip_returns_to_equilibrium(stiffness):
    # started with the tip 5, −5, 10 mm off the regulation point (the hand stays), the
    # accommodation loop brings it back: after 30 s the human force is 22.24 N within 0.1%
    r = run(HYDRAULIC, 30.0, human_stiffness=stiffness, tip_offset=[0.005, -0.005, 0.010])
    f0, f = r["human.force"][0], r["human.force"][-1]
    assert np.linalg.norm(f0 - [0, 0, STATIC_FORCE]) > 0.005 * stiffness   # it was displaced
    assert np.linalg.norm(f - [0, 0, STATIC_FORCE]) < 1e-3 * STATIC_FORCE


def test_sea_state_run_agrees_between_stiff_and_fixed_step_solvers():
    # the short version of the 120-s check (validation/hat.py): bdf at rtol 1e-6 and rk4 at a
    # fixed 1 ms step give the same tip trace on a common grid, within 1 mm (the bound;
    # they agree far closer)
    d = lambda: blocksim.load(HYDRAULIC, {"sea_ramp_time": 0.5})  # noqa: E731
    grid = np.linspace(0.0, 5.0, 51)
    stiff = simulate(d(), t_final=5.0, solver="bdf", rtol=1e-6, atol=1e-6, output_times=grid)
    fixed = simulate(d(), t_final=5.0, solver="rk4", dt=1e-3, output_times=grid)
    assert np.max(np.abs(stiff["arm.tip"] - fixed["arm.tip"])) < 1e-3
    # and the sea does move the tip (the comparison is not between two still arms)
    assert np.ptp(stiff["arm.tip"][:, 2]) > 1e-4


def test_same_seed_same_file_other_seed_other_sea(tmp_path):
    def saved(name, seed):
        r = simulate(blocksim.load(HYDRAULIC, {"seed": seed, "sea_ramp_time": 0.5}), t_final=3.0)
        r.save(tmp_path / name)
        return r
    a, _, c = saved("a.npz", 7), saved("b.npz", 7), saved("c.npz", 8)
    assert (tmp_path / "a.npz").read_bytes() == (tmp_path / "b.npz").read_bytes()
    assert not np.array_equal(a["sea_switch.out"], c["sea_switch.out"])


def test_results_carry_the_chapter_figure_presets(tmp_path):
    # `blocksim plot RESULTS --preset hat_tip` draws Figs. 21.18-21.20 from any saved run
    from blocksim import Result
    from blocksim.present.plotting import plot_result
    r = run(HYDRAULIC, 1.0)
    r.save(tmp_path / "hat.npz")
    back = Result.load(tmp_path / "hat.npz")
    assert set(back.meta["plot_presets"]) == {"hat_force", "hat_tip"}
    fig = plot_result(back, preset="hat_tip")
    ax = fig.axes[2]
    assert ax.get_title(loc="left") == "Z-direction tip position"
    assert np.array_equal(ax.lines[0].get_ydata(), back["arm.tip"][:, 2])
