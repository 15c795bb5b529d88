"""Zero crossings and event actions: the bouncing ball, and the event-storm guard."""

import math

import numpy as np
import pytest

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
