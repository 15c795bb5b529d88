"""Conditional subsystems (issue 23): enabled, triggered, resettable and action subsystems,
If, SwitchCase and Merge, in the normal mode, each against an analytic answer (the
formulas in conditional_diagrams.py, derived there from the inputs' definitions)."""

from __future__ import annotations

import math

import numpy as np
import pytest

import blocks
from blocksim import DiagramError, Subsystem, Diagram, simulate
from blocksim.errors import DiagramFileError, ParameterError
from blocksim.files.loader import load

from conditional_diagrams import (CASES, INITIAL, absolute_value, discrete_counter_enabled,
                                   enabled_expected, enabled_integrator, nested_counter,
                                   resettable_expected,
                                   resettable_integrator, sample_and_hold, switch_case,
                                   switch_case_expected)

SOLVERS = {"rk4": {"dt": 0.25}, "rk45": {}, "radau": {}, "bdf": {}}


def right_rows(result, t):
    """The index of the last row at time t (an event's right side)."""
    return np.nonzero(result.t == t)[0][-1]


# ---- enabled --------------------------------------------------------------------------

@pytest.mark.parametrize("solver", SOLVERS)
@pytest.mark.parametrize("states, outputs", [("held", "held"), ("reset", "held"),
                                             ("held", "reset")])
def test_enabled_integrator_under_a_square_wave(solver, states, outputs):
    """Staircase (states held), sawtooth (states reset), INITIAL while off (outputs reset):
    the integral of 1 over the on-time. The edges are time events, so every row matches
    to rounding (the solvers' weights and step sizes are not exact binary fractions:
    1e-12), and the staircase reaches 5.0 at t = 10."""
    d = enabled_integrator("pulse", states, outputs)
    r = simulate(d, t_final=10.0, solver=solver, **SOLVERS[solver])
    expected = enabled_expected(r.t, r.left_rows, "pulse", states, outputs)
    np.testing.assert_allclose(r["hold.y"], expected, rtol=0, atol=1e-12)
    if states == "held" and outputs == "held":
        assert r.t[-1] == 10.0 and abs(r["hold.y"][-1] - 5.0) <= 1e-12
    if outputs == "reset":   # exactly the initial output in the off intervals
        off = (np.floor(r.t) % 2 == 1) & ~r.left_rows
        assert off.sum() > 5 and np.all(r["hold.y"][off] == INITIAL)
    events = r.events.of("hold")
    assert list(events.time) == [float(k) for k in range(1, 11)]   # t_final's edge too
    assert list(events.direction) == [-1, 1] * 5   # disable, enable, ...


@pytest.mark.parametrize("solver", ["rk45", "radau", "bdf"])
@pytest.mark.parametrize("states, outputs", [("held", "held"), ("reset", "held"),
                                             ("held", "reset")])
def test_enable_sign_change_is_a_located_zero_crossing(solver, states, outputs):
    """enable = sin(π(t − 0.5)) changes sign at t = k + 0.5: each switch is located to
    1e-9 s (not sampled on a grid), and the output follows the analytic answer."""
    d = enabled_integrator("sine", states, outputs)
    r = simulate(d, t_final=10.0, solver=solver)
    events = r.events.of("hold")
    np.testing.assert_allclose(events.time, np.arange(10) + 0.5, rtol=0, atol=1e-9)
    assert list(events.direction) == [1, -1] * 5
    expected = enabled_expected(r.t, r.left_rows, "sine", states, outputs)
    np.testing.assert_allclose(r["hold.y"], expected, rtol=0, atol=1e-9)


def test_disabled_states_freeze_and_the_solver_sees_zero_derivatives():
    """While off, the Integrator's derivative is 0 (the state is frozen, its value the
    on-time so far: 1.0 from t = 1 to 2)."""
    model = enabled_integrator("pulse").compile()
    ctx = model.new_context()
    x = np.array([0.7])
    assert ctx.minor(0.0, x)[0] == 0.0        # before the first event: flags off
    ctx.discrete[model.block("hold").d_start] = 1.0
    assert ctx.minor(0.0, x)[0] == 1.0


