"""Base motion: the sea-state convention, the Euler-rate conversion, and the moving-base
dynamics against an independent Lagrangian.

The reference Lagrangian here shares no code with the library: its own DH and ship
transforms (written from the documented convention), positions and rotations
differentiated by complex step (exact to rounding), ∂T/∂q̇ by polarization (exact:
T is quadratic in the velocities), d/dt and ∂T/∂q by 5-point finite differences.
"""

import math

import numpy as np
import pytest

from blocks.robotics import ned_to_zup, ship_pose, ship_rotation
from blocks.robotics.base_motion import base_frame_motion, body_rates, rot_x


def d5(f, x, h):
    """5-point central difference f'(x), error O(h^4)."""
    return (-f(x + 2 * h) + 8 * f(x + h) - 8 * f(x - h) + f(x - 2 * h)) / (12 * h)


# --- the convention -------------------------------------------------------------
def test_sign_conventions():
    x, y, z = np.eye(3)
    assert (ship_rotation(0, 0.1, 0) @ x)[2] < 0   # positive pitch: bow down
    assert (ship_rotation(0.1, 0, 0) @ y)[2] > 0   # positive roll: port side up
    assert (ship_rotation(0, 0, 0.1) @ x)[1] > 0   # positive yaw: bow to port
    sea = np.zeros(18)
    sea[3:6] = (0.5, 2.0, -1.0)  # heave, surge, sway
    assert ship_pose(sea)[:3, 3] == pytest.approx([2.0, -1.0, 0.5])


def test_ship_pose_is_trans_then_z_y_x():
    # T_ship = Trans(surge, sway, heave)·Rz(yaw)·Ry(pitch)·Rx(roll) (documented formula)
    r, p, y = 0.3, -0.2, 1.1
    c, s = math.cos, math.sin
    Rz = np.array([[c(y), -s(y), 0], [s(y), c(y), 0], [0, 0, 1]])
    Ry = np.array([[c(p), 0, s(p)], [0, 1, 0], [-s(p), 0, c(p)]])
    Rx = np.array([[1, 0, 0], [0, c(r), -s(r)], [0, s(r), c(r)]])
    sea = np.zeros(18)
    sea[:6] = (r, p, y, 0.7, -0.4, 0.9)
    T = ship_pose(sea)
    assert T[:3, :3] == pytest.approx(Rz @ Ry @ Rx, abs=1e-15)
    assert T[:3, 3] == pytest.approx([-0.4, 0.9, 0.7])


def test_ned_to_zup_flips_exactly_heave_sway_pitch_yaw():
    sea = np.arange(1.0, 19.0)
    out = ned_to_zup(sea)
    flipped = {1, 2, 3, 5}  # pitch, yaw, heave, sway
    for i in range(18):
        assert out[i] == (-sea[i] if i % 6 in flipped else sea[i])
    assert ned_to_zup(out) == pytest.approx(sea)


def test_ned_to_zup_is_a_half_turn_about_x():
    # NED and z-up axes differ by Rx(pi): R_zup = Rx(pi)·R_ned·Rx(pi), p_zup = Rx(pi)·p_ned.
    rng = np.random.default_rng(7)
    ned = rng.normal(0, 0.5, 18)
    zup = ned_to_zup(ned)
    F = rot_x(math.pi)
    assert ship_rotation(*zup[:3]) == pytest.approx(F @ ship_rotation(*ned[:3]) @ F, abs=1e-14)
    pos_ned = ned[[4, 5, 3]]  # surge, sway, heave (down)
    assert ship_pose(zup)[:3, 3] == pytest.approx(F @ pos_ned, abs=1e-14)


# --- Euler rates -> angular velocity ----------------------------------------------
def angles_at(t):
    return np.array([0.3 * math.sin(0.9 * t), 0.4 * math.sin(1.3 * t + 1), 0.8 * math.sin(0.7 * t + 2)])


def test_body_rates_match_finite_differences_of_the_rotation():
    t, h = 0.37, 1e-3
    ang = angles_at(t)
    rates = d5(angles_at, t, h)
    accels = d5(lambda s: d5(angles_at, s, h), t, h)
    w, dw = body_rates(ang, rates, accels)
    R = ship_rotation(*ang)
    W = R.T @ d5(lambda s: ship_rotation(*angles_at(s)), t, h)  # [ω]x in ship axes
    assert w == pytest.approx([W[2, 1], W[0, 2], W[1, 0]], abs=1e-9)

    def w_at(s):
        return body_rates(angles_at(s), d5(angles_at, s, h), np.zeros(3))[0]
    assert dw == pytest.approx(d5(w_at, t, h), abs=1e-7)


