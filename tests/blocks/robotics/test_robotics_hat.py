"""The HAT arm (HAT_MODEL.md): home pose, static equilibrium, and the wrist load force."""

import math

import numpy as np
import pytest

from blocks.robotics import ship_pose
from blocks.robotics.presets import HAT_HOME, HAT_PAYLOAD

G = 9.81
M2, M3, A2, A3 = 60.0, 40.0, 1.2, 1.2


def both(hat_pair):
    return [("symbolic", hat_pair[0]), ("numeric", hat_pair[1])]


def test_home_pose_puts_the_tip_near_the_published_point(hat_pair):
    # HAT_MODEL.md: home q = (0, 61.64°, -83.97°) -> tip about (1.88, 0, 1.20) m.
    # By hand: x = 0.2 + 1.2 cos q2 + 1.2 cos(q2 + q3), z = 0.6 + 1.2 sin q2 + 1.2 sin(q2 + q3).
    q2, q23 = HAT_HOME[1], HAT_HOME[1] + HAT_HOME[2]
    hand = [0.2 + A2 * math.cos(q2) + A3 * math.cos(q23), 0.0, 0.6 + A2 * math.sin(q2) + A3 * math.sin(q23)]
    for _, arm in both(hat_pair):
        tip = arm.fkine(HAT_HOME)[:3, 3]
        assert tip == pytest.approx(hand, abs=1e-12)
        assert tip == pytest.approx([1.88, 0.0, 1.20], abs=1e-3)


def test_static_equilibrium_torques_by_hand(hat_pair):
    # Hand calculation: joint 1 is vertical (no gravity torque; link 1's COM only turns
    # about it). Shoulder and elbow axes are horizontal; each holds the weights outboard
    # of it times their horizontal lever arms (COMs at mid-link, payload at the tip):
    #   tau3 = g (m3 a3/2 + mp a3) cos(q2+q3)
    #   tau2 = g (m2 a2/2 + (m3 + mp) a2) cos q2 + tau3
    # HAT_MODEL.md quotes "about (0, 4308, 2662) N·m" for its own hand-written model;
    # these numbers are within 1 % of that.
    c2, c23 = math.cos(HAT_HOME[1]), math.cos(HAT_HOME[1] + HAT_HOME[2])
    tau3 = G * (M3 * A3 / 2 + HAT_PAYLOAD * A3) * c23
    tau2 = G * (M2 * A2 / 2 + (M3 + HAT_PAYLOAD) * A2) * c2 + tau3
    hand = np.array([0.0, tau2, tau3])
    assert hand == pytest.approx([0, 4308, 2662], rel=0.01)
    for _, arm in both(hat_pair):
        assert arm.gravity_load(HAT_HOME) == pytest.approx(hand, rel=1e-9, abs=1e-9)
        z = np.zeros(3)
        assert arm.inverse_dynamics(HAT_HOME, z, z) == pytest.approx(hand, rel=1e-9, abs=1e-9)
        # Holding those torques, the arm stays put.
        assert np.abs(arm.forward_dynamics(HAT_HOME, z, hand)).max() < 1e-10


def test_load_force_at_rest_is_the_payload_weight(hat_pair):
    # m_p (g - a_p) with a_p = 0: (0, 0, -226.7·9.81) = (0, 0, -2224 N), level base.
    z = np.zeros(3)
    for _, arm in both(hat_pair):
        for q in (HAT_HOME, np.array([0.7, 0.2, -1.0])):
            assert arm.load_force(q, z, z) == pytest.approx([0, 0, -HAT_PAYLOAD * G], abs=1e-9)
            assert arm.load_force(q, z, z, np.zeros(18)) == pytest.approx([0, 0, -HAT_PAYLOAD * G], abs=1e-9)
            _, load = arm.forward_dynamics_with_load(q, z, arm.gravity_load(q))
            assert load == pytest.approx([0, 0, -HAT_PAYLOAD * G], abs=1e-8)


def test_load_force_on_a_tilted_deck_is_gravity_in_base_axes(hat_pair):
    sea = np.zeros(18)
    sea[0], sea[1] = 0.1, -0.05  # roll, pitch held
    Rb = ship_pose(sea)[:3, :3]
    for _, arm in both(hat_pair):
        z = np.zeros(3)
        assert arm.load_force(HAT_HOME, z, z, sea) == pytest.approx(
            Rb.T @ [0, 0, -HAT_PAYLOAD * G], abs=1e-9)


def test_load_force_under_a_moving_base_matches_finite_differences(hat_pair, rng):
    # Expected: m_p (g - a_p) in base axes, a_p the second time derivative (5-point
    # stencil) of the tip's inertial position T_ship(t)·T_mount·fkine(q(t)).
    amp = np.concatenate([rng.uniform(0.05, 0.15, 3), rng.uniform(0.5, 2.0, 3)])
    freq, phase = rng.uniform(0.5, 1.5, 6), rng.uniform(0, 6, 6)
    q0, qd0, qdd0 = rng.normal(0, 0.5, (3, 3))

    def sea(t):
        return np.concatenate([amp * np.sin(freq * t + phase), amp * freq * np.cos(freq * t + phase),
                               -amp * freq**2 * np.sin(freq * t + phase)])

    def q(t):
        return q0 + qd0 * t + 0.5 * qdd0 * t**2

    for _, arm in both(hat_pair):
        def tip(t):
            return (arm.base_pose(sea(t)) @ arm.fkine(q(t)))[:3, 3]
        for t in (0.3, 2.1):
            h = 2e-3
            f = [tip(t + k * h) for k in (-2, -1, 0, 1, 2)]
            a_p = (-f[0] + 16 * f[1] - 30 * f[2] + 16 * f[3] - f[4]) / (12 * h * h)
            Rb = arm.base_pose(sea(t))[:3, :3]
            want = HAT_PAYLOAD * Rb.T @ (np.array([0, 0, -G]) - a_p)
            qd = qd0 + qdd0 * t
            got = arm.load_force(q(t), qd, qdd0, sea(t))
            assert np.abs(got - want).max() < 1e-6 * HAT_PAYLOAD * G
            # The same from forward dynamics, when the torques produce this q̈.
            tau = arm.inverse_dynamics(q(t), qd, qdd0, sea(t))
            qdd, load = arm.forward_dynamics_with_load(q(t), qd, tau, sea(t))
            assert qdd == pytest.approx(qdd0, abs=1e-9)
            assert load == pytest.approx(got, abs=1e-8)


def test_tip_velocity_is_relative_to_the_base(hat_pair, rng):
    # Expected: time derivative (5-point) of fkine(q(t)) in the base frame; no ship terms.
    q0, qd = rng.normal(0, 0.7, (2, 3))
    for _, arm in both(hat_pair):
        h = 1e-3
        f = [arm.fkine(q0 + k * h * qd)[:3, 3] for k in (-2, -1, 1, 2)]
        want = (f[0] - 8 * f[1] + 8 * f[2] - f[3]) / (12 * h)
        assert arm.tip_velocity(q0, qd) == pytest.approx(want, abs=1e-9)
