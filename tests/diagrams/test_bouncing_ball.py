"""diagrams/bouncing_ball.yaml against the analytic bouncing ball.

Dropped from rest at h0 under gravity g, the ball first hits the ground at
t1 = sqrt(2·h0/g) with speed v1 = g·t1; the k-th rebound leaves at e^k·v1 and lasts
2·e^k·v1/g, so impact k+1 is at t1 + 2·v1·e·(1 − e^k)/(g·(1 − e)) (elementary
kinematics; Simulink's sldemo_bounce has the same model). The tolerance, 1e-8 s, is
above the error the diagram's rtol 1e-8 gives (6e-10 s on the last impact).
"""

import os

import numpy as np

import blocksim

PATH = os.path.join(os.path.dirname(__file__), "..", "..", "diagrams", "bouncing_ball.yaml")
G, H0, E = 9.81, 10.0, 0.8


def analytic_impacts(n):
    t1 = np.sqrt(2 * H0 / G)
    v1 = G * t1
    k = np.arange(n)
    return t1 + 2 * v1 * E * (1 - E ** k) / (G * (1 - E)), v1 * E ** (k + 1)


def test_impact_times_and_rebound_speeds_are_the_analytic_ones():
    r = blocksim.simulate(blocksim.load(PATH))
    times, speeds = analytic_impacts(7)          # the 8th would be at 10.45 s > t_final
    impacts = np.array(r.stats["event_times"])
    np.testing.assert_allclose(impacts, times, rtol=0, atol=1e-8)
    # the velocity recorded after each impact's action is the rebound speed e^k·v1
    after = [np.flatnonzero(r.t == ti)[-1] for ti in impacts]
    np.testing.assert_allclose(r["velocity.out"][after], speeds, rtol=1e-8)
    assert r["position.out"].min() == 0.0     # limited below at the ground, never under it


def test_set_changes_the_restitution():
    """With e = 0.5 the first rebound leaves at 0.5·v1 and lands 2·0.5·v1/g later."""
    r = blocksim.simulate(blocksim.load(PATH, {"restitution": "0.5"}), t_final=3.0)
    t1 = np.sqrt(2 * H0 / G)
    np.testing.assert_allclose(r.stats["event_times"][:2], [t1, t1 + t1], atol=1e-8)
