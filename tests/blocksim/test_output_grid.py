"""The output grid (`output_step`, `output_times`): rows at the grid's exact times, filled
from the solver's dense output, with events still recorded on both sides."""

import math

import numpy as np
import pytest

import blocks
from blocksim import BlocksimError, Diagram, load, simulate
from blocksim.cli import main
from engine_helpers import BouncingBall, Counter

G, E, H0 = 9.81, 0.8, 1.0


def decay():
    """x' = -x, x(0) = 1: x = exp(-t)."""
    d = Diagram("decay")
    d.add("x", blocks.Integrator(x0=1.0))
    d.add("k", blocks.Gain(gain=-1.0))
    d.connect("x", "k")
    d.connect("k", "x")
    return d


def ball_height(t):
    """The analytic bouncing ball (h0 = 1 m, e = 0.8): free-fall parabolas between the
    impacts t1 = sqrt(2 h0 / g), t_{k+1} = t_k + 2 v_k / g, v_{k+1} = e v_k."""
    t1 = math.sqrt(2 * H0 / G)
    if t < t1:
        return H0 - 0.5 * G * t * t
    start, v = t1, E * G * t1
    while t > start + 2 * v / G:
        start, v = start + 2 * v / G, v * E
    s = t - start
    return v * s - 0.5 * G * s * s


@pytest.mark.parametrize("solver,opts", [
    ("rk45", {"rtol": 1e-10, "atol": 1e-12}), ("dop853", {"rtol": 1e-10, "atol": 1e-12}),
    ("radau", {"rtol": 1e-10, "atol": 1e-12}), ("bdf", {"rtol": 1e-10, "atol": 1e-12}),
    ("lsoda", {"rtol": 1e-10, "atol": 1e-12}), ("rk4", {"dt": 0.01})])
def test_grid_values_match_exp_at_the_grid_times(solver, opts):
    r = simulate(decay(), t_final=2.0, solver=solver, output_step=0.1, **opts)
    # the grid is n * 0.1 from integers, not accumulated, and ends at t_final
    assert np.array_equal(r.t, np.arange(21) * 0.1)
    # exp(-t) at the grid times to the solver's own accuracy (rtol 1e-10; rk4 at 0.01 s:
    # global error ~ h^4 / 120 ≈ 1e-10, the cubic Hermite between steps adds ~ h^4 / 384)
    assert np.max(np.abs(r["x.out"] - np.exp(-r.t))) < 5e-9
    assert np.array_equal(r.states[:, 0], r["x.out"])


def test_fixed_step_grid_between_steps_comes_from_the_hermite_interpolant():
    # rk4 at 0.25 s with a grid of 0.1 s: most grid times fall inside steps. The cubic
    # Hermite over one step errs by at most h^4/384 max|x''''| = 1.0e-5 for exp(-t);
    # rk4's own error at 0.25 s is below 3e-5 (h^4/120 per unit time).
    r = simulate(decay(), t_final=2.0, solver="rk4", dt=0.25, output_step=0.1)
    assert np.array_equal(r.t, np.arange(21) * 0.1)
    err = np.abs(r["x.out"] - np.exp(-r.t))
    assert err.max() < 5e-5
    assert err[[5, 10, 15, 20]].max() < 2e-5   # step ends 0.5, 1, 1.5, 2: rk4 alone


def test_output_step_not_dividing_the_span_ends_at_t_final():
    r = simulate(decay(), t_final=1.05, solver="rk45", rtol=1e-10, atol=1e-12, output_step=0.1)
    assert np.array_equal(r.t[:-1], np.arange(11) * 0.1) and r.t[-1] == 1.05
    assert r["x.out"][-1] == pytest.approx(math.exp(-1.05), rel=1e-9)


def test_events_are_recorded_on_both_sides_between_grid_times():
    # RK45's dense output is exact for the ball's parabolas, so at the grid times the
    # height is the analytic one up to the location of the impacts (1e-12 s)
    r = simulate(_ball(), t_final=2.5, solver="rk45", output_step=0.05)
    events = r.stats["event_times"]
    t1 = math.sqrt(2 * H0 / G)   # impacts at t1, then every 2 v_k / g with v_k = e^k g t1
    impacts = t1 + np.cumsum([0.0] + [2 * E ** k * t1 for k in range(1, 4)])
    assert np.allclose(events, impacts, atol=1e-9) and impacts[-1] < 2.5
    on_grid = np.isin(r.t, np.arange(51) * 0.05)
    assert on_grid.sum() == 51
    expected = np.array([ball_height(t) for t in r.t[on_grid]])
    assert np.max(np.abs(r["ball.h"][on_grid] - expected)) < 1e-9
    # each impact: two rows at its instant, the ball's velocity reversed between them
    for t_e in events:
        rows = np.flatnonzero(r.t == t_e)
        assert len(rows) == 2
        v_before, v_after = r.states[rows, 1]
        assert v_after == pytest.approx(-E * v_before, rel=1e-12)
    assert len(r.t) == 51 + 2 * len(events)


def _ball():
    d = Diagram("ball")
    d.add("ball", BouncingBall(h0=H0, restitution=E, g=G))
    return d


