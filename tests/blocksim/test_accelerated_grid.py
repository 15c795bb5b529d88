"""The accelerated mode's native fixed-step loop with an output grid (issue 17).

The grid's rows between steps are made inside the native segment, as the normal loop's
`_record_grid` makes them: the step's cubic Hermite at the grid time, then a major pass
there. Expected values: the normal mode's rows (the reference; its grid is checked
against analytic solutions in test_output_grid.py), to 1e-10 relative as the issue asks
for fixed steps, and an analytic solution where one is at hand. That the native loop
took the steps is read from `stats["native_steps"]` (the steps taken in native
segments): the Python loop takes only the step onto each sample hit and the final
time, and a step at which something happens (a zero crossing, a mode change, a full
buffer).
"""

import numpy as np
import pytest

import blocks
from blocksim import Diagram
from mode_check import assert_same, both


def integrated_sine(scope=False):
    """y' = sin t, y(0) = 0: y = 1 − cos t."""
    d = Diagram("sine_integral")
    d.add("src", blocks.Sine())
    d.add("y", blocks.Integrator())
    d.connect("src", "y")
    if scope:
        d.add("scope", blocks.Scope(name="seen", decimation=3))
        d.connect("y", "scope")
    return d


def test_a_grid_between_the_steps_is_recorded_natively():
    # 1.5 ms on 1 ms steps: two steps in three hold a grid time inside
    normal, accelerated = both(integrated_sine(), t_final=1.0, solver="rk4", dt=1e-3,
                               output_step=0.0015)
    assert_same(normal, accelerated, counts=True)
    expected_t = np.append(np.arange(667) * 0.0015, 1.0)   # 0, 1.5 ms, … 0.999 s, t_final
    np.testing.assert_allclose(accelerated.t, expected_t, rtol=0, atol=1e-15)
    # rk4 at 1 ms and its Hermite: errors ~1e-13; y = 1 − cos t
    np.testing.assert_allclose(accelerated["y.out"], 1 - np.cos(expected_t), rtol=0, atol=1e-11)
    # steps 1..999 natively, the last one (onto t_final) by the Python loop
    assert accelerated.stats["steps"] == 1000
    assert accelerated.stats["native_steps"] == 999


def test_irregular_output_times():
    # output_times: some between steps, some on step ends (0.5 s, 0.8 s, t_final), one
    # right after the start and two in one step
    times = [0.0, 0.0003, 0.1, 0.1234567, 0.12349, 0.5, 0.77777, 0.8, 0.9995, 1.0]
    normal, accelerated = both(integrated_sine(), t_final=1.0, solver="rk4", dt=1e-3,
                               output_times=times)
    assert_same(normal, accelerated, counts=True)
    np.testing.assert_array_equal(accelerated.t, times)
    np.testing.assert_allclose(accelerated["y.out"], 1 - np.cos(times), rtol=0, atol=1e-11)
    assert accelerated.stats["native_steps"] == 999


def test_a_grid_whose_rows_overfill_the_buffers(monkeypatch):
    # 0.25 ms on 1 ms steps: 4 rows a step (3 inside, the step end). With 16-row buffers
    # a segment holds 4 steps and stops before the 5th, which the Python loop takes:
    # 200 cycles of 4 native steps + 1 Python step (the last Python one onto t_final)
    from blocksim.accelerated import run
    monkeypatch.setattr(run, "CHUNK", 16)
    normal, accelerated = both(integrated_sine(), t_final=1.0, solver="rk4", dt=1e-3,
                               output_step=0.00025)
    assert_same(normal, accelerated, counts=True)
    assert len(accelerated.t) == 4001
    assert accelerated.stats["native_steps"] == 800


def sampled_lag():
    """A lag following a sine sampled every 50 ms: x' = zoh(sin 3t) − x."""
    d = Diagram("sampled_lag")
    d.add("src", blocks.Sine(frequency=3.0))
    d.add("zoh", blocks.ZeroOrderHold(sample_time=0.05))
    d.add("err", blocks.Sum("+-"))
    d.add("lag", blocks.Integrator())
    d.connect("src", "zoh")
    d.connect("zoh", "err.in1")
    d.connect("lag", "err.in2")
    d.connect("err", "lag")
    return d


def test_a_grid_with_a_sample_rate_block():
    # 12 ms on 5 ms steps, hits every 50 ms: the Python loop takes the step onto each of
    # the 20 hits (the last one is t_final), the native loop the 180 others
    normal, accelerated = both(sampled_lag(), t_final=1.0, solver="rk4", dt=5e-3,
                               output_step=0.012)
    assert_same(normal, accelerated, counts=True)
    assert accelerated.stats["steps"] == 200
    assert accelerated.stats["native_steps"] == 180
    # the held value at a grid time is the sine at the last hit (on a hit: that hit's)
    t = accelerated.t
    last_hit = np.floor(t / 0.05 + 1e-9) * 0.05
    np.testing.assert_allclose(accelerated["zoh.out"], np.sin(3 * last_hit), rtol=0, atol=1e-14)


