"""Run-time failures: one message with the block, its file:line, the time and the cause;
partial results saved, marked partial, never over a complete one; warnings summarised."""

import warnings

import numpy as np
import pytest

import blocks
from blocksim import Diagram, Result, SimulationError, load, simulate
from blocksim.cli import main
from blocksim.errors import BlocksimWarning
from blocksim.solvers.base import MAX_STALLED_STEPS, SolverOptions, Stepper, StepFailure

SINGULAR = """\
name: singular
simulation: {t_final: 1.0, solver: rk4, dt: 0.1}
blocks:
  clock: {type: Clock}
  f: {type: Fcn, expression: "1/(u-0.5)"}
connections:
  - clock -> f
"""


def singular_file(tmp_path):
    path = tmp_path / "singular.yaml"
    path.write_text(SINGULAR)
    return path


def test_an_exception_in_a_file_block_names_path_line_time_and_input(tmp_path):
    # 1/(u - 0.5) fed the Clock: u = 0.5 at the 5th step of 0.1 s
    path = singular_file(tmp_path)
    with pytest.raises(SimulationError) as err:
        simulate(load(path))
    assert str(err.value) == (
        f"block 'f' (Fcn at {path}:5) output out failed at t = 0.5 s with input in = 0.5: "
        "cannot evaluate '1/(u-0.5)': ZeroDivisionError: float division by zero")
    assert err.value.block == "f" and err.value.time == 0.5
    partial = err.value.result
    assert partial.partial and partial.t.tolist() == pytest.approx([0, 0.1, 0.2, 0.3, 0.4])
    assert partial.meta["error"] == str(err.value)


def test_the_command_saves_the_partial_result_and_says_so(tmp_path, capsys):
    path, out = singular_file(tmp_path), tmp_path / "r.npz"
    assert main(["run", str(path), "--out", str(out)]) == 1
    message = capsys.readouterr().err
    assert message.startswith("blocksim run: error: block 'f' (Fcn at ")
    assert message.rstrip().endswith(f"(the partial result up to t = 0.4 s is saved in {out}, "
                                     "marked partial)")
    saved = Result.load(out)
    assert saved.partial and saved.t[-1] == pytest.approx(0.4)
    # a second failure may replace the partial file: it is no complete result
    assert main(["run", str(path), "--out", str(out)]) == 1
    assert "is saved in " + str(out) in capsys.readouterr().err


def test_a_partial_result_never_replaces_a_complete_one(tmp_path, capsys):
    path = singular_file(tmp_path)
    for name in ("r.npz", "r.csv"):
        out = tmp_path / name
        assert main(["run", str(path), "--t-final", "0.3", "--out", str(out), "--quiet"]) == 0
        complete = out.read_bytes()
        assert not Result.load(out).partial
        assert main(["run", str(path), "--out", str(out)]) == 1
        aside = out.with_name("r.partial" + out.suffix)
        assert (f"is saved in {aside}, marked partial; {out} holds a complete result and is "
                "left as it was)") in capsys.readouterr().err
        assert out.read_bytes() == complete
        assert Result.load(aside).partial


def test_a_non_finite_output_names_the_block_and_its_line(tmp_path):
    # sqrt((u - 0.35)(u - 0.45)) of the Clock is NaN first at 0.4 s (evaluated in the
    # step from 0.3 s); numpy's warning does not escape raw
    path = tmp_path / "nan.yaml"
    path.write_text(SINGULAR.replace('"1/(u-0.5)"', '"sqrt((u - 0.35) * (u - 0.45))"'))
    with pytest.raises(SimulationError) as err, warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        simulate(load(path))
    assert str(err.value).startswith(
        f"output 'f.out' (Fcn at {path}:5) is not finite at t = 0.4 s with input in = 0.4: nan")
    assert [w.category for w in caught] == [BlocksimWarning]
    assert str(caught[0].message) == (
        "during the run of 'singular' (first in the step from t = 0.3 s): RuntimeWarning: "
        "invalid value encountered in sqrt")