# ---- triggered ------------------------------------------------------------------------

@pytest.mark.parametrize("solver, options", [("rk45", {}), ("rk4", {"dt": 0.05})])
def test_triggered_sample_and_hold_and_edge_counter(solver, options):
    """At each rising edge t_k = k + 0.25 the output is sin(t_k) exactly and holds until
    the next; a Unit Delay inside is the value at the previous edge, so the counter
    (Unit Delay + 1) reads k + 1 at edge k."""
    r = simulate(sample_and_hold("rising"), t_final=3.0, solver=solver, **options)
    events = r.events.of("s")
    edges = [k + 0.25 for k in range(3)]
    assert list(events.time) == edges and set(events.direction) == {1}
    for k, te in enumerate(edges):
        i = right_rows(r, te)
        assert r["s.y"][i] == math.sin(te)
        assert r["s.n"][i] == k + 1 and r["s.previous"][i] == k
    held = r.t > 2.25
    assert np.all(r["s.y"][held] == math.sin(2.25)) and np.all(r["s.n"][held] == 3)
    assert np.all(r["s.y"][r.t < 0.25] == 0.0)   # before the first edge: initial output


def test_triggered_either_counts_both_edges():
    """`either`: the rising edges at k + 0.25 and the falling ones at k + 0.55."""
    r = simulate(sample_and_hold("either"), t_final=3.0, solver="rk45")
    edges = sorted([k + 0.25 for k in range(3)] + [k + 0.55 for k in range(3)])
    events = r.events.of("s")
    np.testing.assert_allclose(events.time, edges, rtol=0, atol=1e-12)
    assert list(events.direction) == [1, -1] * 3
    for k, te in enumerate(events.time):
        i = right_rows(r, te)
        assert r["s.y"][i] == math.sin(te) and r["s.n"][i] == k + 1
    assert r["s.n"][-1] == 6


def test_continuous_trigger_edge_is_located():
    """A continuous trigger cos(πt) falls through zero at t = k + 0.5; a falling-edge
    sample of the time (Clock) reads the located edge times, 0.5, 1.5, ..., to 1e-9 s."""
    d = Diagram("clock_sampler")
    d.add("clock", blocks.Clock())
    d.add("trig", blocks.Sine(frequency=math.pi, phase=math.pi / 2))
    sub = Subsystem("s", trigger="falling")
    sub.add("g", blocks.Gain(1.0))
    sub.add_input("u", "g")
    sub.add_output("y", "g")
    d.add("s", sub)
    d.connect("clock", "s.u")
    d.connect("trig", "s.trigger")
    r = simulate(d, t_final=4.0, solver="rk45")
    events = r.events.of("s")
    np.testing.assert_allclose(events.time, [0.5, 2.5], rtol=0, atol=1e-9)
    assert r["s.y"][-1] == events.time[-1]


# ---- resettable -------------------------------------------------------------------------

@pytest.mark.parametrize("kind", ["rising", "level"])
@pytest.mark.parametrize("solver, options", [("rk45", {}), ("rk4", {"dt": 0.25})])
def test_resettable_integrator(kind, solver, options):
    """rising: the Integrator restarts from 0 at each rising edge (t = 1, 3, ...); level:
    it stays at 0 while the reset is high ([1, 2), [3, 4), ...)."""
    r = simulate(resettable_integrator(kind), t_final=6.0, solver=solver, **options)
    expected = resettable_expected(r.t, r.left_rows, kind)
    np.testing.assert_allclose(r["acc.y"], expected, rtol=0, atol=1e-12)
    events = r.events.of("acc")
    assert list(events.time) == ([1.0, 3.0, 5.0] if kind == "rising"
                                 else [1.0, 2.0, 3.0, 4.0, 5.0, 6.0][:len(events)])


# ---- action subsystems: If, SwitchCase, Merge -------------------------------------------

@pytest.mark.parametrize("solver, options", [("rk45", {}), ("radau", {}),
                                             ("rk4", {"dt": 0.1})])
