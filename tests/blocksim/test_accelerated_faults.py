"""A run that fails fails alike in both modes: the same block, the same time, the same
partial rows and the same message (issue 27 item 3; DESIGN.md: "Both modes fail alike").

The fault matrix, 3 × 2 × 3 × 2 = 36 cases:

* the fault: a division by zero (`1 / int(1 - (u > a))`, a kernel numba compiles; by
  the whole number 0, so that the normal mode raises too: numpy's float scalars would
  give inf, and the normal mode reports a non-finite value no better than the
  accelerated one), an index out of range
  (`[1.0, 2.0][2 * (u > a)]`, a computed index: the evaluator runs it, called back from
  the compiled code) and an overflow (`10 ** (400 * (u > a))`: the normal mode's Python
  raises OverflowError, the compiled pow gives inf);
* where its value goes: into a state (an Integrator: the minor passes meet it first,
  in a stage) or into a Scope (only the major passes and the recorded rows meet it);
* the solver: rk4 (the accelerated mode's native segment), rk45 and radau (scipy's,
  over the compiled passes; radau's Jacobian through the compiled columns);
* the recording: every step, or an output grid (`output_step`: the segment's Hermite
  rows, or the variable-step dense rows).

Each fault starts where the Clock's u passes a = 0.25 s. One diagram holds all six
Fcn blocks (a fault and a destination each), and a case sets one block's threshold to
0.25 and the others' beyond the run: models that differ only in parameter values share
their compiled code, so the 36 cases compile once.

Independent expectations: the failing block is the one whose threshold is 0.25; the
time is past 0.25 s and no later than the first major step after it (rk4: dt = 0.05 s;
the variable-step solvers: their max step, (t_final − t_start)/50 = 0.02 s); the partial
result ends within a step (and a grid interval) before 0.25 s, at the last step before
the failing one; and the normal mode is the reference for the rest.
"""

import itertools
import warnings

import numpy as np
import pytest

from blocks import Clock, Fcn, Integrator, Scope
from blocks._util import discrete_state
from blocksim import Block, Diagram, SimulationError, simulate
from blocksim.cli import main
from blocksim.files.dumper import dump
from blocksim.run.result import Result

from mode_check import assert_same

FAULTS = {"division": "1 / int(1 - (u > a))", "index": "[1.0, 2.0][2 * (u > a)]",
          "overflow": "10 ** (400 * (u > a))"}
DESTINATIONS = ("state", "scope")
SOLVERS = {"rk4": 0.05, "rk45": 0.02, "radau": 0.02}   # -> the largest step (s)
RECORDINGS = ("every step", "grid")
ONSET = 0.25    # s: u = t passes each threshold a here
NEVER = 1e9     # a threshold beyond the run
GRID = 0.01     # s, the output grid's step

CASES = list(itertools.product(FAULTS, DESTINATIONS, SOLVERS, RECORDINGS))
# fast tier: each fault into each destination once, the solvers and recordings cycled
FAST = [("division", "state", "rk4", "every step"), ("division", "scope", "rk45", "grid"),
        ("index", "state", "radau", "grid"), ("index", "scope", "rk4", "grid"),
        ("overflow", "state", "rk45", "every step"), ("overflow", "scope", "radau", "every step")]


def faulty(fault, destination):
    """Clock → six Fcn blocks, the one named f'{fault}_{destination}' faulting at ONSET."""
    d = Diagram("faults")
    d.add("clock", Clock())
    for f, text in FAULTS.items():
        for where in DESTINATIONS:
            name = f"{f}_{where}"
            a = ONSET if (f, where) == (fault, destination) else NEVER
            d.add(name, Fcn(expression=text, parameters={"a": a}))
            d.connect("clock.out", f"{name}.in")
            sink = f"x_{f}" if where == "state" else f"scope_{f}"
            d.add(sink, Integrator() if where == "state" else Scope())
            d.connect(f"{name}.out", f"{sink}.in")
    return d


def options(solver, recording):
    o = {"t_final": 1.0, "solver": solver}
    if solver == "rk4":
        o["dt"] = SOLVERS["rk4"]
    if recording == "grid":
        o["output_step"] = GRID
    return o


def failure(diagram, mode, **o):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")   # the fallback's warning, numpy's overflow
        with pytest.raises(SimulationError) as info:
            simulate(diagram, mode=mode, **o)
    return info.value


