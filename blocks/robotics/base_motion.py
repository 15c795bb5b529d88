"""Ship (base) motion: the sea-state convention shared by every robotics model.

Inertial frame: x forward (bow), y to port, z up. Gravity is given in this frame.

Sea-state coordinates, in this order::

    [roll, pitch, yaw, heave, surge, sway]

roll, pitch, yaw are Z-Y-X Euler angles in rad; heave, surge, sway are displacements
in m of the ship's centre of motion along the inertial z, x, y axes. The ship frame is

    T_ship = Trans(x=surge, y=sway, z=heave) · Rz(yaw) · Ry(pitch) · Rx(roll),

so positive pitch is bow down and positive roll lowers the starboard side. The arm's
base frame is T_ship · T_mount. A sea-state signal has 18 numbers: the six
coordinates, then their six time derivatives, then their six second derivatives.
The angle rates are Euler-angle rates, NOT body angular velocity; `ship_motion`
converts them exactly.

Ship data in the marine NED convention (x forward, y starboard, z down) converts
with `ned_to_zup`: the two frames differ by a half turn about x, which flips heave,
sway, pitch and yaw and keeps surge and roll (exactly, for Z-Y-X angles too).
"""

from __future__ import annotations

import math

import numpy as np

from .products import matmul, matvec

SEA_COORDINATES = ("roll", "pitch", "yaw", "heave", "surge", "sway")
ROLL, PITCH, YAW, HEAVE, SURGE, SWAY = range(6)
SEA_SIZE = 18

# +1 keeps, -1 flips an entry when converting NED ship data to this z-up convention.
_NED_SIGNS = np.tile([1.0, -1.0, -1.0, -1.0, 1.0, -1.0], 3)


def as_sea(sea) -> np.ndarray:
    """The 18-number sea-state signal as a float array (None: ship at rest)."""
    if sea is None:
        return np.zeros(SEA_SIZE)
    s = np.asarray(sea, dtype=float).reshape(-1)
    if s.shape != (SEA_SIZE,):
        raise ValueError(f"sea state must have 18 numbers [6 coordinates, 6 rates, "
                         f"6 accelerations], got {s.size}")
    return s


def ned_to_zup(sea) -> np.ndarray:
    """Convert an 18-number sea state from NED (x fwd, y starboard, z down) to z-up.

    Flips heave, sway, pitch and yaw (their rates and accelerations too); keeps surge
    and roll. Applying it twice is the identity.
    """
    return as_sea(sea) * _NED_SIGNS


def rot_x(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array(((1.0, 0.0, 0.0), (0.0, c, -s), (0.0, s, c)))


def rot_y(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array(((c, 0.0, s), (0.0, 1.0, 0.0), (-s, 0.0, c)))


def rot_z(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array(((c, -s, 0.0), (s, c, 0.0), (0.0, 0.0, 1.0)))


def cross(a, b) -> np.ndarray:
    """a × b for 3-vectors (np.cross is ~10x slower on vectors this small)."""
    return np.array((a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                     a[0] * b[1] - a[1] * b[0]))


def ship_rotation(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """Rz(yaw)·Ry(pitch)·Rx(roll): ship axes expressed in the inertial frame."""
    return matmul(matmul(rot_z(yaw), rot_y(pitch)), rot_x(roll))


def ship_pose(sea) -> np.ndarray:
    """4×4 pose T_ship of the ship frame in the inertial frame."""
    s = as_sea(sea)
    T = np.eye(4)
    T[:3, :3] = ship_rotation(s[ROLL], s[PITCH], s[YAW])
    T[:3, 3] = (s[SURGE], s[SWAY], s[HEAVE])
    return T


def body_rates(angles, rates, accels) -> tuple[np.ndarray, np.ndarray]:
    """Ship angular velocity (rad/s) and acceleration (rad/s²) in ship axes.

    angles, rates, accels: (roll, pitch, yaw) Euler angles and their first and second
    time derivatives. Exact: omega = E(roll, pitch)·rates and its time derivative.
    """
    phi, th = angles[0], angles[1]
    dphi, dth, dpsi = rates[0], rates[1], rates[2]
    ddphi, ddth, ddpsi = accels[0], accels[1], accels[2]
    sf, cf, st, ct = math.sin(phi), math.cos(phi), math.sin(th), math.cos(th)
    w = np.array((dphi - dpsi * st,
                  dth * cf + dpsi * sf * ct,
                  -dth * sf + dpsi * cf * ct))
    dw = np.array((ddphi - ddpsi * st - dpsi * dth * ct,
                   ddth * cf - dth * dphi * sf + ddpsi * sf * ct
                   + dpsi * (dphi * cf * ct - dth * sf * st),
                   -ddth * sf - dth * dphi * cf + ddpsi * cf * ct
                   - dpsi * (dphi * sf * ct + dth * cf * st)))
    return w, dw


def ship_motion(sea) -> dict:
    """Kinematics of the ship frame from an 18-number sea state.

    Returns R (ship axes in inertial frame), p, v, a (position, velocity, acceleration
    of the ship's centre of motion, inertial axes, m, m/s, m/s²) and w, dw (angular
    velocity and acceleration in SHIP axes, rad/s, rad/s²).
    """
    s = as_sea(sea)
    w, dw = body_rates(s[0:3], s[6:9], s[12:15])
    xyz = [SURGE, SWAY, HEAVE]
    return {"R": ship_rotation(s[ROLL], s[PITCH], s[YAW]),
            "p": s[xyz].copy(), "v": s[[i + 6 for i in xyz]], "a": s[[i + 12 for i in xyz]],
            "w": w, "dw": dw}


def base_frame_motion(sea, mount: np.ndarray, gravity) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Motion of the arm's base frame (T_ship·T_mount), all in BASE-frame axes.

    Returns (w, dw, a0): angular velocity (rad/s), angular acceleration (rad/s²), and
    the base origin's inertial acceleration minus gravity (m/s²) — the usual
    Newton–Euler trick that makes gravity a base acceleration.
    """
    return base_axes_motion(as_sea(sea), np.asarray(mount, dtype=float),
                            np.asarray(gravity, dtype=float))


def base_axes_motion(s, mount, gravity):
    """base_frame_motion of an 18-number sea-state array s, a 4×4 mount and a gravity
    3-vector (m/s², inertial frame): a kernel helper, plain numpy that numba compiles."""
    w, dw = body_rates(s[0:3], s[6:9], s[12:15])
    a = np.array((s[12 + SURGE], s[12 + SWAY], s[12 + HEAVE]))   # inertial x, y, z
    Rm, tm = mount[:3, :3], mount[:3, 3]
    a_ship = matvec(ship_rotation(s[ROLL], s[PITCH], s[YAW]).T, a - gravity)
    a_origin = a_ship + cross(dw, tm) + cross(w, cross(w, tm))
    return matvec(Rm.T, w), matvec(Rm.T, dw), matvec(Rm.T, a_origin)
