"""Conditional subsystems in the accelerated mode (issue 23): every case of
test_conditional.py gives the normal mode's numbers, which those tests check against the
analytic answers — to 1e-12 on fixed steps, and with the same steps and switch times on
variable steps (the guards are in the compiled passes: blocksim/accelerated/source.py
writes them through the normal mode's writer). A representative subset runs in the fast
tier; the cross-solver matrix is slow (each model compiles with numba once per cache)."""

from __future__ import annotations

import numpy as np
import pytest

import blocks
from blocksim import Diagram
from mode_check import assert_same, both

from conditional_diagrams import (absolute_value, discrete_counter_enabled, enabled_integrator,
                                  nested_counter, resettable_integrator, sample_and_hold,
                                  switch_case)


def check(diagram, **options):
    """Normal and accelerated runs agree: times, signals and states to 1e-12, and the
    event tables (times, subsystems, directions) exactly."""
    normal, accelerated = both(diagram, **options)
    assert accelerated.stats["mode"] == "accelerated"
    if options.get("solver") == "radau":
        assert_radau_alike(normal, accelerated, options)
        return normal, accelerated
    assert_same(normal, accelerated, rtol=1e-12, counts=True)
    assert list(accelerated.events) == list(normal.events)
    return normal, accelerated


def assert_radau_alike(normal, accelerated, options):
    """Native radau (blocksim/accelerated/native_radau.py) against scipy's: its sums are
    loops, not BLAS, so its error estimates agree with scipy's to rounding; where an
    estimate is itself rounding (~1e-14: a state reset to a constant, whose steps are
    exact), scipy's exact 0 against a native 3e-14 takes MAX_FACTOR once and the
    predictive controller the other time, and the step sequences part. So, as issue 25
    §1 asks of the native solvers: steps within ±5 %, the same events (subsystem,
    direction) at the same times, and the traces midway between events within a few
    of the solver's tolerances (two runs, each with its own local error control)."""
    assert abs(accelerated.stats["steps"] - normal.stats["steps"]) <= 0.05 * normal.stats["steps"]
    assert [e[1:] for e in accelerated.events] == [e[1:] for e in normal.events]
    np.testing.assert_allclose([e[0] for e in accelerated.events],
                               [e[0] for e in normal.events], rtol=0, atol=1e-9)
    # the traces midway between events (where both are smooth: interpolation holds)
    cuts = np.unique(np.concatenate([[normal.t[0]], [e[0] for e in normal.events],
                                     [normal.t[-1]]]))
    probes = 0.5 * (cuts[:-1] + cuts[1:])
    rtol, atol = options.get("rtol", 1e-3), options.get("atol", 1e-6)
    for name in normal.names:
        scale = np.max(np.abs(normal[name]))
        np.testing.assert_allclose(np.interp(probes, accelerated.t, accelerated[name]),
                                   np.interp(probes, normal.t, normal[name]), rtol=0,
                                   atol=10 * (rtol * scale + atol), err_msg=name)


def sampled_count():
    """The triggered counter's output integrated outside (a continuous state): a fixed
    step then takes native segments between the edges, with the per-step updates guarded."""
    d = sample_and_hold("rising")
    d.add("int", blocks.Integrator(0.0))
    d.connect("s.n", "int")
    return d


FAST = {   # one model per kind of guard; the rest compiles in the slow tier
    "enabled, located switches, states reset (rk45)": (
        lambda: enabled_integrator("sine", "reset"), dict(solver="rk45", t_final=10.0)),
    "If, actions and Merge (rk45)": (absolute_value, dict(solver="rk45", t_final=10.0)),
}


@pytest.mark.parametrize("name", FAST)
def test_accelerated_equals_normal(name):
    make, options = FAST[name]
    normal, accelerated = check(make(), **options)
    assert len(normal.events) > 0


def test_grid_rows_of_a_conditional_subsystem_in_native_steps():
    """Rows on an output grid inside native rk45 steps (step_end.py's grid_row): the
    logged outputs of an enabled subsystem are the major pass's to hold, so grid_row
    is the major pass there (a diagram without guards gets the cone of its logged
    signals alone); either way the rows are the normal mode's."""
    from blocksim.accelerated.source import Program
    from blocksim.accelerated.step_end import generate_grid_row
    model = enabled_integrator("sine", "reset").compile()
    assert "major(" in generate_grid_row(Program(model), model.signals)
    plain = blocks.Integrator(0.0)
    d = Diagram("plain")
    d.add("u", blocks.Sine())
    d.add("int", plain)
    d.connect("u", "int")
    flat = d.compile()
    assert "major(" not in generate_grid_row(Program(flat), flat.signals)
    _, accelerated = check(model, solver="rk45", t_final=10.0, output_step=0.1)
    assert accelerated.stats["native_steps"] > 0 and len(accelerated.t) >= 101


def test_triggered_with_native_segments_between_edges():
    """A fixed-step run with a state outside takes most steps natively (the per-step
    updates guarded), and the counter's integral is the analytic ∫ n dt = 1·1 + 2·1 +
    3·0.75 = 5.25."""
    _, accelerated = check(sampled_count(), solver="rk4", dt=0.05, t_final=3.0)
    assert accelerated.stats["native_steps"] > 30
    assert abs(accelerated["int.out"][-1] - 5.25) <= 1e-12


SOLVERS = {"rk4": {"dt": 0.25}, "rk45": {}, "radau": {}, "bdf": {}}


@pytest.mark.slow
@pytest.mark.parametrize("solver", SOLVERS)
@pytest.mark.parametrize("enable", ["pulse", "sine"])
@pytest.mark.parametrize("states, outputs", [("held", "held"), ("reset", "held"),
                                             ("held", "reset")])
def test_enabled_matrix(solver, enable, states, outputs):
    check(enabled_integrator(enable, states, outputs), solver=solver, t_final=10.0,
          **SOLVERS[solver])


@pytest.mark.slow
@pytest.mark.parametrize("solver", SOLVERS)
def test_triggered_resettable_and_action_matrix(solver):
    options = dict(solver=solver, **SOLVERS[solver])
    if solver == "rk4":
        options["dt"] = 0.05
    for edge in ("rising", "falling", "either"):
        check(sample_and_hold(edge), t_final=3.0, **options)
    check(sampled_count(), t_final=3.0, **options)
    for kind in ("rising", "level"):
        check(resettable_integrator(kind), t_final=6.0, **options)
    check(absolute_value(), t_final=10.0, **options)
    for staircase in ("continuous", "discrete"):
        check(switch_case(staircase), t_final=5.0, **options)
    check(nested_counter(), t_final=6.0, **options)
    check(discrete_counter_enabled(), t_final=5.5, **options)


def test_the_guards_are_in_the_compiled_source():
    """The accelerated passes read the context's flag from D (what the normal mode's do):
    the Integrator's derivative is computed only while its subsystem runs."""
    from blocksim.accelerated.source import Program, generate_minor
    model = enabled_integrator("pulse").compile()
    source = generate_minor(Program(model))
    flag = model.block("hold").d_start
    assert f"if D[{flag}] > 0.5:" in source and "dx[0] = 0.0" in source
