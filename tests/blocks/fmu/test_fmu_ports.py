"""Integer and Boolean FMU variables: the timer test FMU (timer.c) counts its time events
in an Integer output `flips`, moves its ramp while its Boolean input `run` is true, and
stops its clock after `limit` (an Integer parameter) flips. Expected values: the ramp's
analytic course (x' = ±1 between the flips at T = 0.3 s, 0.6 s, 0.9 s)."""

import numpy as np
import pytest

import blocks
import blocksim
from blocksim import Diagram
from blocksim.errors import ParameterError

INTEGER = {2: "Integer", 3: "Int32"}


def _timer(path, run, parameters=None):
    d = Diagram("timer")
    d.add("run", run)
    d.add("timer", blocks.FMU(path, parameters=parameters or {}))
    d.connect("run", "timer.run")
    return blocksim.simulate(d, t_final=1.0, solver="rk45")


@pytest.mark.parametrize("fmi", [2, 3])
def test_an_integer_output_and_a_boolean_input(fmu, fmi):
    # run true until 0.45 s: x rises to 0.3 m, falls at 1 m/s to 0.15 m at 0.45 s and holds;
    # the clock runs on, so flips counts 3 time events, as whole numbers
    r = _timer(fmu("timer", fmi), blocks.Step(step_time=0.45, initial=1.0, final=0.0))
    assert r["timer.y"][-1] == pytest.approx(0.15, abs=1e-9)
    assert np.max(r["timer.y"]) == pytest.approx(0.3, abs=1e-9)
    assert list(np.unique(r["timer.flips"])) == [0.0, 1.0, 2.0, 3.0]
    # between the first two flips (the event's left row, located just past 0.3 s, says 0)
    after = [f for t, f in zip(r.t, r["timer.flips"]) if 0.3 + 1e-6 < t < 0.6 - 1e-6]
    assert after and set(after) == {1.0}
    block = blocks.FMU(fmu("timer", fmi))
    assert [(p.name, p.type) for p in block.spec.outputs + block.spec.inputs] == [
        ("flips", INTEGER[fmi]), ("y", "Float64" if fmi == 3 else "Real"), ("run", "Boolean")]


@pytest.mark.parametrize("fmi", [2, 3])
def test_a_false_boolean_input_holds_the_ramp(fmu, fmi):
    r = _timer(fmu("timer", fmi), blocks.Constant(0.0))
    assert np.max(np.abs(r["timer.y"])) == 0.0
    assert r["timer.flips"][-1] == 3.0


@pytest.mark.parametrize("fmi", [2, 3])
def test_an_integer_parameter(fmu, fmi):
    # limit 2: the slope flips at 0.3 s and 0.6 s only: x(1 s) = 0.3 − 0.3 + 0.4 = 0.4 m
    r = _timer(fmu("timer", fmi), blocks.Constant(1.0), {"limit": 2})
    np.testing.assert_allclose(r.events["time"], [0.3, 0.6], rtol=0, atol=1e-9)
    assert r["timer.y"][-1] == pytest.approx(0.4, abs=1e-9)
    path = fmu("timer", fmi)
    with pytest.raises(ParameterError) as info:
        blocks.FMU(path, parameters={"limit": 2.5})
    assert str(info.value) == (f"FMU: parameter 'parameters' refused: {path}: parameter "
                               f"'limit' is of type {INTEGER[fmi]}: give a whole number, "
                               f"not 2.5")
