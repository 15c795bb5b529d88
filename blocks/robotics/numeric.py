"""Numeric dynamics of a serial arm: recursive Newton–Euler and composite rigid body.

Everything is resolved in BASE-frame axes. A moving base enters the Newton–Euler
forward pass as the base frame's angular velocity and acceleration and its origin's
acceleration (minus gravity), converted exactly from the 18-number sea state by
`base_motion.base_axes_motion`. Plain numpy, no derivation time; the reference the
symbolic path is checked against.

The work is done by module-level functions over the arm's numbers as arrays (`arm`:
the tuple of `arm_arrays`), which numba compiles: ManipulatorDynamics' kernels for a
numeric arm call them (block contract point 11), and so do NumericDynamics' methods,
so both modes run one implementation. The frames and the Jacobian are
numeric_kinematics.py's.
"""

from __future__ import annotations

import numpy as np

from blocks._jit import jitable

from .base_motion import base_axes_motion, base_frame_motion, cross
from .kinematics import spd_solve
from .numeric_kinematics import dh_frames, dh_jacobian, dh_table
from .products import dot, matmul, matvec, vecmat

_ZERO3 = np.zeros(3)


def _vec(x, n: int, name: str) -> np.ndarray:
    v = np.asarray(x, dtype=float).reshape(-1)
    if v.size != n:
        raise ValueError(f"SerialArm: {name} must have {n} numbers, got {v.size}")
    return v


def _wrench(f_ext):
    if f_ext is None:
        return _ZERO3      # no wrench: Jᵀ·0 adds exact zeros
    f = np.asarray(f_ext, dtype=float).reshape(-1)
    if f.size not in (3, 6):
        raise ValueError(f"SerialArm: f_ext must have 3 (force) or 6 (force, moment) numbers, "
                         f"got {f.size}")
    return f


def arm_arrays(arm) -> tuple:
    """The arm's numbers as the functions below take them: (DH table n×6 (see
    dh_frames), tool pose 4×4, link masses n (kg), centres of mass n×3 (m, link
    frames), inertias about them n×3×3 (kg·m², link axes), payload mass (kg), payload
    inertia about the tool point 3×3 (kg·m², tool axes), mount 4×4, gravity 3 (m/s²,
    inertial frame))."""
    links = arm.links
    return (dh_table(arm), np.array(arm.tool, dtype=float),
            np.array([link.mass for link in links], dtype=float),
            np.array([link.com for link in links], dtype=float),
            np.array([link.inertia for link in links], dtype=float),
            float(arm.payload.mass), np.array(arm.payload.inertia, dtype=float),
            np.array(arm.mount, dtype=float), np.array(arm.gravity, dtype=float))


@jitable
def has_payload(arm) -> bool:
    return arm[5] > 0 or bool(np.any(arm[6] != 0.0))


@jitable
def spatial_inertia(m, c, Ic):
    """6×6 inertia about the base origin for motion vectors [w; v_origin]."""
    C = np.array(((0.0, -c[2], c[1]), (c[2], 0.0, -c[0]), (-c[1], c[0], 0.0)))
    out = np.empty((6, 6))
    out[:3, :3] = Ic + matmul(m * C, C.T)
    out[:3, 3:] = m * C
    out[3:, :3] = m * C.T
    out[3:, 3:] = m * np.eye(3)
    return out