def test_absolute_value_from_if_actions_and_merge(solver, options):
    """|sin t| from If (u1 >= 0), Gain 1 and Gain −1 action subsystems and a Merge: equal
    to abs(u) on every row but the left side of a switch (the branch before it), and the
    switches located at the sine's zeros kπ."""
    r = simulate(absolute_value(), t_final=10.0, solver=solver, **options)
    right = ~r.left_rows
    assert np.array_equal(r["m.out"][right], np.abs(r["u.out"][right]))
    events = r.events.of("if")
    np.testing.assert_allclose(events.time, math.pi * np.arange(1, 4), rtol=0, atol=1e-9)
    for name in ("pos", "neg"):   # each action subsystem switched at each zero
        np.testing.assert_allclose(r.events.of(name).time, events.time, rtol=0, atol=1e-9)


@pytest.mark.parametrize("staircase", ["continuous", "discrete"])
def test_switch_case_selects_the_case_of_the_input_rounded_toward_zero(staircase):
    """SwitchCase of u = t − 1.5 (sampled every 0.5 s for 'discrete'): the merged case
    number equals the case of trunc(u) (not floor: u in (−1, 0) is case 0) on every row
    but a switch's left side."""
    r = simulate(switch_case(staircase), t_final=5.0, solver="rk45")
    u = r["zoh.out" if staircase == "discrete" else "ramp.out"]
    right = ~r.left_rows
    assert np.array_equal(r["m.out"][right], switch_case_expected(u[right]))
    assert set(switch_case_expected(u)) == {1.0, 2.0, 3.0, 4.0}   # every case was seen
    if staircase == "continuous":   # case changes at u = −1, 1, 2, 3, 4: t = 0.5, 2.5, ...
        np.testing.assert_allclose(np.unique(r.events.of("sw").time), [0.5, 2.5, 3.5, 4.5],
                                   rtol=0, atol=1e-9)


def test_switch_case_values_and_refusals():
    sw = blocks.SwitchCase(cases=CASES, show_default=False)
    assert sw.output_names() == ["case1", "case2", "case3"]
    with pytest.raises(ParameterError, match="lists 1 in case 1 and case 2"):
        blocks.SwitchCase(cases=[1, [1, 2]])
    with pytest.raises(ParameterError, match="integer or a list of integers"):
        blocks.SwitchCase(cases=[1.5])


def test_if_outputs_and_condition_errors():
    block = blocks.If(conditions=["u1 > 0", "u2 < -1"], inputs=2)
    assert block.output_names() == ["if1", "if2", "else"]
    assert blocks.If(conditions=["u1 > 0"], show_else=False).output_names() == ["if1"]
    assert block.modes(0.0, (-1.0, -2.0), None, None, -1.0) == 1.0
    assert block.modes(0.0, (1.0, -2.0), None, None, -1.0) == 0.0   # the first that holds
    assert block.modes(0.0, (-1.0, 0.0), None, None, -1.0) == 2.0   # else
    with pytest.raises(ParameterError, match=r"entry 2 'u3 < -1' reads u3, but the block has "
                                             r"inputs in1\.\.in2"):
        blocks.If(conditions=["u1 > 0", "u3 < -1"], inputs=2)


# ---- nesting, events, the rest --------------------------------------------------------

def test_enabled_inside_triggered_runs_only_when_both_allow():
    """A counter in an enabled subsystem inside a triggered one (edges at k + 0.25, k =
    0..5): it counts an edge only while the enable (high on [0, 2) and [4, 6)) is on,
    so the edges at 0.25, 1.25, 4.25 and 5.25."""
    d = nested_counter()
    r = simulate(d, t_final=6.0, solver="rk45")
    counted = [r["outer.n"][right_rows(r, k + 0.25)] for k in range(6)]
    assert counted == [1.0, 2.0, 2.0, 2.0, 3.0, 4.0]


def test_events_name_the_subsystem_and_what_happened():
    """result.events: the subsystem's path, its control input's crossing (0 for its
    first control port) and the direction (+1 enable, −1 disable)."""
    r = simulate(enabled_integrator("pulse"), t_final=3.0, solver="rk45")
    rows = [row for row in r.events if row[1] == "hold"]
    assert rows == [(1.0, "hold", 0, -1), (2.0, "hold", 0, 1), (3.0, "hold", 0, -1)]