def check_case(fault, destination, solver, recording):
    d = faulty(fault, destination)
    o = options(solver, recording)
    normal, accelerated = failure(d, "normal", **o), failure(d, "accelerated", **o)
    block = f"{fault}_{destination}"
    assert normal.block == block
    assert accelerated.block == block
    assert ONSET < normal.time <= ONSET + SOLVERS[solver] + 1e-12
    assert accelerated.time == normal.time
    assert str(accelerated) == str(normal)
    n, a = normal.result, accelerated.result
    assert a.meta["partial"] and n.meta["partial"]
    assert a.stats["mode"] == "accelerated"
    # the rows of every step before the failing one are kept, none after the onset
    grid = GRID if recording == "grid" else 0.0
    assert ONSET - SOLVERS[solver] - grid < n.t[-1] <= ONSET
    # the same rows (times exactly; values to mode_check's 1e-10: a grid row's state
    # from scipy's interpolant at many times at once may differ in the last bit)
    assert_same(n, a)
    for name in n.logs:   # the Scopes' logs, at their own times
        np.testing.assert_array_equal(a.time_of(name), n.time_of(name), err_msg=name)


@pytest.mark.parametrize("fault, destination, solver, recording", FAST)
def test_a_fault_fails_alike_in_both_modes(fault, destination, solver, recording):
    check_case(fault, destination, solver, recording)


@pytest.mark.slow
@pytest.mark.parametrize("fault, destination, solver, recording",
                         [c for c in CASES if c not in FAST])
def test_every_fault_case_fails_alike_in_both_modes(fault, destination, solver, recording):
    check_case(fault, destination, solver, recording)


def test_run_out_writes_the_partial_result_in_the_accelerated_mode(tmp_path, capsys):
    """Before: the accelerated mode's run raised the evaluator's ExpressionError, which
    is no SimulationError, so `--out` wrote nothing."""
    path = tmp_path / "faults.yaml"
    dump(faulty("index", "state"), path)
    out = tmp_path / "run.npz"
    code = main(["run", str(path), "--mode", "accelerated", "--solver", "rk4", "--dt", "0.05",
                 "--t-final", "1", "--out", str(out), "--quiet"])
    assert code == 1
    err = capsys.readouterr().err
    assert f"block 'index_state' (Fcn at {path}:" in err
    assert "output out failed at t = 0.275 s with input in = 0.275" in err
    assert f"the partial result up to t = 0.25 s is saved in {out}, marked partial" in err
    saved = Result.load(out)
    assert saved.meta["partial"]
    np.testing.assert_allclose(saved.t, np.arange(6) * 0.05, rtol=0, atol=1e-15)
    # x_index integrates Fcn's output 1.0 (index 0) until the fault: x = t exactly (rk4)
    np.testing.assert_allclose(saved["x_index.out"], saved.t, rtol=0, atol=1e-15)


def _count_until(t, u, x, d):
    """The work state plus one at each major step; a division by zero from 0.3 s on."""
    return d + 1.0 / (1.0 - (1.0 if t > 0.3 else 0.0))


class FailingUpdate(Block):
    """A work state updated at every major step by a kernel that fails at 0.3 s."""

    def setup(self):
        self.add_input("in")
        self.add_discrete_state(0.0)
        self.add_output("out", feedthrough=False)
        self.add_kernel("outputs", discrete_state)
        self.add_kernel("update", _count_until)


@pytest.mark.parametrize("recording", RECORDINGS)
def test_an_update_failing_after_a_native_step_fails_alike(recording):
    """The native segment takes the step to 0.3 s, then its per-step update raises: the
    step stands (its rows kept), the update wrote nothing, and the loop runs it in
    Python, which names the block. Expected: the update counts the major steps at 0.05,
    ..., 0.25 s (5; and 1 at the start), and fails at the step that reaches 0.3 s."""
    d = Diagram("failing_update")
    d.add("clock", Clock())
    d.add("f", FailingUpdate())
    d.add("x", Integrator())
    d.connect("clock.out", "f.in")
    d.connect("f.out", "x.in")
    o = options("rk4", recording)
    normal, accelerated = failure(d, "normal", **o), failure(d, "accelerated", **o)
    assert str(accelerated) == str(normal)
    assert normal.block == accelerated.block == "f"
    assert accelerated.time == normal.time == pytest.approx(0.3, abs=1e-15)
    assert "update failed at t = 0.3 s" in str(accelerated)
    assert accelerated.result.stats["native_steps"] == 6   # the steps 0 → 0.3 s
    assert_same(normal.result, accelerated.result)
    for r in (normal.result, accelerated.result):
        assert r.t[-1] == pytest.approx(0.3, abs=1e-15)
        np.testing.assert_array_equal(r.final_state.d, [6.0])   # not updated twice