def test_held_outputs_between_steps_keep_the_value_before_the_next_hit():
    # A Counter sampled at 0.1 s outputs its count of earlier hits: 0 at t = 0, 1 at 0.1,
    # ...; on a grid of 0.025 s the count at t is floor(t / 0.1), also just before a hit
    d = decay()
    d.add("c", Counter(sample_time=0.1))
    r = simulate(d, t_final=0.5, solver="rk45", output_step=0.025)
    expected = np.floor(np.round(r.t / 0.1, 9))
    assert np.array_equal(r["c.count"], expected)


def test_output_times_are_recorded_exactly():
    times = [0.05, 0.3, 0.31, 1.7]
    r = simulate(decay(), t_final=2.0, solver="rk45", rtol=1e-10, atol=1e-12,
                 output_times=times)
    assert r.t.tolist() == times
    assert np.allclose(r["x.out"], np.exp(-np.array(times)), rtol=1e-9, atol=0)


def test_output_times_give_those_rows_only_even_across_events():
    # as Simulink's "produce specified output only": a table at the asked times, here
    # before and after the first impact (0.4515 s) and after the second (1.1740 s)
    times = [0.2, 0.6, 1.5]
    r = simulate(_ball(), t_final=2.0, solver="rk45", output_times=times)
    assert r.stats["events"] == 3 and r.t.tolist() == times
    assert np.allclose(r["ball.h"], [ball_height(t) for t in times], atol=1e-9)


def test_bad_grids_are_refused():
    with pytest.raises(BlocksimError, match="give output_step or output_times, not both"):
        simulate(decay(), t_final=1.0, output_step=0.1, output_times=[0.5])
    with pytest.raises(BlocksimError, match=r"output_step \(the output grid's spacing, s\) "
                                            r"must be positive and finite, got 0"):
        simulate(decay(), t_final=1.0, output_step=0)
    with pytest.raises(BlocksimError, match="gives 1000000001 output times .* at most 10000000"):
        simulate(decay(), t_final=1.0, output_step=1e-9)
    with pytest.raises(BlocksimError, match=r"output_times \(the recording times, s\) must be "
                                            r"a non-empty list of increasing finite times, "
                                            r"got \[0.5, 0.2\]"):
        simulate(decay(), t_final=1.0, output_times=[0.5, 0.2])
    with pytest.raises(BlocksimError, match=r"output_times must be increasing and within \[0, 1\]"):
        simulate(decay(), t_final=1.0, output_times=[0.5, 2.0])


DECAY_FILE = """\
name: decay
simulation: {t_final: 1.0, solver: rk45, rtol: 1.0e-10, atol: 1.0e-12, output_step: 0.25}
blocks:
  x: {type: Integrator, x0: 1.0}
  k: {type: Gain, gain: -1.0}
connections:
  - x -> k -> x
"""


def test_output_step_from_a_file_and_the_command(tmp_path, capsys):
    path = tmp_path / "decay.yaml"
    path.write_text(DECAY_FILE)
    r = simulate(load(path))
    assert r.t.tolist() == [0.0, 0.25, 0.5, 0.75, 1.0]
    assert np.allclose(r["x.out"], np.exp(-r.t), rtol=1e-9, atol=0)
    # the command's --output-step replaces the file's
    out = tmp_path / "r.npz"
    assert main(["run", str(path), "--output-step", "0.5", "--out", str(out), "--quiet"]) == 0
    from blocksim import Result
    assert Result.load(out).t.tolist() == [0.0, 0.5, 1.0]
    # output_times in a file
    path.write_text(DECAY_FILE.replace("output_step: 0.25", "output_times: [0.1, 0.2, 0.9]"))
    assert simulate(load(path)).t.tolist() == [0.1, 0.2, 0.9]


# ---- refine: rows inside each variable step (Simulink's ode45 Refine, default 4) --------
def _lag(**options):
    from blocksim import simulate
    from engine_helpers import first_order_lag_loop
    return simulate(first_order_lag_loop(), t_final=2.0, **options)


def test_refine_records_evenly_inside_each_step_from_the_dense_output():
    coarse, fine = _lag(refine=1), _lag()
    # the default 4: three rows evenly inside each step, then its end; same steps
    assert fine.stats["steps"] == coarse.stats["steps"]
    assert len(fine.t) == 4 * (len(coarse.t) - 1) + 1
    np.testing.assert_array_equal(fine.t[::4], coarse.t)
    np.testing.assert_allclose(fine.t[1::4], coarse.t[:-1] + np.diff(coarse.t) / 4, rtol=1e-15)
    # y' = 1 − y, y(0) = 0: y = 1 − e^−t at the inside rows too, to the solver's tolerance
    np.testing.assert_allclose(fine["y.out"], 1 - np.exp(-fine.t), atol=1e-4)


def test_refine_is_off_with_an_output_grid_or_a_fixed_step():
    grid = _lag(output_step=0.5)
    np.testing.assert_allclose(grid.t, [0.0, 0.5, 1.0, 1.5, 2.0])
    fixed = _lag(solver="rk4", dt=0.25)
    np.testing.assert_allclose(fixed.t, np.arange(9) * 0.25)


def test_a_bad_refine_is_refused():
    from blocksim import OptionError
    with pytest.raises(OptionError) as err:
        _lag(refine=0)
    assert str(err.value) == ("refine (rows per variable step) must be a whole number from 1 "
                              "to 100, got 0")
