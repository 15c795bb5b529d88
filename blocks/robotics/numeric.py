"""Numeric dynamics of a serial arm: recursive Newton–Euler and composite rigid body.

Everything is resolved in BASE-frame axes. A moving base enters the Newton–Euler
forward pass as the base frame's angular velocity and acceleration and its origin's
acceleration (minus gravity), converted exactly from the 18-number sea state by
`base_motion.base_frame_motion`. Plain numpy, no derivation time; the reference the
symbolic path is checked against.
"""

from __future__ import annotations

import numpy as np

from .base_motion import base_frame_motion

_ZERO3 = np.zeros(3)


def _cross(a, b) -> np.ndarray:
    """a × b for 3-vectors (np.cross is ~10x slower on vectors this small)."""
    a0, a1, a2 = a
    b0, b1, b2 = b
    return np.array([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0])


def _vec(x, n: int, name: str) -> np.ndarray:
    v = np.asarray(x, dtype=float).reshape(-1)
    if v.size != n:
        raise ValueError(f"SerialArm: {name} must have {n} numbers, got {v.size}")
    return v


def _wrench(f_ext):
    if f_ext is None:
        return None
    f = np.asarray(f_ext, dtype=float).reshape(-1)
    if f.size not in (3, 6):
        raise ValueError(f"SerialArm: f_ext must have 3 (force) or 6 (force, moment) numbers, "
                         f"got {f.size}")
    return f


def _spatial_inertia(m: float, c: np.ndarray, Ic: np.ndarray) -> np.ndarray:
    """6×6 inertia about the base origin for motion vectors [w; v_origin]."""
    C = np.array([[0.0, -c[2], c[1]], [c[2], 0.0, -c[0]], [-c[1], c[0], 0.0]])
    out = np.empty((6, 6))
    out[:3, :3] = Ic + m * C @ C.T
    out[:3, 3:] = m * C
    out[3:, :3] = m * C.T
    out[3:, 3:] = m * np.eye(3)
    return out


