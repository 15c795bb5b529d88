"""inverse_kinematics and the InverseKinematics block on the HAT arm."""
import math

import numpy as np
import pytest

import blocks
from blocksim import Diagram, ParameterError, simulate
from blocks.control import InverseKinematics, InverseKinematicsError, inverse_kinematics
from blocks.robotics import hat_arm
from blocks.robotics.presets import HAT_HOME

ARM = hat_arm()
D1, A1, L2, L3 = 0.6, 0.2, 1.2, 1.2      # HAT_MODEL.md DH table


def closed_form_elbow_up(tip):
    """Hand-derived IK of the HAT arm (yaw, then a planar 2-link arm from the
    shoulder at radius a1, height d1): law of cosines, elbow-up q3 < 0."""
    x, y, z = tip
    q1 = math.atan2(y, x)
    r, h = math.hypot(x, y) - A1, z - D1
    c3 = (r * r + h * h - L2 * L2 - L3 * L3) / (2 * L2 * L3)
    q3 = -math.acos(c3)
    q2 = math.atan2(h, r) - math.atan2(L3 * math.sin(q3), L2 + L3 * math.cos(q3))
    return np.array([q1, q2, q3])


def random_elbow_up_poses(n, seed=0):
    # Tip in front of the shoulder, elbow up and bent by at least 20°.
    rng = np.random.default_rng(seed)
    return np.radians(np.column_stack([rng.uniform(-90, 90, n), rng.uniform(10, 90, n),
                                       rng.uniform(-150, -20, n)]))


def test_recovers_random_poses_from_the_home_guess():
    # q → fkine(q) → IK from the fixed elbow-up guess HAT_HOME returns q.
    for q in random_elbow_up_poses(40):
        tip = ARM.fkine(q)[:3, 3]
        got = inverse_kinematics(ARM, tip, HAT_HOME)
        np.testing.assert_allclose(got, q, atol=1e-8)
        assert np.linalg.norm(ARM.fkine(got)[:3, 3] - tip) <= 1e-10


def test_agrees_with_the_closed_form():
    # An independent algorithm: the hand-derived law-of-cosines solution.
    rng = np.random.default_rng(5)
    for _ in range(20):
        tip = np.array([rng.uniform(1.0, 2.2), rng.uniform(-0.8, 0.8), rng.uniform(0.3, 1.8)])
        np.testing.assert_allclose(inverse_kinematics(ARM, tip, HAT_HOME),
                                   closed_form_elbow_up(tip), atol=1e-9)


def test_home_pose_of_hat_model():
    # HAT_MODEL.md: q = (0°, 61.64°, −83.97°) puts the tip at (1.88, 0, 1.20) m.
    q = inverse_kinematics(ARM, [1.88, 0.0, 1.20], [0.0, 1.0, -1.0])
    np.testing.assert_allclose(np.degrees(q), [0.0, 61.64, -83.97], atol=0.01)


def test_out_of_reach_beyond_the_total_reach():
    # Reach bound √(0.6² + 0.2²) + 1.2 + 1.2 = 3.0325 m from the base origin.
    with pytest.raises(InverseKinematicsError,
                       match=r"tip \(3.5, 0, 1.2\) m is out of reach: it is 3.7 m from the base "
                             r"origin, the arm reaches at most 3.032 m"):
        inverse_kinematics(ARM, [3.5, 0.0, 1.2], HAT_HOME)


def test_out_of_reach_found_by_the_solver():
    # 2.5 m from the shoulder (0.2, 0, 0.6) but inside the crude bound: the
    # closest point is the stretched arm pointing at it, shoulder + 2.4 m
    # along x: (2.6, 0, 0.6), 0.1 m away.
    with pytest.raises(InverseKinematicsError,
                       match=r"tip \(2.7, 0, 0.6\) m is out of reach from q_guess .*: the closest "
                             r"tip position found is \(2.6, 0, 0.6\) m, 0.1 m away") as info:
        inverse_kinematics(ARM, [2.7, 0.0, 0.6], HAT_HOME)
    assert info.value.residual == pytest.approx(0.1, abs=1e-6)


def test_not_converged_and_bad_arguments():
    with pytest.raises(InverseKinematicsError, match=r"did not converge to tip \(1.5, 0.3, 1\) m "
                                                     r"from q_guess .* in 2 iterations"):
        inverse_kinematics(ARM, [1.5, 0.3, 1.0], HAT_HOME, max_iter=2)
    with pytest.raises(ValueError, match=r"inverse_kinematics: q_guess must be 3 finite joint "
                                         r"values, got \[0.0, 1.0\]"):
        inverse_kinematics(ARM, [1.5, 0.3, 1.0], [0.0, 1.0])


def test_block_follows_a_moving_target():
    # A tip moving along a 0.3 m line: fkine of the block's q reproduces the
    # input (to the solver tolerance), staying on the elbow-up branch.
    d = Diagram("ik")
    d.add("tip", blocks.Ramp(slope=[0.0, 0.1, -0.05], initial_output=[1.88, 0.0, 1.2]))
    d.add("ik", InverseKinematics(arm=ARM, q_guess=HAT_HOME))
    d.connect("tip", "ik.tip")
    r = simulate(d.compile(), t_final=3.0, solver="rk4", dt=0.1)
    for tip, q in zip(r["tip.out"], r["ik.q"]):
        assert np.linalg.norm(ARM.fkine(q)[:3, 3] - tip) <= 1e-10
        np.testing.assert_allclose(q, closed_form_elbow_up(tip), atol=1e-9)


def test_block_bad_parameters():
    with pytest.raises(ParameterError, match=r"InverseKinematics: parameter 'q_guess' must have "
                                             r"3 values \(the arm's joints\), got 2"):
        InverseKinematics(arm=ARM, q_guess=[0.0, 1.0])
    with pytest.raises(ParameterError, match=r"InverseKinematics: parameter 'arm' expected a "
                                             r"SerialArm, got str"):
        InverseKinematics(arm="hat", q_guess=HAT_HOME)
