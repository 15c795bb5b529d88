"""An FMU's time events (the nextEventTime its discrete-state update gives) and step events
(completedIntegratorStep asking for event mode), with the timer test FMU (timer.c): a
ramp x' = level whose slope its clock flips at t = T, 2T, ..., reset to 0 at the first
completed step with x >= reset_at."""

import numpy as np
import pytest

import blocks
import blocksim
from blocksim import Diagram

T = 0.3   # s, the timer's default period


def _timer(path, t_final=1.0, parameters=None, **options):
    d = Diagram("timer")
    d.add("run", blocks.Constant(1.0))   # the timer's Boolean input: true
    d.add("timer", blocks.FMU(path, parameters=parameters or {}))
    d.connect("run", "timer.run")
    return blocksim.simulate(d, t_final=t_final, **options)


@pytest.mark.parametrize("fmi", [2, 3])
@pytest.mark.parametrize("solver,options", [("rk45", {}), ("radau", {}), ("rk4", {"dt": 0.04})],
                         ids=["rk45", "radau", "rk4"])
def test_time_events_fall_at_the_fmus_scheduled_instants(fmu, fmi, solver, options):
    # the FMU schedules t = T, 2T, 3T (T = 0.3 s; rk4's 0.04 s grid misses them): each
    # located to the loop's 1e-12 relative bisection; between them x' = ±1, so
    # x(1 s) = T − T + T − 0.1 s = 0.2 m exactly
    r = _timer(fmu("timer", fmi), solver=solver, **options)
    np.testing.assert_allclose(r.events["time"], [T, 2 * T, 3 * T], rtol=0, atol=1e-9)
    assert r["timer.y"][-1] == pytest.approx(0.2, abs=1e-9)
    # the slope flipped at each: x peaks at T and 3T (x = T) and is 0 at 2T
    at = {round(t, 6): y for t, y in zip(r.t, r["timer.y"])}
    assert at[0.3] == pytest.approx(T, abs=1e-9) and at[0.6] == pytest.approx(0.0, abs=1e-9)


@pytest.mark.parametrize("fmi", [2, 3])
def test_step_events_fire_at_the_completed_step_that_asks(fmu, fmi):
    # no clock (T = 0), x' = 1 from 0, reset_at = 0.255 m, rk4 at dt = 0.01 s (exact on a
    # ramp): completedIntegratorStep first sees x >= 0.255 at the step ending at 0.26 s, the
    # event resets x there; so the events are at 0.26 k s, not at the 0.255 k s where a
    # located crossing would be, and x(1 s) = 1 − 0.78 = 0.22 m
    r = _timer(fmu("timer", fmi), parameters={"T": 0.0, "reset_at": 0.255}, solver="rk4",
               dt=0.01)
    np.testing.assert_allclose(r.events["time"], [0.26, 0.52, 0.78], rtol=0, atol=1e-9)
    assert r["timer.y"][-1] == pytest.approx(0.22, abs=1e-9)
    assert np.max(r["timer.y"]) == pytest.approx(0.26, abs=1e-9)   # the state the FMU reset