def test_numpy_warnings_of_a_finished_run_are_summarised_once():
    # atan(1/(u - 0.5)) of a 2-vector: numpy divides by zero at t = 0.5 (one warning per
    # evaluation at that instant) and atan(inf) = pi/2 is finite, so the run finishes
    d = Diagram("warns")
    d.add("clock", blocks.Clock())
    d.add("mux", blocks.Mux(2))
    d.add("f", blocks.Fcn("atan(1/(u - 0.5))"))
    d.connect("clock", "mux.in1", "mux.in2")
    d.connect("mux", "f")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        r = simulate(d, t_final=1.0, solver="rk4", dt=0.1)
    assert r["f.out"][5] == pytest.approx([np.pi / 2, np.pi / 2])
    assert len(caught) == 1 and caught[0].category is BlocksimWarning
    text = str(caught[0].message)
    assert text.startswith("during the run of 'warns' (first in the step from t = 0.4 s")
    assert text.endswith("RuntimeWarning: divide by zero encountered in divide")
    assert caught[0].filename == __file__   # points at the caller, not into numpy


def test_the_command_prints_warnings_on_one_line(tmp_path, capsys):
    path = tmp_path / "warns.yaml"
    path.write_text(SINGULAR.replace("  f: {type: Fcn, expression: \"1/(u-0.5)\"}",
                                     "  mux: {type: Mux, inputs: 2}\n"
                                     "  f: {type: Fcn, expression: \"atan(1/(u-0.5))\"}")
                    .replace("  - clock -> f", "  - clock -> mux.in1\n  - clock -> mux.in2\n"
                                               "  - mux -> f"))
    assert main(["run", str(path), "--quiet"]) == 0
    err = capsys.readouterr().err.splitlines()
    assert err == ["blocksim run: warning: during the run of 'singular' (first in the step "
                   "from t = 0.4 s): RuntimeWarning: divide by zero encountered in divide"]


class _Stuck(Stepper):
    """A method that reports success without moving t (as LSODA does when its step
    collapses): the base class must stop it."""

    name = "stuck"

    def _step_impl(self):
        return None


def test_a_stepper_that_does_not_advance_is_stopped():
    s = _Stuck(lambda t, x: x, 0.0, np.zeros(1), 1.0, SolverOptions())
    for _ in range(MAX_STALLED_STEPS - 1):
        s.step()
    with pytest.raises(StepFailure, match=r"t stopped advancing at t = 0 s: 100 steps in a row "
                                          r"made no progress"):
        s.step()


def test_lsoda_stuck_before_a_blow_up_stops_with_a_clear_error():
    # x' = x², x(0) = 1 blows up at t = 1 (x = 1/(1 - t)). LSODA's step collapses near
    # t = 0.9958 with x = 1e154 (x² overflows) and it keeps reporting success at that t.
    d = Diagram("blowup")
    d.add("b", blocks.SFunction(derivative=lambda t, u, x, _d: x * x,
                                output=lambda t, u, x, _d: x[0], x0=[1.0], inports=0,
                                feedthrough=False))
    with pytest.raises(SimulationError) as err, np.errstate(over="ignore", invalid="ignore"):
        simulate(d, t_final=2.0, solver="lsoda")
    msg = str(err.value)
    assert msg.startswith("solver 'lsoda' failed at t = 0.99")
    assert "t stopped advancing at t = 0.99" in msg and "100 steps in a row" in msg
    assert err.value.result.partial


def test_numpy_warnings_while_compiling_a_diagram_are_summarised():
    from blocksim import Block

    class Probing(Block):
        """out = in; its shape rule meets numpy's sqrt(-1) (a NaN and a RuntimeWarning)."""

        def setup(self):
            self.add_input("in")
            self.add_output("out", shape=self._shape)

        def _shape(self, shapes):
            np.sqrt(np.float64(-1.0))
            return shapes["in"]

        def outputs(self, t, u, x, d):
            return u[0]

    d = Diagram("probing")
    d.add("c", blocks.Constant(1.0))
    d.add("p", Probing())
    d.connect("c", "p")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        simulate(d, t_final=1.0)
    assert [str(w.message) for w in caught] == [
        "while compiling 'probing': RuntimeWarning: invalid value encountered in sqrt"]
    assert caught[0].category is BlocksimWarning and caught[0].filename == __file__
