"""Hybrid semantics (issue 15): modes held through solver steps, scheduled time events,
two rows at an event instant. Each case is checked against its closed form."""

import math

import numpy as np
import pytest

import blocks
from blocksim import BlocksimError, Diagram, Result, dump, load, simulate
from blocksim.solvers import SOLVERS
from engine_helpers import thermostat

FIXED = [name for name, cls in SOLVERS.items() if cls.fixed_step]
VARIABLE = [name for name, cls in SOLVERS.items() if not cls.fixed_step]

# ---- the thermostat -------------------------------------------------------------------
# T' = −0.45·T + 2.5·r, r = Relay(T): on (T >= 25) gives 0, off (T <= 23) gives 5, T(0) = 0.
# Heating (r = 5) drives T towards Th = 12.5/0.45; cooling towards 0. So
#   first switch (to on):  25 = Th·(1 − e^{−0.45 t})   →  t1 = ln(10)/0.45 = 5.116856 s,
#   each cooling 25 → 23:  ln(25/23)/0.45,
#   each heating 23 → 25:  ln((Th − 23)/(Th − 25))/0.45.
TH = 12.5 / 0.45


def thermostat_switches(t_final):
    times = [math.log(10) / 0.45]
    cool, heat = math.log(25 / 23) / 0.45, math.log((TH - 23) / (TH - 25)) / 0.45
    while True:
        nxt = times[-1] + (cool if len(times) % 2 else heat)
        if nxt > t_final:
            return np.array(times)
        times.append(nxt)


THERMOSTAT_RUNS = [("rk45", dict(rtol=1e-10, atol=1e-10)), ("rk23", dict(rtol=1e-10, atol=1e-10)),
                   ("dop853", dict(rtol=1e-10, atol=1e-10)), ("radau", dict(rtol=1e-10, atol=1e-10)),
                   ("bdf", dict(rtol=1e-10, atol=1e-10)), ("rk4", dict(dt=1e-3))]


def check_thermostat(solver, options, t_final):
    r = simulate(thermostat(), t_final=t_final, solver=solver, **options)
    expect = thermostat_switches(t_final)
    got = r.events.of("relay").time
    assert len(got) == len(expect)
    np.testing.assert_allclose(got, expect, rtol=0, atol=1e-6)
    assert got[0] == pytest.approx(5.116856, abs=1e-6)
    return r


@pytest.mark.parametrize("solver, options", THERMOSTAT_RUNS)
def test_thermostat_switches_at_the_analytic_times(solver, options):
    r = check_thermostat(solver, options, 9.0)
    # the relay's output is its mode: 5 (heating) up to the first switch, then 0
    first, second = thermostat_switches(9.0)[:2]
    before, after = r.t < first - 1e-6, (r.t > first + 1e-6) & (r.t < second - 1e-6)
    assert np.all(r["relay.out"][before] == 5.0) and np.all(r["relay.out"][after] == 0.0)


@pytest.mark.slow   # the 30-s run under `make validate`; the 9-s one above is its short version
@pytest.mark.parametrize("solver, options", THERMOSTAT_RUNS)
def test_thermostat_for_30_s(solver, options):
    check_thermostat(solver, options, 30.0)


def test_thermostat_at_default_tolerances_switches_every_time():
    # rk45 at rtol 1e-3 (Simulink's default): every switch, each within the solver's error
    r = simulate(thermostat(), t_final=30.0, solver="rk45")
    expect = thermostat_switches(30.0)
    np.testing.assert_allclose(r.events.of("relay").time, expect, rtol=0, atol=1e-4)


def test_saturation_with_zero_crossings_off_is_evaluated_at_the_instant():
    # Simulink's fallback: the output is clip(in) at every evaluation, so at every row;
    # the crossings are seen at the end of the step that passed them, not located
    d = Diagram("sat")
    d.add("s", blocks.Sine(amplitude=2.0))
    d.add("b", blocks.Saturation(1.0, -0.5), zero_crossings=False)
    d.add("i", blocks.Integrator())
    d.connect("s", "b")
    d.connect("b", "i")
    r = simulate(d, t_final=4.0, solver="rk45", refine=1)   # a row per step: r.t's steps
    np.testing.assert_array_equal(r["b.out"], np.clip(r["s.out"], -0.5, 1.0))
    crossed = np.array([math.pi / 6, 5 * math.pi / 6, math.pi + math.asin(0.25)])
    got = r.events.time
    assert len(got) == 3 and np.all(got > crossed)
    steps = np.diff(np.unique(r.t))
    assert np.all(got - crossed <= steps.max())     # within the step that passed it


# ---- the rate limiter from a square wave's edge ---------------------------------------

