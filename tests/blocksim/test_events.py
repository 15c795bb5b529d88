"""Zero crossings and event actions: the bouncing ball, and the event-storm guard."""

import math

import numpy as np
import pytest

import blocks
from blocksim import Diagram, EventStormError, simulate
from engine_helpers import BouncingBall

G, E, H0 = 9.81, 0.8, 1.0


def bounce_times(n):
    # Free fall from H0: first impact at t1 = sqrt(2 H0 / g) with speed v1 = g t1; each
    # bounce leaves with E times the impact speed and flies 2 v / g.
    t1 = math.sqrt(2 * H0 / G)
    times, v = [t1], E * G * t1
    for _ in range(n - 1):
        times.append(times[-1] + 2 * v / G)
        v *= E
    return np.array(times)


def ball():
    d = Diagram("ball")
    d.add("ball", BouncingBall(h0=H0, restitution=E, g=G))
    return d


@pytest.mark.parametrize("solver,opts", [("rk45", {}), ("rk4", {"dt": 1e-2}),
                                         ("dormand_prince", {"dt": 1e-2})])
def test_bounce_times_match_the_analytic_ones(solver, opts):
    r = simulate(ball(), t_final=3.0, solver=solver, **opts)
    expected = bounce_times(6)
    expected = expected[expected < 3.0]
    got = np.array(r.stats["event_times"])
    assert len(got) == len(expected) >= 5
    assert np.max(np.abs(got - expected)) < 1e-6
    # the height never goes meaningfully below the floor
    assert r["ball.h"].min() > -1e-9


def test_zeno_ball_is_stopped_by_the_storm_guard():
    # The bounce times accumulate at t1 (1 + 2E/(1-E)) = 9 t1 ≈ 4.06 s: a run past it
    # would bounce forever. The guard ends it with a clear error and the partial result.
    with pytest.raises(EventStormError) as err:
        simulate(ball(), t_final=10.0, solver="rk45", max_consecutive_events=50)
    msg = str(err.value)
    assert "50 zero-crossing events in a row" in msg and "'ball'" in msg
    zeno = 9 * math.sqrt(2 * H0 / G)
    assert abs(err.value.time - zeno) < 1e-3
    assert err.value.result is not None and err.value.result.t[-1] <= err.value.time + 1e-12


# ---- event step accuracy (was test_found_event_step_accuracy.py) ----
# Found by the block-library work: the state at a located event comes from a step that
# was integrated across the discontinuity.
#
# A block whose output jumps as a function of t (here an S-function step) feeds an
# Integrator, under rk45 with default tolerances: the solver step that passes t = 1 s
# is accepted, the crossing is located by bisection on that step's dense output and the
# state at the event is read from it — but that step's stages already saw the jumped
# input. The integral is then off by far more than the tolerance (≈ 3e-4 here). Simulink
# integrates only up to the located crossing. A fix: after locating t_e, redo the step
# from t to the last bisection point before the crossing (all its stages see the old
# value), then apply the event. (The standard library's time sources avoid this by
# keeping their current segment as a mode.)
#
# Fixed: the loop re-integrates from the step start to just before a located crossing,
# and compares zero-crossing signals across sample hits and event actions.


def pure_step(t, u, x, d):
    return 1.0 if t >= 1.0 else 0.0


def test_integral_of_a_jump_is_exact_at_default_tolerances():
    d = Diagram("step_integral")
    d.add("s", blocks.SFunction(output=pure_step, inports=0, outports=1,
                                n_zero_crossings=1, directions="rising",
                                zero_crossings=lambda t, u, x, d: np.array([t - 1.0])))
    d.add("i", blocks.Integrator())
    d.connect("s", "i")
    r = simulate(d, t_final=3.0, solver="rk45")
    # ∫ step = t − 1 after the step: piecewise linear, which every RK method integrates
    # exactly when its steps do not straddle the jump
    assert r["i.out"][-1] == pytest.approx(2.0, abs=1e-9)


# ---- reset at sample hit (was test_found_reset_at_sample_hit.py) ----
# Found by the block-library work: a zero-crossing signal that jumps at a sample hit
# (or in another block's event action) is not seen.
#
# After a sample hit the loop recomputes the zero-crossing signals from the new held
# values and starts the next step from them, so a trigger driven by a discrete signal
# (here a ZeroOrderHold of a Step, jumping 0 → 1 at the hit t = 2 s) never crosses
# within a step and its event never runs. Simulink compares such triggers with their
# value at the previous major step. A fix: compare the signals before and after a hit
# (and before and after an event action) and fire those that crossed, iterating while
# events fire. (The standard library's Integrator reset and HitCrossing work around it
# by comparing with the value at the last major step themselves.)
#
# Fixed: the loop re-integrates from the step start to just before a located crossing,
# and compares zero-crossing signals across sample hits and event actions.


def resettable_clock():
    """x' = 1, reset to 0 when the input rises through 0."""
    return blocks.SFunction(output=lambda t, u, x, d: float(x[0]), feedthrough=False,
                            derivative=lambda t, u, x, d: np.array([1.0]), x0=[0.0],
                            n_zero_crossings=1, directions="rising",
                            zero_crossings=lambda t, u, x, d: np.array([u[0] - 0.5]),
                            event=lambda t, u, x, d, fired: (np.array([0.0]), None))


def test_trigger_from_a_discrete_signal_fires():
    d = Diagram("discrete_trigger")
    d.add("s", blocks.Step(1.2))
    d.add("z", blocks.ZeroOrderHold(1.0))
    d.add("c", resettable_clock())
    d.connect("s", "z")
    d.connect("z", "c")
    r = simulate(d, t_final=3.0, solver="rk45")
    # the held step rises through 0.5 at t = 2 s: reset then, so x(3) = 1
    assert r["c.out1"][-1] == pytest.approx(1.0, abs=1e-9)