class NumericDynamics:
    """Dynamics of a `SerialArm` by RNEA (τ) and CRBA (M); all arrays in base axes."""

    def __init__(self, arm):
        self.arm = arm
        self.n = arm.n
        self.links = arm.links
        self.tool = arm.tool
        self.mount = arm.mount
        self.g = np.asarray(arm.gravity, dtype=float)
        self.g_still = self.mount[:3, :3].T @ self.g  # gravity in base axes, ship at rest
        self.mp = arm.payload.mass
        self.Ip_tool = arm.payload.inertia

    # --- kinematics -------------------------------------------------------
    def frames(self, q) -> list[np.ndarray]:
        """[T_00, T_01, ..., T_0n, T_0tool]: frames in the base frame."""
        T = np.eye(4)
        out = [T]
        for link, qi in zip(self.links, q):
            T = T @ link.transform(qi)
            out.append(T)
        out.append(T @ self.tool)
        return out

    def fkine(self, q) -> np.ndarray:
        return self.frames(_vec(q, self.n, "q"))[-1]

    def jacobian(self, q, frames=None) -> np.ndarray:
        """6×n geometric Jacobian [v; w] of the tool point, base axes."""
        Ts = self.frames(_vec(q, self.n, "q")) if frames is None else frames
        p = Ts[-1][:3, 3]
        J = np.zeros((6, self.n))
        for i, link in enumerate(self.links):
            z, o = Ts[i][:3, 2], Ts[i][:3, 3]
            if link.revolute:
                J[:3, i] = _cross(z, p - o)
                J[3:, i] = z
            else:
                J[:3, i] = z
        return J

    def _base(self, sea):
        if sea is None:
            return _ZERO3, _ZERO3, -self.g_still
        return base_frame_motion(sea, self.mount, self.g)

    # --- recursive Newton–Euler --------------------------------------------
    def rnea(self, q, qd, qdd, base, frames=None):
        """Joint forces for (q, q̇, q̈) with base = (w0, dw0, a0 - g) in base axes.

        Returns (tau, a_tool): a_tool is the tool point's inertial acceleration minus
        gravity, base axes (m/s²).
        """
        Ts = self.frames(q) if frames is None else frames
        w, dw, a = base
        n = self.n
        F, N, P = [], [], []  # per link: inertial force, moment about COM, COM position
        for i, link in enumerate(self.links):
            z, o_prev = Ts[i][:3, 2], Ts[i][:3, 3]
            T = Ts[i + 1]
            r = T[:3, 3] - o_prev
            if link.revolute:
                dw = dw + qdd[i] * z + qd[i] * _cross(w, z)
                w = w + qd[i] * z
                a = a + _cross(dw, r) + _cross(w, _cross(w, r))
            else:
                a = (a + _cross(dw, r) + _cross(w, _cross(w, r))
                     + 2.0 * qd[i] * _cross(w, z) + qdd[i] * z)
            R = T[:3, :3]
            c = R @ link.com
            ac = a + _cross(dw, c) + _cross(w, _cross(w, c))
            Iw = R @ link.inertia @ R.T
            F.append(link.mass * ac)
            N.append(Iw @ dw + _cross(w, Iw @ w))
            P.append(T[:3, 3] + c)
        Tt = Ts[-1]
        ct = Tt[:3, 3] - Ts[n][:3, 3]
        a_tool = a + _cross(dw, ct) + _cross(w, _cross(w, ct))
        if self.mp > 0 or np.any(self.Ip_tool):
            Ip = Tt[:3, :3] @ self.Ip_tool @ Tt[:3, :3].T
            Fp = self.mp * a_tool
            Np = Ip @ dw + _cross(w, Ip @ w)
            # Fold the payload into the last link: same force, moment about its COM.
            N[-1] = N[-1] + Np + _cross(Tt[:3, 3] - P[-1], Fp)
            F[-1] = F[-1] + Fp
        tau = np.empty(n)
        f = np.zeros(3)
        m = np.zeros(3)  # moment about the origin of frame i+1
        for i in range(n - 1, -1, -1):
            o_prev, o = Ts[i][:3, 3], Ts[i + 1][:3, 3]
            m = m + _cross(o - o_prev, f) + N[i] + _cross(P[i] - o_prev, F[i])
            f = f + F[i]
            z = Ts[i][:3, 2]
            tau[i] = m @ z if self.links[i].revolute else f @ z
        return tau, a_tool

    # --- composite rigid body ------------------------------------------------
    def mass_matrix(self, q, frames=None) -> np.ndarray:
        Ts = self.frames(_vec(q, self.n, "q")) if frames is None else frames
        n = self.n
        Ic = [None] * n
        acc = np.zeros((6, 6))
        for i in range(n - 1, -1, -1):
            link, T = self.links[i], Ts[i + 1]
            R = T[:3, :3]
            acc = acc + _spatial_inertia(link.mass, T[:3, 3] + R @ link.com,
                                         R @ link.inertia @ R.T)
            if i == n - 1 and (self.mp > 0 or np.any(self.Ip_tool)):
                Rt = Ts[-1][:3, :3]
                acc = acc + _spatial_inertia(self.mp, Ts[-1][:3, 3], Rt @ self.Ip_tool @ Rt.T)
            Ic[i] = acc
        S = np.zeros((6, n))
        for i, link in enumerate(self.links):
            z, o = Ts[i][:3, 2], Ts[i][:3, 3]
            S[:, i] = (np.concatenate([z, _cross(o, z)]) if link.revolute
                       else np.concatenate([_ZERO3, z]))
        M = np.empty((n, n))
        for i in range(n):
            for j in range(i, n):
                M[i, j] = M[j, i] = S[:, i] @ Ic[j] @ S[:, j]
        return M

    # --- the SerialArm API ---------------------------------------------------
    def coriolis(self, q, qd):
        n = self.n
        return self.rnea(_vec(q, n, "q"), _vec(qd, n, "qd"), np.zeros(n),
                         (_ZERO3, _ZERO3, _ZERO3))[0]

    def gravity_load(self, q):
        z = np.zeros(self.n)
        return self.rnea(_vec(q, self.n, "q"), z, z, (_ZERO3, _ZERO3, -self.g_still))[0]

    @staticmethod
    def _gen_force(J, f_ext):
        if f_ext is None:
            return 0.0
        return J[:3].T @ f_ext[:3] + (J[3:].T @ f_ext[3:] if f_ext.size == 6 else 0.0)

    def forward_dynamics(self, q, qd, tau, sea, f_ext):
        return self.forward_with_load(q, qd, tau, sea, f_ext)[0]

    def inverse_dynamics(self, q, qd, qdd, sea, f_ext):
        n, f_ext = self.n, _wrench(f_ext)
        q, qd, qdd = _vec(q, n, "q"), _vec(qd, n, "qd"), _vec(qdd, n, "qdd")
        Ts = self.frames(q)
        tau, _ = self.rnea(q, qd, qdd, self._base(sea), Ts)
        if f_ext is not None:
            tau = tau - self._gen_force(self.jacobian(q, Ts), f_ext)
        return tau

    def forward_with_load(self, q, qd, tau, sea, f_ext):
        """(q̈, load force) from one evaluation; load = m_p (g - a_p), base axes."""
        n, f_ext = self.n, _wrench(f_ext)
        q, qd, tau = _vec(q, n, "q"), _vec(qd, n, "qd"), _vec(tau, n, "tau")
        Ts = self.frames(q)
        J = self.jacobian(q, Ts)
        bias, a0 = self.rnea(q, qd, np.zeros(self.n), self._base(sea), Ts)
        rhs = tau - bias + self._gen_force(J, f_ext)
        qdd = np.linalg.solve(self.mass_matrix(q, Ts), rhs)
        # The tool acceleration is affine in q̈: a = a(q̈=0) + Jv q̈.
        return qdd, -self.mp * (a0 + J[:3] @ qdd)

    def load_force(self, q, qd, qdd, sea):
        n = self.n
        _, a = self.rnea(_vec(q, n, "q"), _vec(qd, n, "qd"), _vec(qdd, n, "qdd"), self._base(sea))
        return -self.mp * a

    def tip_velocity(self, q, qd):
        return self.jacobian(q)[:3] @ _vec(qd, self.n, "qd")