def square_rate_limited():
    d = Diagram("rate")
    d.add("sq", blocks.SignalGenerator(waveform="square", amplitude=1.0, frequency=1.0))
    d.add("rl", blocks.RateLimiter(1.0, -1.0))
    d.add("i", blocks.Integrator())
    d.connect("sq", "rl")
    d.connect("rl", "i")
    return d


def ramp_from_edges(t):
    """The ±1/s limiter on a unit square wave (+1 on [0, π), −1 on [π, 2π), ...): the
    output starts at the input and ramps from the value it had at each edge."""
    y = np.ones_like(t)
    y = np.where(t >= math.pi, np.maximum(1 - (t - math.pi), -1.0), y)
    return np.where(t >= 2 * math.pi, np.minimum(-1 + (t - 2 * math.pi), 1.0), y)


@pytest.mark.parametrize("solver, options", [("heun", dict(dt=0.01)), ("rk45", {})])
def test_rate_limiter_ramps_from_the_left_side_of_the_edge(solver, options):
    r = simulate(square_rate_limited(), t_final=8.0, solver=solver, **options)
    right = ~r.left_rows
    np.testing.assert_allclose(r["rl.out"][right], ramp_from_edges(r.t[right]), atol=1e-12)
    # at the edge: both rows at exactly π, the limiter still at 1 on both sides
    at = np.flatnonzero(r.t == math.pi)
    assert len(at) == 2 and r["rl.out"][at].tolist() == [1.0, 1.0]
    assert r["sq.out"][at].tolist() == [1.0, -1.0]


# ---- the limited Integrator -------------------------------------------------------------

def limited(source, upper=1.0):
    d = Diagram("limited")
    d.add("u", source)
    d.add("x", blocks.Integrator(upper=upper))
    d.connect("u", "x")
    return d


@pytest.mark.parametrize("solver", list(SOLVERS))
def test_limited_integrator_arrives_at_exactly_one(solver):
    # x' = 1 from 0 against the upper limit 1: x = t reaches it at t = 1 exactly (every
    # method integrates a constant rate exactly); located to the engine's 1e-12 s
    options = dict(dt=0.3) if solver in FIXED else {}
    r = simulate(limited(blocks.Constant(1.0)), t_final=2.0, solver=solver, **options)
    (t_arrival,) = r.events.of("x").time
    assert abs(t_arrival - 1.0) <= 2e-12
    assert np.all(r["x.out"][r.t >= 1.0] == 1.0)
    assert r.final_state.x[0] == 1.0


@pytest.mark.parametrize("solver", ["rk4", "dormand_prince", "rk45", "dop853", "radau"])
def test_limited_integrator_of_2cos_follows_2sin_and_the_limit(solver):
    # x' = 2 cos t: x = 2 sin t up to the limit 1 at π/6, held until the input turns
    # negative at π/2, then 1 + 2 sin t − 2
    options = dict(dt=0.01) if solver in FIXED else dict(rtol=1e-10, atol=1e-12)
    r = simulate(limited(blocks.Sine(amplitude=2.0, phase=math.pi / 2)), t_final=4.0,
                 solver=solver, **options)
    np.testing.assert_allclose(r.events.of("x").time, [math.pi / 6, math.pi / 2], atol=1e-9)
    t = r.t
    exact = np.where(t < math.pi / 6, 2 * np.sin(t),
                     np.where(t < math.pi / 2, 1.0, 2 * np.sin(t) - 1.0))
    np.testing.assert_allclose(r["x.out"], exact, atol=1e-8)


# ---- a scheduled Step seen by a sample hit at the same instant --------------------------

def step_into_zoh():
    d = Diagram("step_zoh")
    d.add("step", blocks.Step(step_time=1.0))
    d.add("hold", blocks.ZeroOrderHold(0.1))
    d.add("sine", blocks.Sine())
    d.add("x", blocks.Integrator())
    d.connect("step", "hold")
    d.connect("sine", "x")
    return d


@pytest.mark.parametrize("solver", list(SOLVERS))
@pytest.mark.parametrize("t_final", [1.0, 2.0, 3.7, 5.0, 100.0])
def test_sample_hit_at_a_step_sees_the_new_value(solver, t_final):
    # the Step's instant is scheduled, so the hit at 1 s samples 1 (Simulink), never 0
    options = dict(dt=0.05) if solver in FIXED else {}
    r = simulate(step_into_zoh(), t_final=t_final, solver=solver, **options)
    rows = np.flatnonzero(r.t == 1.0)
    assert len(rows) == 2                              # the left and the right value
    assert r["step.out"][rows].tolist() == [0.0, 1.0]
    assert r["hold.out"][rows].tolist() == [0.0, 1.0]
    assert np.all(r["hold.out"][r.t < 1.0] == 0.0) and np.all(r["hold.out"][r.t > 1.0] == 1.0)
    assert list(r.events) == [(1.0, "step", -1, 0)]