def test_discrete_block_inside_enabled_runs_at_its_hits_while_enabled():
    """A counter at 0.25 s (UnitDelay + 1) in a subsystem enabled on [0, 1), [2, 3), ...:
    it counts the hits 0, 0.25, 0.5, 0.75 of each on-interval, 4 per interval, and holds
    while off (Simulink: the contents run at their sample hits while enabled)."""
    d = discrete_counter_enabled()
    r = simulate(d, t_final=5.5, solver="rk45")
    assert r.interpolate("c.n", [1.5])[0] == 4.0      # 4 hits in [0, 1)
    assert r.interpolate("c.n", [3.5])[0] == 8.0
    assert r["c.n"][-1] == 12.0                        # and 4 in [4, 5); none from 5 on


def test_mode_block_inside_enabled_decides_only_while_running():
    """A Saturation (limits ±0.5) of a ramp inside an enabled subsystem (on [0, 1), [2, 3)):
    its output follows min(t, 0.5) while on and holds while off, its limit switch at
    t = 0.5 located as any zero crossing."""
    d = Diagram("sat_enabled")
    d.add("en", blocks.PulseGenerator(period=2.0, pulse_width=50.0))
    d.add("clock", blocks.Clock())
    sub = Subsystem("s", enable=True)
    sub.add("sat", blocks.Saturation(upper=0.5, lower=-0.5))
    sub.add_input("u", "sat")
    sub.add_output("y", "sat")
    d.add("s", sub)
    d.connect("en", "s.enable")
    d.connect("clock", "s.u")
    r = simulate(d, t_final=2.5, solver="rk45")
    right = ~r.left_rows
    on = (r.t < 1.0) & right
    np.testing.assert_allclose(r["s.y"][on], np.minimum(r.t[on], 0.5), rtol=0, atol=1e-12)
    assert np.all(r["s.y"][(r.t > 1.0) & right] == 0.5)
    np.testing.assert_allclose(r.events.of("s/sat").time[:1], [0.5], atol=1e-9)


def test_goto_from_inside_an_enabled_subsystem():
    """A Goto inside an enabled subsystem sends its (held) signal to a From outside."""
    d = enabled_integrator("pulse")
    inner = d.blocks["hold"]
    inner.add("goto", blocks.Goto(tag="acc", visibility="global"))
    inner.connect("int", "goto")
    d.add("from", blocks.From(tag="acc"))
    d.add("gain", blocks.Gain(2.0))
    d.connect("from", "gain")
    r = simulate(d, t_final=4.0, solver="rk45")
    np.testing.assert_allclose(r["gain.out"], 2.0 * r["hold.y"], rtol=0, atol=0)


def test_restart_from_final_state_continues_the_context():
    """A run continued from result.final_state equals one run over the whole span: the
    flags live in the run's discrete state."""
    d = enabled_integrator("pulse", "reset")
    whole = simulate(d, t_final=5.0, solver="rk4", dt=0.25)
    first = simulate(d, t_final=2.5, solver="rk4", dt=0.25)
    rest = simulate(d, t_final=5.0, solver="rk4", dt=0.25, initial_state=first.final_state)
    later = whole.t > 2.5
    np.testing.assert_array_equal(rest["hold.y"][rest.t > 2.5], whole["hold.y"][later])
    assert abs(rest["hold.y"][-1] - 1.0) <= 1e-12   # the last on-interval [4, 5), reset at 4


# ---- refusals ------------------------------------------------------------------------

def _file(tmp_path, text):
    path = tmp_path / "d.yaml"
    path.write_text(text)
    return path


def test_refuses_a_continuous_state_inside_a_triggered_subsystem(tmp_path):
    path = _file(tmp_path, """\
blocks:
  p: {type: PulseGenerator}
  s:
    type: Subsystem
    trigger: rising
    blocks:
      int: {type: Integrator}
      c: {type: Constant}
    connections:
      - c -> int
connections:
  - p -> s.trigger
""")
    with pytest.raises(DiagramError) as info:
        load(path).compile()
    message = str(info.value)
    assert "\n" not in message
    assert message.startswith(f"{path}:7: block 's/int' (Integrator) has a continuous state "
                              f"inside triggered subsystem 's'")


