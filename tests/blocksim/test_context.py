"""A compiled Model is frozen; each run has its own Context (issue 12, item 1).

The reference for every concurrent run is the same run made sequentially on the same
Model (an independent evaluation of the same arithmetic): bit-identical, since a run's
result depends only on its own state. The frozen-Model checks compare a deep snapshot
of the Model's attributes before and after a run, a trim and a linearize."""

import math
import os
import warnings
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

import blocks
from blocksim import Block, Diagram, Number, Param, Result, linearize, load, simulate
from blocksim.run.trim import steady_state
from engine_helpers import solved_loop, thermostat

DIAGRAMS = os.path.join(os.path.dirname(__file__), "..", "..", "diagrams")


def sampled_p():
    """Discrete states and held outputs: a ZOH P controller on a first-order plant."""
    return load(os.path.join(DIAGRAMS, "sampled_p.yaml")).compile()


def thermostat_model():
    """Modes: the Relay thermostat (engine_helpers)."""
    return thermostat().compile()


def solved_loop_model():
    """A solved algebraic loop (warm-started): x = e^(−t/2)."""
    return solved_loop().compile(algebraic_loops="solve")


def nonlinear_loop():
    """A solved nonlinear loop, whose solution's last bits depend on the warm start:
    x' = y, y = −x − y³ (Fcn u**3)."""
    d = Diagram("cubic")
    d.add("x", blocks.Integrator(1.0))
    d.add("sum", blocks.Sum("--"))
    d.add("cube", blocks.Fcn("u**3"))
    d.connect("x", "sum.in1")
    d.connect("sum", "cube")
    d.connect("cube", "sum.in2")
    d.connect("sum", "x")
    return d.compile(algebraic_loops="solve")


# (model, run options of member k): each member runs to its own final time
CASES = {
    "sampled_p": (sampled_p, lambda k: dict(t_final=2.0 + 0.25 * k)),
    "thermostat": (thermostat_model, lambda k: dict(t_final=12.0 + k, solver="rk45", rtol=1e-8)),
    "solved_loop": (solved_loop_model, lambda k: dict(t_final=1.0 + 0.1 * k, solver="rk45",
                                                rtol=1e-9, atol=1e-12)),
    "nonlinear_loop": (nonlinear_loop, lambda k: dict(t_final=1.0 + 0.1 * k, solver="rk45",
                                                      rtol=1e-9, atol=1e-12)),
}


def _same(a, b):
    """Two results bit-identical: times, signals, states and the final state."""
    np.testing.assert_array_equal(a.t, b.t)
    np.testing.assert_array_equal(a.values, b.values)
    np.testing.assert_array_equal(a.states, b.states)
    fa, fb = a.final_state, b.final_state
    assert fa.t == fb.t
    np.testing.assert_array_equal(fa.x, fb.x)
    np.testing.assert_array_equal(fa.d, fb.d)
    np.testing.assert_array_equal(fa.modes, fb.modes)


@pytest.mark.parametrize("case", sorted(CASES))
def test_one_model_from_8_threads_equals_sequential_runs(case):
    make, options = CASES[case]
    model = make()
    members = [options(k) for k in range(8)]
    sequential = [simulate(model, **opts) for opts in members]
    with ThreadPoolExecutor(max_workers=8) as pool:
        concurrent = list(pool.map(lambda opts: simulate(model, **opts), members))
    for seq, par in zip(sequential, concurrent):
        _same(seq, par)
    # and the sequential runs are right (so "identical" is not "identically wrong")
    if case == "solved_loop":
        r = sequential[0]
        assert abs(r["x.out"][-1] - math.exp(-0.5)) < 1e-7   # x(1) = e^(−1/2)


def _snapshot(obj, seen=None):
    """A comparable deep copy of an object graph: arrays by value, containers and
    objects' attributes recursively, functions and classes by identity."""
    seen = set() if seen is None else seen
    if obj is None or isinstance(obj, (bool, int, float, complex, str, bytes)):
        return obj
    if isinstance(obj, np.ndarray):
        return ("array", obj.dtype.str, obj.shape, obj.tobytes())
    if isinstance(obj, np.generic):
        return ("scalar", obj.dtype.str, obj.tobytes())
    if callable(obj) and not hasattr(obj, "__dict__") or isinstance(obj, type):
        return ("id", id(obj))
    if id(obj) in seen:
        return ("seen", id(obj))
    seen.add(id(obj))
    if isinstance(obj, (list, tuple)):
        return (type(obj).__name__, [_snapshot(v, seen) for v in obj])
    if isinstance(obj, (set, frozenset)):
        return ("set", sorted(repr(v) for v in obj))
    if isinstance(obj, dict):
        return ("dict", [(repr(k), _snapshot(v, seen)) for k, v in obj.items()])
    if hasattr(obj, "__dict__"):
        return (type(obj).__name__, id(obj),
                [(k, _snapshot(v, seen)) for k, v in sorted(vars(obj).items())])
    return ("id", id(obj))