# ---- results at event instants ---------------------------------------------------------

def test_event_instant_has_exactly_two_rows_and_two_sided_interpolation():
    r = simulate(step_into_zoh(), t_final=2.0, solver="rk45")
    assert np.count_nonzero(r.t == 1.0) == 2 and np.count_nonzero(r.left_rows) == 1
    assert r.interpolate("step.out", [1.0], side="left").tolist() == [0.0]
    assert r.interpolate("step.out", [1.0], side="right").tolist() == [1.0]
    # between rows of one side the interpolation is linear: the integral of sin is 1 − cos t
    mid = np.array([0.55, 1.0, 1.45])
    np.testing.assert_allclose(r.interpolate("x.out", mid), 1 - np.cos(mid), atol=1e-3)
    with pytest.raises(BlocksimError, match="side must be 'left' or 'right', got 'up'"):
        r.interpolate("x.out", mid, side="up")


def test_events_table_names_block_crossing_and_direction():
    # Saturation(1, −0.5) of 2 sin t: the upper limit (signal 0) rises through at π/6 and
    # falls back at 5π/6; the lower (signal 1) falls through at π + asin(1/4)
    d = Diagram("sat")
    d.add("s", blocks.Sine(amplitude=2.0))
    d.add("b", blocks.Saturation(1.0, -0.5))
    d.add("i", blocks.Integrator())
    d.connect("s", "b")
    d.connect("b", "i")
    r = simulate(d, t_final=4.0, solver="rk45")
    ev = r.events
    assert ev.block == ["b", "b", "b"]
    assert ev.crossing.tolist() == [0, 0, 1] and ev.direction.tolist() == [1, -1, -1]
    np.testing.assert_allclose(ev["time"], [math.pi / 6, 5 * math.pi / 6,
                                            math.pi + math.asin(0.25)], atol=1e-8)
    # the left row keeps the mode held through the step (within: out = in), the right
    # row has the new one (at the limit: out = 1)
    (k,) = np.flatnonzero(r.left_rows & (np.abs(r.t - math.pi / 6) < 1e-8))
    assert r["b.out"][k] == r["s.out"][k] and r["b.out"][k + 1] == 1.0


def test_saturation_holds_its_mode_through_a_step():
    # a fixed step crossing the limit: the stages see the held branch (out = in), so
    # the integral of the saturated ramp t is exact: ∫ min(t, 1) = 1/2 + (t − 1)
    d = Diagram("ramp")
    d.add("u", blocks.Clock())
    d.add("b", blocks.Saturation(1.0, -1.0))
    d.add("i", blocks.Integrator())
    d.connect("u", "b")
    d.connect("b", "i")
    r = simulate(d, t_final=2.0, solver="rk4", dt=0.3)
    assert r.final("i.out") == pytest.approx(1.5, abs=1e-12)


def test_zero_crossings_off_per_block_from_a_file(tmp_path):
    text = """
name: relay_file
blocks:
  s: {type: Sine}
  r: {type: Relay, on_point: 0.5, off_point: -0.5, zero_crossings: off}
  i: {type: Integrator}
connections:
  - s -> r -> i
simulation: {t_final: 3.0, solver: rk4, dt: 0.1}
"""
    path = tmp_path / "relay.yaml"
    path.write_text(text, encoding="utf-8")
    r = simulate(load(path))
    # sin t reaches 0.5 at π/6 = 0.5236 s: without location the relay switches at the
    # first major step after it, 0.6 s (the grid)
    assert r.events.of("r").time.tolist() == pytest.approx([0.6])
    path.write_text(text.replace("zero_crossings: off", "zero_crossings: maybe"), encoding="utf-8")
    with pytest.raises(BlocksimError, match="'zero_crossings' must be on or off"):
        load(path)


def test_zero_crossings_off_for_the_diagram_from_a_file(tmp_path):
    path = tmp_path / "relay.yaml"
    path.write_text("""
name: relay_file
blocks:
  s: {type: Sine}
  r: {type: Relay, on_point: 0.5, off_point: -0.5}
  i: {type: Integrator}
connections:
  - s -> r -> i
simulation: {t_final: 3.0, solver: rk4, dt: 0.1, zero_crossings: off}
""", encoding="utf-8")
    r = simulate(load(path))
    assert r.events.of("r").time.tolist() == pytest.approx([0.6])
    # on by default: located at π/6
    r = simulate(load(path), zero_crossings=True)
    assert r.events.of("r").time.tolist() == pytest.approx([math.pi / 6], abs=1e-9)