def test_refuses_a_merge_fed_by_an_always_on_block(tmp_path):
    path = _file(tmp_path, """\
blocks:
  c: {type: Constant}
  g: {type: Gain}
  m: {type: Merge, inputs: 1}
connections:
  - c -> g
  - g -> m.in1
""")
    with pytest.raises(DiagramError) as info:
        load(path).compile()
    assert str(info.value) == (f"{path}:4: Merge 'm': input 'in1' is driven by 'g.out' (Gain), "
                               f"which always runs: a Merge takes the outputs of enabled, "
                               f"triggered or action subsystems")


def test_refuses_a_merge_fed_by_an_output_that_resets(tmp_path):
    d = enabled_integrator("pulse", outputs="reset")
    d.add("m", blocks.Merge(inputs=1))
    d.connect("hold.y", "m.in1")
    with pytest.raises(DiagramError, match="input 'in1' is an output of 'hold' that resets "
                                           "when disabled"):
        d.compile()


def test_refuses_an_if_condition_naming_a_missing_input(tmp_path):
    path = _file(tmp_path, """\
blocks:
  u: {type: Sine}
  if: {type: If, conditions: ["u1 > 0", "u2 > 1"]}
connections:
  - u -> if.in1
""")
    with pytest.raises(DiagramFileError) as info:
        load(path)
    message = str(info.value)
    assert "\n" not in message and message.startswith(f"{path}:3: block 'if': ")
    assert "entry 2 'u2 > 1' reads u2, but the block has inputs in1..in1" in message


def test_refuses_an_enable_that_is_not_connected(tmp_path):
    path = _file(tmp_path, """\
blocks:
  s:
    type: Subsystem
    enable: true
    blocks:
      c: {type: Constant}
    outputs: {y: c}
""")
    with pytest.raises(DiagramError) as info:
        load(path).compile()
    assert str(info.value) == (f"{path}:2: subsystem 's' has enable: true but its input "
                               f"'enable' is not connected; connect the signal that controls "
                               f"it to 's.enable'")


def test_refuses_bad_settings_with_the_line(tmp_path):
    path = _file(tmp_path, """\
blocks:
  s:
    type: Subsystem
    enable: true
    trigger: up
""")
    with pytest.raises(DiagramFileError) as info:
        load(path)
    assert str(info.value) == (f"{path}:5: subsystem 's': trigger must be one of rising, "
                               f"falling, either, got 'up'")
    with pytest.raises(DiagramError, match="an action subsystem cannot also have an enable"):
        Subsystem("a", action=True, enable=True)
    with pytest.raises(DiagramError, match="outputs_when_disabled: y: reset applies to an "
                                           "enabled or an action subsystem"):
        Subsystem("t", trigger="rising", outputs_when_disabled={"y": "reset"})
    bad = Diagram("bad")
    sub = bad.add("s", Subsystem("s", enable=True, initial_outputs={"z": 1.0}))
    sub.add("c", blocks.Constant(1.0))
    sub.add_output("y", "c")
    bad.add("e", blocks.Constant(1.0))
    bad.connect("e", "s.enable")
    with pytest.raises(DiagramError, match="initial_outputs names 'z', which is not one of "
                                           "its outputs. Valid names: 'y'"):
        bad.compile()


def test_refuses_an_action_port_not_driven_by_if_or_switch_case():
    d = Diagram("bad_action")
    d.add("c", blocks.Constant(1.0))
    s = d.add("a", Subsystem("a", action=True))
    s.add("k", blocks.Constant(2.0))
    s.add_output("y", "k")
    d.connect("c", "a.action")
    with pytest.raises(DiagramError, match="its input 'action' is driven by 'c.out' "
                                           r"\(Constant\), not by an If or a SwitchCase output"):
        d.compile()


# ---- linearize ------------------------------------------------------------------------