@jitable
def rnea(arm, Ts, qd, qdd, base):
    """Joint forces for (q̇, q̈) at the frames Ts of q (dh_frames), base = (w0, dw0,
    a0 - g) in base axes.

    Returns (tau, a_tool): a_tool is the tool point's inertial acceleration minus
    gravity, base axes (m/s²).
    """
    dh, mass, com, inertia, mp, Ip_tool = arm[0], arm[2], arm[3], arm[4], arm[5], arm[6]
    w, dw, a = base
    n = qd.size
    F, N, P = np.empty((n, 3)), np.empty((n, 3)), np.empty((n, 3))
    # per link: inertial force, moment about COM, COM position
    for i in range(n):
        z, o_prev = Ts[i, :3, 2], Ts[i, :3, 3]
        T = Ts[i + 1]
        r = T[:3, 3] - o_prev
        if dh[i, 5] != 0.0:
            dw = dw + qdd[i] * z + qd[i] * cross(w, z)
            w = w + qd[i] * z
            a = a + cross(dw, r) + cross(w, cross(w, r))
        else:
            a = (a + cross(dw, r) + cross(w, cross(w, r))
                 + 2.0 * qd[i] * cross(w, z) + qdd[i] * z)
        R = T[:3, :3]
        c = matvec(R, com[i])
        ac = a + cross(dw, c) + cross(w, cross(w, c))
        Iw = matmul(matmul(R, inertia[i]), R.T)
        F[i] = mass[i] * ac
        N[i] = matvec(Iw, dw) + cross(w, matvec(Iw, w))
        P[i] = T[:3, 3] + c
    Tt = Ts[n + 1]
    ct = Tt[:3, 3] - Ts[n, :3, 3]
    a_tool = a + cross(dw, ct) + cross(w, cross(w, ct))
    if has_payload(arm):
        Ip = matmul(matmul(Tt[:3, :3], Ip_tool), Tt[:3, :3].T)
        Fp = mp * a_tool
        Np = matvec(Ip, dw) + cross(w, matvec(Ip, w))
        # Fold the payload into the last link: same force, moment about its COM.
        N[n - 1] = N[n - 1] + Np + cross(Tt[:3, 3] - P[n - 1], Fp)
        F[n - 1] = F[n - 1] + Fp
    tau = np.empty(n)
    f = np.zeros(3)
    m = np.zeros(3)  # moment about the origin of frame i+1
    for i in range(n - 1, -1, -1):
        o_prev, o = Ts[i, :3, 3], Ts[i + 1, :3, 3]
        m = m + cross(o - o_prev, f) + N[i] + cross(P[i] - o_prev, F[i])
        f = f + F[i]
        z = Ts[i, :3, 2]
        tau[i] = dot(m, z) if dh[i, 5] != 0.0 else dot(f, z)
    return tau, a_tool


@jitable
def mass_matrix(arm, Ts):
    """The n×n joint-space mass matrix at the frames Ts (composite rigid body)."""
    dh, mass, com, inertia, mp, Ip_tool = arm[0], arm[2], arm[3], arm[4], arm[5], arm[6]
    n = dh.shape[0]
    Ic = np.empty((n, 6, 6))
    acc = np.zeros((6, 6))
    for i in range(n - 1, -1, -1):
        T = Ts[i + 1]
        R = T[:3, :3]
        acc = acc + spatial_inertia(mass[i], T[:3, 3] + matvec(R, com[i]),
                                     matmul(matmul(R, inertia[i]), R.T))
        if i == n - 1 and has_payload(arm):
            Rt = Ts[n + 1, :3, :3]
            acc = acc + spatial_inertia(mp, Ts[n + 1, :3, 3], matmul(matmul(Rt, Ip_tool), Rt.T))
        Ic[i] = acc
    S = np.zeros((6, n))
    for i in range(n):
        z, o = Ts[i, :3, 2], Ts[i, :3, 3]
        if dh[i, 5] != 0.0:
            S[:3, i] = z
            S[3:, i] = cross(o, z)
        else:
            S[3:, i] = z
    M = np.empty((n, n))
    for i in range(n):
        for j in range(i, n):
            M[i, j] = M[j, i] = dot(vecmat(S[:, i], Ic[j]), S[:, j])
    return M


@jitable
def generalized_force(J, f_ext):
    """Jᵀ·f_ext for a tool force (3, N) or wrench (6, N and N·m), base axes."""
    out = matvec(J[:3].T, f_ext[:3])
    if f_ext.size == 6:
        out = out + matvec(J[3:].T, f_ext[3:])
    return out


@jitable
def sea_base(arm, sea):
    """(w0, dw0, a0 - g) of the base frame, base axes, from an 18-number sea state."""
    return base_axes_motion(sea, arm[7], arm[8])