def test_base_motion_matches_finite_differences_of_the_base_pose():
    rng = np.random.default_rng(3)
    amp, freq, phase = rng.uniform(0.1, 1.0, 6), rng.uniform(0.5, 1.5, 6), rng.uniform(0, 6, 6)

    def six(t):
        return amp * np.sin(freq * t + phase)

    def sea(t):
        return np.concatenate([six(t), amp * freq * np.cos(freq * t + phase),
                               -amp * freq**2 * np.sin(freq * t + phase)])
    mount = np.eye(4)
    mount[:3, :3] = rot_x(0.4)
    mount[:3, 3] = (5.0, 1.0, 3.0)
    g = np.array([0, 0, -9.81])
    t, h = 0.8, 1e-3

    def base(s):
        return ship_pose(sea(s)) @ mount
    w, dw, a0 = base_frame_motion(sea(t), mount, g)
    Rb = base(t)[:3, :3]
    W = Rb.T @ d5(lambda s: base(s)[:3, :3], t, h)
    assert w == pytest.approx([W[2, 1], W[0, 2], W[1, 0]], abs=1e-9)
    acc = d5(lambda s: d5(lambda u: base(u)[:3, 3], s, h), t, h)
    assert a0 == pytest.approx(Rb.T @ (acc - g), abs=1e-7)

    def w_inertial(s):
        return base(s)[:3, :3] @ base_frame_motion(sea(s), mount, g)[0]
    assert Rb @ dw == pytest.approx(d5(w_inertial, t, h), abs=1e-7)


# --- moving-base dynamics vs an independent Lagrangian ---------------------------
def _dh(a, alpha, d, theta):
    ct, st, ca, sa = np.cos(theta), np.sin(theta), np.cos(alpha), np.sin(alpha)
    return np.array([[ct, -st * ca, st * sa, a * ct], [st, ct * ca, -ct * sa, a * st],
                     [0 * ct, sa + 0 * ct, ca + 0 * ct, d + 0 * ct], [0 * ct, 0 * ct, 0 * ct, 1 + 0 * ct]])


def _ship(s):
    roll, pitch, yaw, heave, surge, sway = s
    c, si = np.cos, np.sin
    z = 0 * roll
    Rz = np.array([[c(yaw), -si(yaw), z], [si(yaw), c(yaw), z], [z, z, z + 1]])
    Ry = np.array([[c(pitch), z, si(pitch)], [z, z + 1, z], [-si(pitch), z, c(pitch)]])
    Rx = np.array([[z + 1, z, z], [z, c(roll), -si(roll)], [z, si(roll), c(roll)]])
    T = np.eye(4, dtype=complex)
    T[:3, :3] = Rz @ Ry @ Rx
    T[:3, 3] = (surge, sway, heave)
    return T