def test_a_grid_with_zero_crossings_and_modes():
    # 2 sin 2πt through a saturation at ±1: its limits, crossed at t = 1/12, 5/12, 7/12
    # and 11/12 s (sin 2πt = ±1/2), are events of the Python loop; between them the
    # native loop takes the steps and their grid rows
    d = Diagram("saturated")
    d.add("src", blocks.Sine(amplitude=2.0, frequency=2 * np.pi))
    d.add("sat", blocks.Saturation(upper=1.0, lower=-1.0))
    d.add("y", blocks.Integrator())
    d.connect("src", "sat")
    d.connect("sat", "y")
    normal, accelerated = both(d, t_final=1.0, solver="rk4", dt=1e-3, output_step=0.0015)
    assert_same(normal, accelerated, counts=True)
    assert accelerated.stats["event_times"] == normal.stats["event_times"]
    assert accelerated.stats["event_times"] == pytest.approx([1 / 12, 5 / 12, 7 / 12, 11 / 12],
                                                             abs=1e-9)
    # each crossing stops a segment: the Python loop takes the step that crosses, the
    # step it integrates afresh up to just before the crossing (_state_after) and, at
    # the end, the step onto t_final; the native loop takes the rest, the remainders of
    # the crossed steps included (1000 + 4 + 4 steps in all)
    assert accelerated.stats["steps"] == 1008
    assert accelerated.stats["native_steps"] == 1008 - 2 * 4 - 1


def test_a_scope_on_a_grid_logs_every_nth_recorded_row():
    # a Scope's decimation counts the recorded rows (Recorder.record), on a grid the
    # grid's rows, not the solver's steps
    normal, accelerated = both(integrated_sine(scope=True), t_final=0.5, solver="rk4",
                               dt=0.01, output_step=0.015, log=["y.out"])
    times, values = accelerated.logs["seen"]
    np.testing.assert_array_equal(times, normal.logs["seen"][0])
    np.testing.assert_allclose(values, normal.logs["seen"][1], rtol=1e-10)
    np.testing.assert_allclose(times, accelerated.t[::3], rtol=0, atol=0)
    assert accelerated.stats["native_steps"] == 49
    # rk4 at 10 ms and its Hermite: errors ~1e-9; y = 1 − cos t
    np.testing.assert_allclose(values, 1 - np.cos(times), rtol=0, atol=1e-8)


@pytest.mark.slow
def test_the_flagship_120_s_on_rk4_in_both_modes():
    # diagrams/hat.yaml, its 50-ms grid (between the 4-ms steps), 120 s: every trace of
    # the accelerated run within 1e-10 of that trace's own scale (its largest magnitude
    # in the normal run; a pointwise relative measure is meaningless where a velocity
    # passes through 0) and the tip within 1e-9 m — the rule for fixed steps.
    # The two differ only by rounding (numba's order of operations), which the run
    # carries along: ~1e-11 of the scale over 20 s.
    from pathlib import Path
    from blocksim import load
    model = load(str(Path(__file__).resolve().parents[2] / "diagrams" / "hat.yaml")).compile()
    normal, accelerated = both(model, t_final=120.0, solver="rk4", dt=4e-3)
    np.testing.assert_array_equal(accelerated.t, normal.t)
    assert len(normal.t) == 2401                       # the diagram's output_step: 50 ms
    # the Python loop takes the step after each full segment of CHUNK native steps and
    # the step onto t_final: 30000 − 7 − 1 with CHUNK = 4096
    from blocksim.accelerated.run import CHUNK
    full_segments = (30000 - 1) // (CHUNK + 1)
    assert accelerated.stats["native_steps"] == 30000 - full_segments - 1
    for name in normal.names:
        a = np.asarray(accelerated[name]).reshape(len(normal.t), -1)
        n = np.asarray(normal[name]).reshape(len(normal.t), -1)
        for j in range(n.shape[1]):
            scale = np.max(np.abs(n[:, j]))
            np.testing.assert_allclose(a[:, j], n[:, j], rtol=0, atol=1e-10 * scale,
                                       err_msg=f"{name}[{j}]")
    scale = np.max(np.abs(normal.states), axis=0)
    assert np.all(np.abs(accelerated.states - normal.states) <= 1e-10 * scale)
    np.testing.assert_allclose(accelerated["arm.tip"], normal["arm.tip"], rtol=0, atol=1e-9)