def _lag_in_enabled(phase_delay):
    """x' = 2(u − x) in a subsystem enabled by a pulse high on [phase_delay, +1)."""
    d = Diagram("lag_enabled")
    d.add("u", blocks.Constant(0.0))
    d.add("en", blocks.PulseGenerator(period=2.0, pulse_width=50.0, phase_delay=phase_delay))
    s = Subsystem("s", enable=True)
    s.add("err", blocks.Sum("+-"))
    s.add("g", blocks.Gain(2.0))
    s.add("x", blocks.Integrator(0.0))
    s.connect("err", "g")
    s.connect("g", "x")
    s.connect("x", "err.in2")
    s.add_input("u", "err.in1")
    s.add_output("y", "x")
    d.add("s", s)
    d.connect("u", "s.u")
    d.connect("en", "s.enable")
    return d


def test_linearize_takes_the_contents_in_their_state_at_the_point_and_says_so():
    """Enabled at the point: the lag's own model, A = −2, B = 2, C = 1 (x' = 2(u − x));
    disabled (the pulse starts at 1 s): the state frozen and the output held, A = B = C
    = 0; the report says which and why."""
    from blocksim import linearize
    on = linearize(_lag_in_enabled(0.0), ["u.out"], ["s.y"])
    assert (on.A[0, 0], on.B[0, 0], on.C[0, 0]) == (-2.0, 2.0, 1.0)
    assert "enabled subsystem 's' on at the operating point" in on.report["s/x"]
    off = linearize(_lag_in_enabled(1.0), ["u.out"], ["s.y"])
    assert not off.A.any() and not off.B.any() and not off.C.any()
    assert off.report["s/x"] == "held (enabled subsystem 's' is off at the operating point)"
    assert off.report["s"].startswith("the control of enabled subsystem 's', off")
    later = linearize(_lag_in_enabled(1.0), ["u.out"], ["s.y"], at=1.5)   # on by then
    assert later.A[0, 0] == -2.0


def test_a_study_of_the_conditional_diagram():
    """diagrams/conditional.yaml swept over the pulse period (synchronous scheduler): the
    triggered counter counts the rising edges in (0, 10 s] (period 2: 2, 4, ..., 10 → 5;
    period 4: 4, 8 → 2) and the enabled integrator the time the pulse is high (5 s; 2 s
    of each 4 from 0, 4 and 8 → 6 s)."""
    import blocksim
    study = blocksim.sweep("diagrams/conditional.yaml", grid={"period": [2.0, 4.0]},
                           metrics={"edges": "final(sample.n)", "on": "final(hold.y)"},
                           scheduler="synchronous", progress=False)
    assert list(study.table["status"]) == ["ok", "ok"]
    assert list(study.table["edges"]) == [5.0, 2.0]
    np.testing.assert_allclose(study.table["on"], [5.0, 6.0], rtol=0, atol=1e-12)


def test_discrete_trigger_edge_is_seen_at_its_sample_hit():
    """A trigger sampled every 0.25 s (a zero-order hold of sin t) rises at the hits where
    it goes from 0 to > 0 (t = 0.25: sin 0 = 0 < sin 0.25) and from < 0 to > 0 (t = 6.5:
    sin 6.25 < 0 < sin 6.5), Simulink's rising edge. A triggered sample of the time
    (Clock) reads exactly those hit times."""
    d = Diagram("discrete_trigger")
    d.add("clock", blocks.Clock())
    d.add("sin", blocks.Sine())
    d.add("zoh", blocks.ZeroOrderHold(sample_time=0.25))
    d.connect("sin", "zoh")
    sub = Subsystem("s", trigger="rising")
    sub.add("g", blocks.Gain(1.0))
    sub.add_input("u", "g")
    sub.add_output("y", "g")
    d.add("s", sub)
    d.connect("clock", "s.u")
    d.connect("zoh", "s.trigger")
    r = simulate(d, t_final=8.0, solver="rk45")
    assert list(r.events.of("s").time) == [0.25, 6.5]
    between = (r.t > 0.25) & (r.t < 6.5)
    assert r["s.y"][-1] == 6.5 and np.all(r["s.y"][between] == 0.25)
    assert np.all(r["s.y"][r.t < 0.25] == 0.0)
