"""The chapter's 1-DOF check (Handbook ch. 21, section 21.4.2, Fig. 21.12, Eq. 21.12).

A massless link of length L carries a mass M with rotary inertia Iz at its tip; one
revolute joint with torque tau; the platform moves in surge, heave and pitch. The
chapter works in its X-Y plane; in our convention that plane is x-z (surge, heave)
with pitch about +y (positive pitch = bow down). The joint axis is the ship's +y
axis (mount rotation Rx(-90°)), so q and pitch turn the same way, and q = 0 points
the link along the ship's x axis.

Hand derivation (Lagrange on paper), with phi = pitch + q the link's absolute angle,
pivot at (x0, z0) in the ship frame, r_o = Ry(pitch)·(x0, z0) in the x-z plane:

    tip   P = (xs, zs) + r_o + L (cos phi, -sin phi)
    T = ½ M |Ṗ|² + ½ Iz phī²,   V = M g P_z
    d/dt ∂T/∂q̇ - ∂T/∂q = M P̈·∂P/∂q + Iz phi_dd,   ∂P/∂q = L (-sin phi, -cos phi)
    M P̈·∂P/∂q = M L² phi_dd - M L (a_ox sin phi + a_oz cos phi)
    ∂V/∂q = -M g L cos phi

    =>  q̈ = [tau + M g L cos phi + M L (a_ox sin phi + a_oz cos phi)] / (M L² + Iz) - pitch_dd

with the pivot acceleration (chain rule on r_o):

    a_ox = xs_dd + pitch_dd (-x0 s + z0 c) - pitch_d² ( x0 c + z0 s)
    a_oz = zs_dd + pitch_dd (-x0 c - z0 s) - pitch_d² (-x0 s + z0 c),   c, s = cos, sin(pitch)
"""

import math

import numpy as np
import pytest

from blocks.robotics import Link, SerialArm
from blocks.robotics.base_motion import rot_x

L, M, IZ, G = 1.3, 7.5, 0.42, 9.81


def hand_qdd(q, qd, tau, sea, x0, z0):
    """The closed form above; sea uses [roll, pitch, yaw, heave, surge, sway] + rates + accs."""
    th, th_d, th_dd = sea[1], sea[7], sea[13]
    xs_dd, zs_dd = sea[16], sea[15]
    c, s = math.cos(th), math.sin(th)
    a_ox = xs_dd + th_dd * (-x0 * s + z0 * c) - th_d**2 * (x0 * c + z0 * s)
    a_oz = zs_dd + th_dd * (-x0 * c - z0 * s) - th_d**2 * (-x0 * s + z0 * c)
    phi = th + q
    return ((tau + M * G * L * math.cos(phi) + M * L * (a_ox * math.sin(phi) + a_oz * math.cos(phi)))
            / (M * L**2 + IZ) - th_dd)


def one_dof_arm(method, x0, z0):
    mount = np.eye(4)
    mount[:3, :3] = rot_x(-math.pi / 2)  # base z = ship +y
    mount[:3, 3] = (x0, 0.0, z0)
    link = Link(a=L, alpha=0.0, d=0.0, mass=M, com=(0, 0, 0), inertia=np.diag([0.0, 0.0, IZ]))
    return SerialArm([link], gravity=(0, 0, -G), mount=mount, method=method)


def surge_heave_pitch(rng):
    """Random sea state with only surge, heave, pitch (displacements, rates, accelerations)."""
    sea = np.zeros(18)
    for k in (1, 3, 4):  # pitch, heave, surge
        sea[k], sea[k + 6], sea[k + 12] = rng.normal(0, [0.3, 1.0, 2.0])
    return sea


@pytest.mark.parametrize("method", ["numeric", "symbolic"])
@pytest.mark.parametrize("x0, z0", [(0.0, 0.0), (5.0, 3.0), (-2.0, 1.5)])
def test_forward_dynamics_matches_hand_derivation(method, x0, z0, rng):
    arm = one_dof_arm(method, x0, z0)
    for _ in range(20):
        q, qd, tau = rng.normal(0, [1.5, 2.0, 50.0])
        sea = surge_heave_pitch(rng)
        got = arm.forward_dynamics([q], [qd], [tau], sea)[0]
        want = hand_qdd(q, qd, tau, sea, x0, z0)
        assert got == pytest.approx(want, rel=1e-10, abs=1e-10)


@pytest.mark.parametrize("method", ["numeric", "symbolic"])
def test_offset_pivot_feels_pitch_rate(method):
    # Only a pitch rate, pivot 5 m forward: the centripetal term M L (-pitch_d² ...)
    # must appear (it is zero with the pivot on the centre of motion).
    arm_c, arm_o = one_dof_arm(method, 0.0, 0.0), one_dof_arm(method, 5.0, 0.0)
    sea = np.zeros(18)
    sea[7] = 0.5  # pitch rate, rad/s
    still = arm_c.forward_dynamics([0.3], [0.0], [0.0], sea)[0]
    offset = arm_o.forward_dynamics([0.3], [0.0], [0.0], sea)[0]
    assert offset - still == pytest.approx(
        hand_qdd(0.3, 0, 0, sea, 5.0, 0.0) - hand_qdd(0.3, 0, 0, sea, 0.0, 0.0), rel=1e-12)
    assert abs(offset - still) > 0.1