@jitable
def forward_with_load(arm, q, qd, tau, base, f_ext):
    """(q̈, load force) from one evaluation; load = m_p (g - a_p), base axes (N)."""
    Ts = dh_frames(arm[0], arm[1], q)
    J = dh_jacobian(arm[0], Ts)
    bias, a0 = rnea(arm, Ts, qd, np.zeros(q.size), base)
    rhs = tau - bias + generalized_force(J, f_ext)
    qdd = spd_solve(mass_matrix(arm, Ts), rhs)
    # The tool acceleration is affine in q̈: a = a(q̈=0) + Jv q̈.
    return qdd, -arm[5] * (a0 + matvec(J[:3], qdd))


class NumericDynamics:
    """Dynamics of a `SerialArm` by RNEA (τ) and CRBA (M); all arrays in base axes."""

    def __init__(self, arm):
        self.arm = arm
        self.n = arm.n
        self.arrays = arm_arrays(arm)
        self.dh, self.tool = self.arrays[0], self.arrays[1]
        self.g_still = arm.mount[:3, :3].T @ self.arrays[8]  # gravity in base axes, at rest
        self.mp = arm.payload.mass

    # --- kinematics -------------------------------------------------------
    def frames(self, q) -> np.ndarray:
        """[T_00, T_01, ..., T_0n, T_0tool]: frames in the base frame ((n+2)×4×4)."""
        return dh_frames(self.dh, self.tool, q)

    def fkine(self, q) -> np.ndarray:
        return self.frames(_vec(q, self.n, "q"))[-1]

    def jacobian(self, q, frames=None) -> np.ndarray:
        """6×n geometric Jacobian [v; w] of the tool point, base axes."""
        Ts = self.frames(_vec(q, self.n, "q")) if frames is None else frames
        return dh_jacobian(self.dh, Ts)

    def _base(self, sea):
        if sea is None:
            return _ZERO3, _ZERO3, -self.g_still
        return base_frame_motion(sea, self.arrays[7], self.arrays[8])

    def rnea(self, q, qd, qdd, base, frames=None):
        """Joint forces and the tool's acceleration (see `rnea`)."""
        Ts = self.frames(q) if frames is None else frames
        return rnea(self.arrays, Ts, qd, qdd, base)

    def mass_matrix(self, q, frames=None) -> np.ndarray:
        Ts = self.frames(_vec(q, self.n, "q")) if frames is None else frames
        return mass_matrix(self.arrays, Ts)

    # --- the SerialArm API ---------------------------------------------------
    def coriolis(self, q, qd):
        n = self.n
        return self.rnea(_vec(q, n, "q"), _vec(qd, n, "qd"), np.zeros(n),
                         (_ZERO3, _ZERO3, _ZERO3))[0]

    def gravity_load(self, q):
        z = np.zeros(self.n)
        return self.rnea(_vec(q, self.n, "q"), z, z, (_ZERO3, _ZERO3, -self.g_still))[0]

    def forward_dynamics(self, q, qd, tau, sea, f_ext):
        return self.forward_with_load(q, qd, tau, sea, f_ext)[0]

    def inverse_dynamics(self, q, qd, qdd, sea, f_ext):
        n, f_ext = self.n, _wrench(f_ext)
        q, qd, qdd = _vec(q, n, "q"), _vec(qd, n, "qd"), _vec(qdd, n, "qdd")
        Ts = self.frames(q)
        tau, _ = self.rnea(q, qd, qdd, self._base(sea), Ts)
        return tau - generalized_force(self.jacobian(q, Ts), f_ext)

    def forward_with_load(self, q, qd, tau, sea, f_ext):
        """(q̈, load force) from one evaluation; load = m_p (g - a_p), base axes."""
        n = self.n
        return forward_with_load(self.arrays, _vec(q, n, "q"), _vec(qd, n, "qd"),
                                 _vec(tau, n, "tau"), self._base(sea), _wrench(f_ext))

    def load_force(self, q, qd, qdd, sea):
        n = self.n
        _, a = self.rnea(_vec(q, n, "q"), _vec(qd, n, "qd"), _vec(qdd, n, "qdd"), self._base(sea))
        return -self.mp * a

    def tip_velocity(self, q, qd):
        return self.jacobian(q)[:3] @ _vec(qd, self.n, "qd")
