"""diagrams/bouncing_ball.yaml against the analytic bouncing ball.

Dropped from rest at h0 under gravity g, the ball first hits the ground at
t1 = sqrt(2·h0/g) with speed v1 = g·t1; the k-th rebound leaves at e^k·v1 and lasts
2·e^k·v1/g, so impact k+1 is at t1 + 2·v1·e·(1 − e^k)/(g·(1 − e)) (elementary
kinematics; Simulink's sldemo_bounce has the same model). The tolerance, 1e-8 s, is
above the error the diagram's rtol 1e-8 gives (6e-10 s on the last impact).

The impacts would crowd towards the Zeno time t1·(1 + 2e/(1 − e)); as in sldemo_bounce,
the first impact slower than rest_speed (0.1 m/s) leaves the ball at rest instead.
"""

import os

import numpy as np

import blocksim

PATH = os.path.join(os.path.dirname(__file__), "..", "..", "diagrams", "bouncing_ball.yaml")
G, H0, E, REST = 9.81, 10.0, 0.8, 0.1


def impacts_of(r):
    """The velocity resets' times (the Switch 'airborne' also fires as the ball lifts off)."""
    return np.array([t for t, block, _, _ in r.events if block == "velocity"])


def analytic_impacts(n, e=E):
    t1 = np.sqrt(2 * H0 / G)
    v1 = G * t1
    k = np.arange(n)
    return t1 + 2 * v1 * e * (1 - e ** k) / (G * (1 - e)), v1 * e ** (k + 1)


def test_impact_times_and_rebound_speeds_are_the_analytic_ones():
    r = blocksim.simulate(blocksim.load(PATH))
    times, speeds = analytic_impacts(7)          # the 8th would be at 10.45 s > t_final
    impacts = impacts_of(r)
    np.testing.assert_allclose(impacts, times, rtol=0, atol=1e-8)
    # the velocity recorded after each impact's action is the rebound speed e^k·v1
    after = [np.flatnonzero(r.t == ti)[-1] for ti in impacts]
    np.testing.assert_allclose(r["velocity.out"][after], speeds, rtol=1e-8)
    assert r["position.out"].min() == 0.0     # limited below at the ground, never under it


def test_set_changes_the_restitution():
    """With e = 0.5 the first rebound leaves at 0.5·v1 and lands 2·0.5·v1/g later."""
    r = blocksim.simulate(blocksim.load(PATH, {"restitution": "0.5"}), t_final=3.0)
    t1 = np.sqrt(2 * H0 / G)
    np.testing.assert_allclose(impacts_of(r)[:2], [t1, t1 + t1], atol=1e-8)


def test_the_tutorials_restitution_0_5_comes_to_rest_before_zeno():
    # e = 0.5: impact n (n = 1, 2, ...) at speed v1·e^(n−1); the first below 0.1 m/s is
    # n = 9 (v1 = 14.007 m/s, v1/2^8 = 0.0547), at t1 + 2·v1·e·(1 − e^8)/(g·(1 − e)) =
    # 4.2724 s, before the Zeno time t1·(1 + 2e/(1 − e)) = 3·t1 = 4.2835 s; the ball then
    # lies still until the end, 10 s
    e = 0.5
    r = blocksim.simulate(blocksim.load(PATH, {"restitution": str(e)}))
    t1 = np.sqrt(2 * H0 / G)
    v1 = G * t1
    n = int(np.ceil(np.log(REST / v1) / np.log(e))) + 1
    assert n == 9 and v1 * e ** (n - 2) >= REST > v1 * e ** (n - 1)
    times, _ = analytic_impacts(n, e)
    impacts = impacts_of(r)
    np.testing.assert_allclose(impacts, times, rtol=0, atol=1e-8)
    assert impacts[-1] < 3 * t1 and r.t[-1] == 10.0
    rest = r.t >= impacts[-1]
    after = np.flatnonzero(rest)[1:]     # the impact's right side onwards
    assert np.all(r["position.out"][after] == 0.0) and np.all(r["velocity.out"][after] == 0.0)