def test_modes_continue_from_the_final_state():
    # the relay's hysteresis survives a restart: split at 6 s (on, cooling) the second
    # run keeps switching at the analytic instants
    first = simulate(thermostat(), t_final=6.0, solver="rk45", rtol=1e-10, atol=1e-10)
    second = simulate(thermostat(), t_final=9.0, solver="rk45", rtol=1e-10, atol=1e-10,
                      initial_state=first.final_state)
    expect = thermostat_switches(9.0)
    np.testing.assert_allclose(second.events.of("relay").time, expect[expect > 6.0], atol=1e-6)


def test_events_and_modes_survive_a_file_and_a_restart(tmp_path):
    # the event table and the final modes travel in the result file: a run continued
    # from the loaded final state switches at the same analytic instants
    first = simulate(thermostat(), t_final=6.0, solver="rk45", rtol=1e-10, atol=1e-10)
    first.save(tmp_path / "r.npz")
    loaded = Result.load(tmp_path / "r.npz")
    assert list(loaded.events) == list(first.events)
    np.testing.assert_array_equal(loaded.final_state.modes, first.final_state.modes)
    second = simulate(thermostat(), t_final=9.0, solver="rk45", rtol=1e-10, atol=1e-10,
                      initial_state=loaded.final_state)
    expect = thermostat_switches(9.0)
    np.testing.assert_allclose(second.events.of("relay").time, expect[expect > 6.0], atol=1e-6)


def test_zero_crossings_off_is_written_back(tmp_path):
    d = Diagram("w")
    d.add("s", blocks.Sine())
    d.add("r", blocks.Relay(), zero_crossings=False)
    d.connect("s", "r")
    dump(d, tmp_path / "w.yaml")
    assert load(tmp_path / "w.yaml").blocks["r"].zero_crossings_enabled is False


def test_zero_crossings_setting_errors_name_what_is_wrong(tmp_path):
    model = thermostat().compile()
    with pytest.raises(BlocksimError, match=r"this model was compiled with zero crossings on; "
                                            r"compile it with zero_crossings=False instead"):
        simulate(model, t_final=1.0, zero_crossings=False)
    path = tmp_path / "bad.yaml"
    path.write_text("""
name: bad
blocks:
  s: {type: Sine}
  i: {type: Integrator}
connections:
  - s -> i
simulation: {t_final: 1.0, zero_crossings: 3}
""", encoding="utf-8")
    with pytest.raises(BlocksimError, match=r"bad.yaml:8: simulation zero_crossings "
                                            r"\(zero-crossing location\) must be on or off, got 3"):
        load(path)


@pytest.mark.parametrize("solver", list(SOLVERS))
@pytest.mark.parametrize("t_final", [2.0, 3.7])
def test_clock_driven_switch_seen_by_a_hit_at_its_instant(solver, t_final):
    # Switch(threshold 1) on the Clock: 0 before 1 s, 1 from 1 s on. The step ends at the
    # hit t = 1 where t − 1 = 0 already counts as crossed, so the event is at exactly 1 s
    # and the hit there samples the new value
    d = Diagram("clock_switch")
    for name, block in (("clk", blocks.Clock()), ("one", blocks.Constant(1.0)),
                        ("zero", blocks.Constant(0.0)), ("sw", blocks.Switch(threshold=1.0)),
                        ("hold", blocks.ZeroOrderHold(0.1)), ("s", blocks.Sine()),
                        ("x", blocks.Integrator())):
        d.add(name, block)
    for src, dst in (("one", "sw.in1"), ("clk", "sw.in2"), ("zero", "sw.in3"), ("sw", "hold"),
                     ("s", "x")):
        d.connect(src, dst)
    options = dict(dt=0.05) if solver in FIXED else {}
    r = simulate(d, t_final=t_final, solver=solver, **options)
    rows = np.flatnonzero(r.t == 1.0)
    assert r["hold.out"][rows].tolist() == [0.0, 1.0]
    assert r.events.time.tolist() == [1.0]


def test_fixed_step_lands_on_an_off_grid_time_event_and_returns_to_the_grid():
    # Step at 1.05 s under rk4 at 0.1 s: the loop steps to 1.05 exactly, then back onto the
    # grid at 1.1; ∫ step over [0, 2] = 2 − 1.05 exactly (a constant rate on each piece)
    d = Diagram("offgrid")
    d.add("u", blocks.Step(step_time=1.05))
    d.add("i", blocks.Integrator())
    d.connect("u", "i")
    r = simulate(d, t_final=2.0, solver="rk4", dt=0.1)
    assert r.final("i.out") == pytest.approx(0.95, abs=1e-14)
    assert np.count_nonzero(r.t == 1.05) == 2
    grid = r.t[r.t > 1.05]
    np.testing.assert_allclose(grid, np.round(grid, 10), atol=1e-12)   # back on the 0.1 grid
    assert grid[0] == pytest.approx(1.1, abs=1e-12)