class Lagrangian:
    """T(q, q̇, s, ṡ) and V(q, s) of an arm on the ship, from forward kinematics only."""

    def __init__(self, arm):
        self.arm, self.n = arm, arm.n

    def bodies(self, x):
        """[(m, p, R, I_body)] in the inertial frame at combined coordinates x = [q; s]."""
        arm, n = self.arm, self.n
        T = _ship(x[n:]) @ arm.mount
        out = []
        for link, qi in zip(arm.links, x[:n]):
            theta, d = (qi + link.offset, link.d) if link.revolute else (link.offset, qi + link.d)
            T = T @ _dh(link.a, link.alpha, d, theta)
            out.append((link.mass, T[:3, :3] @ link.com + T[:3, 3], T[:3, :3], link.inertia))
        Tt = T @ arm.tool
        out.append((arm.payload.mass, Tt[:3, 3], Tt[:3, :3], arm.payload.inertia))
        return out

    def kinematics(self, x):
        """Per body: m, p, ∂p/∂x (3×N), R, ∂R/∂x (N×3×3), I — complex step, h = 1e-30."""
        N, h = x.size, 1e-30
        base = self.bodies(x.astype(complex))
        steps = [self.bodies(x + 1j * h * e) for e in np.eye(N)]
        out = []
        for b, (m, p, R, I) in enumerate(base):
            dp = np.array([steps[j][b][1].imag / h for j in range(N)]).T
            dR = np.array([steps[j][b][2].imag / h for j in range(N)])
            out.append((m, p.real, dp, R.real, dR, I))
        return out

    def T(self, kin, xd):
        total = 0.0
        for m, p, dp, R, dR, I in kin:
            v = dp @ xd
            W = np.tensordot(xd, dR, axes=1) @ R.T
            w = np.array([W[2, 1], W[0, 2], W[1, 0]])
            total += 0.5 * m * v @ v + 0.5 * w @ (R @ I @ R.T) @ w
        return total

    def V(self, x):
        g = self.arm.gravity
        return -sum(m * g @ p for m, p, *_ in self.bodies(x))

    def dT_dqd(self, x, xd):
        kin = self.kinematics(x)
        return np.array([0.5 * (self.T(kin, xd + e) - self.T(kin, xd - e))  # exact: quadratic
                         for e in np.eye(x.size)[: self.n]])

    def tau(self, traj, t, h=1e-3, hq=1e-4):
        """τ = d/dt ∂T/∂q̇ - ∂T/∂q + ∂V/∂q along traj(t) -> (x, ẋ)."""
        n = self.n
        ddt = d5(lambda s: self.dT_dqd(*traj(s)), t, h)
        x, xd = traj(t)
        dTdq = np.array([d5(lambda u: self.T(self.kinematics(x + u * e), xd), 0.0, hq)
                         for e in np.eye(x.size)[:n]])
        dVdq = np.array([self.V(x + 1e-30j * e).imag / 1e-30 for e in np.eye(x.size)[:n]])
        return ddt - dTdq + dVdq


def trajectory(rng, n):
    q0, qd0, qdd0 = rng.normal(0, 0.8, (3, n))
    amp = np.concatenate([rng.uniform(0.05, 0.2, 3), rng.uniform(0.5, 2.0, 3)])
    freq, phase = rng.uniform(0.6, 1.6, 6), rng.uniform(0, 6, 6)

    def traj(t):
        q = q0 + qd0 * t + 0.5 * qdd0 * t**2
        s = amp * np.sin(freq * t + phase)
        return np.concatenate([q, s]), np.concatenate([qd0 + qdd0 * t, amp * freq * np.cos(freq * t + phase)])

    def sea(t):
        return np.concatenate([amp * np.sin(freq * t + phase), amp * freq * np.cos(freq * t + phase),
                               -amp * freq**2 * np.sin(freq * t + phase)])
    return traj, sea, qdd0


@pytest.mark.parametrize("method", ["numeric", "symbolic"])
def test_moving_base_inverse_dynamics_matches_independent_lagrangian(method, rng, hat_pair):
    arm = hat_pair[0] if method == "symbolic" else hat_pair[1]  # pivot 5 m fwd, 3 m up
    lag = Lagrangian(arm)
    for _ in range(3):
        traj, sea, qdd = trajectory(rng, arm.n)
        t = rng.uniform(0, 5)
        x, xd = traj(t)
        want = lag.tau(traj, t)
        got = arm.inverse_dynamics(x[:3], xd[:3], qdd, sea(t))
        assert np.abs(got - want).max() < 1e-7 * np.abs(want).max()
        # ... and the base terms matter: the still-base torque is far off.
        assert np.abs(arm.inverse_dynamics(x[:3], xd[:3], qdd) - want).max() > 1e-3 * np.abs(want).max()


def test_pitch_rate_alone_loads_an_offset_arm(hat_pair):
    # Centripetal base terms: constant pitch rate, level deck, arm 5 m forward. The
    # Lagrangian reference sees the same torques as the library.
    arm = hat_pair[1]
    lag = Lagrangian(arm)
    q = np.radians([10.0, 61.64, -83.97])

    def traj(t):
        return np.concatenate([q, [0, 0.3 * t, 0, 0, 0, 0]]), np.concatenate([np.zeros(3), [0, 0.3, 0, 0, 0, 0]])
    sea = np.zeros(18)
    sea[7] = 0.3
    want = lag.tau(traj, 0.0)
    assert arm.inverse_dynamics(q, np.zeros(3), np.zeros(3), sea) == pytest.approx(want, rel=1e-7)
    assert np.abs(want - arm.gravity_load(q)).max() > 10.0  # N·m: the pitch rate matters