def test_a_run_a_trim_and_a_linearize_leave_the_model_as_it_was():
    # the Model's whole object graph (its blocks, generated code, loop solvers, initial
    # values) compares equal before and after: nothing a run does writes to it
    for make, options in CASES.values():
        model = make()
        before = _snapshot(model)
        first = simulate(model, **options(0))
        simulate(model, **options(1), initial_state=first.final_state)
        assert _snapshot(model) == before, model.name
    model = solved_loop_model()
    before = _snapshot(model)
    x = steady_state(model, t=0.0)
    assert abs(x[0]) < 1e-9                   # x' = −x/2 = 0 at x = 0
    lin = linearize(model, ["x.out"], ["x.out"])
    np.testing.assert_allclose(lin.A, [[-0.5]], atol=1e-9)   # x' = −x/2
    assert _snapshot(model) == before
    model = sampled_p()
    before = _snapshot(model)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")       # the ZOH is held (a warning says so)
        linearize(model, ["ref.out"], ["y.out"], at=0.6)
    steady_state(model, t=0.0)
    assert _snapshot(model) == before


def test_restart_is_a_copy_of_the_run_context():
    # the final state carries the run's loop guesses (a warm start); continuing from it
    # follows the uninterrupted run to rounding (its rk4 grid restarts at 0.5 s, so the
    # step ends differ in the last bits: test_continuation's tolerance)
    model = solved_loop_model()
    first = simulate(model, t_final=0.5, solver="rk4", dt=0.05)
    assert set(first.final_state.loop_guesses) == {0}
    rest = simulate(model, t_final=1.0, solver="rk4", dt=0.05, initial_state=first.final_state)
    whole = simulate(model, t_final=1.0, solver="rk4", dt=0.05)
    assert abs(rest["x.out"][-1] - whole["x.out"][-1]) < 1e-13
    assert abs(whole["x.out"][-1] - math.exp(-0.5)) < 1e-6    # rk4 error at dt = 0.05


def test_a_saved_final_state_keeps_the_loop_guesses(tmp_path):
    # continuing from the loaded file is continuing from the run's own final state, to the
    # bit: the warm starts travel in the file
    model = solved_loop_model()
    first = simulate(model, t_final=0.5, solver="rk4", dt=0.05)
    first.save(tmp_path / "first.npz")
    loaded = Result.load(tmp_path / "first.npz").final_state
    np.testing.assert_array_equal(loaded.loop_guesses[0], first.final_state.loop_guesses[0])
    again = simulate(model, t_final=1.0, solver="rk4", dt=0.05, initial_state=loaded)
    rest = simulate(model, t_final=1.0, solver="rk4", dt=0.05, initial_state=first.final_state)
    np.testing.assert_array_equal(again.values, rest.values)


def test_a_context_made_from_a_state_owns_copies():
    # writing a context's discrete states, held outputs or modes leaves the SimState
    # it was made from (and so a second restart from it) as it was
    model = sampled_p()
    state = simulate(model, t_final=1.0).final_state
    d, held = state.d.copy(), [None if v is None else np.copy(v) for v in state.held]
    ctx = model.new_context(state)
    ctx.discrete += 1.0
    for v in ctx.held_values:
        if v is not None:
            v += 1.0
    np.testing.assert_array_equal(state.d, d)
    for a, b in zip(state.held, held):
        assert (a is None and b is None) or np.array_equal(a, b)
    assert any(v is not None for v in held)


class _Warns(Block):
    """A source of 0 that warns, naming its member, at every output."""

    member = Param(Number(), 0, "member number")

    def setup(self):
        self.add_output("out", shape=(), feedthrough=False)

    def outputs(self, t, u, x, d):
        warnings.warn(f"member {int(self.member)}", UserWarning)
        return 0.0


def test_concurrent_runs_keep_their_warnings_and_leave_the_hooks_as_they_were():
    # each run's summary names only its own member's warning (a collector shared between
    # threads would mix them), and the process's warning hooks are as they were after
    def member(k):
        d = Diagram(f"m{k}")
        d.add("w", _Warns(member=k))
        d.add("y", blocks.Integrator(0.0))
        d.connect("w", "y")
        return simulate(d.compile(), t_final=0.5, solver="rk4", dt=0.01)

    hooks = (warnings.showwarning, list(warnings.filters))
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        inner = (warnings.showwarning, list(warnings.filters))
        with ThreadPoolExecutor(max_workers=8) as pool:
            list(pool.map(member, range(8)))
        assert (warnings.showwarning, list(warnings.filters)) == inner
    assert (warnings.showwarning, list(warnings.filters)) == hooks
    summaries = sorted(str(w.message) for w in caught if "during the run of" in str(w.message))
    assert len(summaries) == 8
    for k, text in enumerate(summaries):
        assert text.startswith(f"during the run of 'm{k}' ")
        assert text.endswith(f"UserWarning: member {k}")


def test_the_flagship_model_is_left_as_it_was_by_a_run():
    # the arm's dynamics, shared by its load force and its derivatives, are a cache entry
    # of each evaluation (Block.add_cache), no longer a memo kept on the block
    model = load(os.path.join(DIAGRAMS, "hat.yaml")).compile()
    before = _snapshot(model)
    simulate(model, t_final=0.2)
    assert _snapshot(model) == before
