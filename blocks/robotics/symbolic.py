"""Symbolic dynamics of a serial arm on a moving ship, by Lagrange's method (sympy).

The derivation follows section 21.4.2 of the Robotics and Automation Handbook
(ch. 21, "Robot Simulation"), done with sympy instead of Matlab's symbolic toolbox:

* DH transforms to every joint and centre of mass (Eq. 21.2–21.3);
* potential energy from the COM heights in the inertial frame (Eq. 21.4);
* kinetic energy from the COM linear velocities, Jacobians of the COM positions
  times the combined velocities (Eq. 21.5), and the angular velocities propagated
  from the ship's Euler rates through the joints (Eq. 21.6–21.7);
* external tip forces by virtual work through the tip Jacobian (Eq. 21.8);
* Lagrange's equations over the combined coordinates q = [q_r; q_s] (robot joints,
  then the six sea coordinates), split into the mass matrix and the nonlinear terms
  as in the chapter's Appendix B (NLT1..NLT5), and partitioned (Eq. 21.14):
  q̈_r = M_rr⁻¹ (Q_r + J_tᵀ F_ext − NLT_r − M_rs q̈_s).

What keeps it fast (about a second for the HAT arm with six-DOF base motion, a
few for a 6-DOF arm; generated forward dynamics ~1000 float operations):

* sin/cos of every angle are symbols (S, C) with dS/dq = C, dC/dq = -S, and
  nothing is ever expanded or simplified: the trees stay nested and
  common-subexpression elimination flattens them into short code;
* velocities are resolved in the axes of frame 1 (the kinetic energy does not
  depend on the axes a velocity is written in): the arm's own kinematics are then
  free of q_1, and R_1ᵀR_1 = 1 never has to be rediscovered by simplification;
* M = Σ m J_vᵀJ_v + J_ωᵀ I J_ω is built from the Jacobians; the time derivative of
  the generalized momentum L = ∂T/∂q̇ (NLT1 + NLT2) and ∂T/∂q_r (NLT4) by the
  product rule on the primitives (positions, Jacobians, rotations), using that
  mixed partials commute, so the Hessian terms of D(J_k)·v and ∂T/∂q_k cancel
  before any code is made;
* only the robot rows r are formed: the sea coordinates are prescribed, and
  M_rs q̈_s (NLT3) is the momentum with the sea rates replaced by accelerations;
* the ship's translational velocity cancels identically from the robot rows (and
  from the tip acceleration), so it is left out; heave, surge and sway enter only
  through their accelerations, the angles through gravity and the Euler rates;
* bodies rigidly fixed to the same frame (the last link and the payload) are merged
  into one rigid body first (parallel-axis theorem).
"""

from __future__ import annotations

import numpy as np
import sympy as sp

from .base_motion import SEA_COORDINATES
from .link import snap

# The sea rows are never formed; index of each sea coordinate in q_s.
_ANGLES = (0, 1, 2)        # roll, pitch, yaw
_TRANSLATIONS = (4, 5, 3)  # surge (x), sway (y), heave (z)


def _num(x: float):
    """A float as a sympy number: an exact Integer when it is integral."""
    x = float(x)
    if x == int(x) and abs(x) < 2**53:
        return sp.Integer(int(x))
    return sp.Float(x)


def _mat(a) -> sp.Matrix:
    a = np.atleast_1d(np.asarray(a, dtype=float))
    if a.ndim == 1:
        return sp.Matrix([_num(x) for x in a])
    return sp.Matrix([[_num(x) for x in row] for row in a])


def _cross(a: sp.Matrix, b: sp.Matrix) -> sp.Matrix:
    return sp.Matrix([a[1] * b[2] - a[2] * b[1],
                      a[2] * b[0] - a[0] * b[2],
                      a[0] * b[1] - a[1] * b[0]])


def _dot(a: sp.Matrix, b: sp.Matrix):
    return sp.Add(*[a[i] * b[i] for i in range(len(a))])


def _is_zero(m) -> bool:
    return all(e == 0 for e in m)


def _rigid_bodies(arm) -> list[dict]:
    """Mass properties per frame: {frame, m, com (in frame), I (about COM, frame axes)}.

    The payload is merged into the last link (parallel-axis theorem); an exact rewrite
    of the kinetic and potential energy of two bodies fixed to the same frame.
    """
    bodies = []
    for i, link in enumerate(arm.links, start=1):
        bodies.append({"frame": i, "m": link.mass, "com": link.com.copy(),
                       "I": link.inertia.copy()})
    p = arm.payload
    if p.mass > 0 or np.any(p.inertia):
        last = bodies[-1]
        Rt, tt = arm.tool[:3, :3], arm.tool[:3, 3]
        m = last["m"] + p.mass
        com = (last["m"] * last["com"] + p.mass * tt) / m if m > 0 else last["com"]

        def shift(mass, c):
            d = c - com
            return mass * (d @ d * np.eye(3) - np.outer(d, d))

        last["I"] = (last["I"] + shift(last["m"], last["com"]) + Rt @ p.inertia @ Rt.T
                     + shift(p.mass, tt))
        last["m"], last["com"] = m, com
    return [b for b in bodies if b["m"] > 0 or np.any(b["I"])]


class Derivation:
    """The symbolic model of one arm: symbols, and the expressions code is made from.

    Attributes after construction (sympy objects): q, qd, qdd, tau (n each), sea (18:
    the six coordinates, rates, accelerations in `SEA_COORDINATES` order), fext (6:
    force then moment at the tool point, base axes), trig (list of (S, C, angle
    expression)), and the expressions listed in `derive`.
    """

    def __init__(self, arm):
        n = self.n = arm.n
        self.arm = arm
        self.q = sp.symbols(f"q0:{n}")
        self.qd = sp.symbols(f"qd0:{n}")
        self.qdd = sp.symbols(f"qdd0:{n}")
        self.tau = sp.symbols(f"tau0:{n}")
        self.sea = sp.symbols([c for c in SEA_COORDINATES]
                              + [c + "_d" for c in SEA_COORDINATES]
                              + [c + "_dd" for c in SEA_COORDINATES])
        self.fext = sp.symbols("f0:6")
        self.trig = []
        self.joint_trig = {}  # joint index -> (S, C)
        self.sea_trig = []    # (S, C) of roll, pitch, yaw
        # Per generalized coordinate (n joints, then 6 sea): how to differentiate.
        self._coord = []
        for i, link in enumerate(arm.links):
            if link.revolute:
                S, C = sp.symbols(f"S{i} C{i}")
                self.trig.append((S, C, self.q[i] + _num(link.offset)))
                self.joint_trig[i] = (S, C)
                self._coord.append(("angle", S, C))
            else:
                self._coord.append(("length", self.q[i]))
        for k, name in enumerate(SEA_COORDINATES):
            if k in _ANGLES:
                S, C = sp.symbols(f"S_{name} C_{name}")
                self.trig.append((S, C, self.sea[k]))
                self.sea_trig.append((S, C))
                self._coord.append(("angle", S, C))
            else:
                self._coord.append(("length", self.sea[k]))
        self.still = {}  # substitution: ship at rest (all sea entries 0)
        for sym in self.sea:
            self.still[sym] = sp.Integer(0)
        for k in _ANGLES:
            _, S, C = self._coord[n + k]
            self.still[S], self.still[C] = sp.Integer(0), sp.Integer(1)

    # --- differentiation with respect to generalized coordinate i -------------
    def d(self, expr, i):
        """∂expr/∂q_i, q_i the i-th combined coordinate (chain rule through S, C)."""
        c = self._coord[i]
        if c[0] == "angle":
            _, S, C = c
            return sp.diff(expr, S) * C - sp.diff(expr, C) * S
        return sp.diff(expr, c[1])

    def dm(self, m: sp.Matrix, i) -> sp.Matrix:
        return m.applyfunc(lambda e: self.d(e, i))


def derive(arm) -> Derivation:
    """Derive the arm's dynamics. Adds to the returned `Derivation`:

    M (n×n, M_rr), nlt (n: NLT_r + M_rs q̈_s with gravity, the full bias),
    coriolis (n: C q̇ with the ship at rest, no gravity), gravity (n: g(q), ship at
    rest), RW (3×3: working axes W in base axes), JW (6×n tool Jacobian [v; ω] in
    W axes), J (the same in base axes), pose (3×3 R and 3-vector p of the tool in
    the base frame), load0W (3: wrist force m_p (g - a_p) at q̈_r = 0, W axes),
    tipvel (3: tool-point velocity relative to the base, base axes).

    Working axes W: every velocity is resolved in the axes of frame 1 when joint 1
    is revolute (else in base axes). T = ½ m vᵀv + ½ Ωᵀ I Ω does not depend on the
    axes, and in frame-1 axes the arm's own kinematics do not depend on q_1, so the
    code never has to rediscover sin²q_1 + cos²q_1 = 1.
    """
    D = Derivation(arm)
    n, q, qd = D.n, D.q, D.qd
    sea = D.sea
    eta_d, eta_dd = sea[6:12], sea[12:18]
    links = arm.links
    revolute = [link.revolute for link in links]
    first = 1 if revolute[0] else 0  # joints before `first` are factored into W

    def dh_step(i, link):
        """Rotation and translation of A_i (Eq. 21.2) with S, C the symbols of theta_i."""
        if link.revolute:
            S, C = D.joint_trig[i]
            dd = _num(link.d)
        else:
            S, C = _num(snap(np.sin(link.offset))), _num(snap(np.cos(link.offset)))
            dd = q[i] + _num(link.d)
        sa, ca = _num(link.sin_alpha), _num(link.cos_alpha)
        A = sp.Matrix([[C, -S * ca, S * sa], [S, C * ca, -C * sa], [0, sa, ca]])
        return A, sp.Matrix([_num(link.a) * C, _num(link.a) * S, dd])

    # Base-axes chain (for the pose and base-axes Jacobian) and W-axes chain (dynamics).
    Rb, ob = [sp.eye(3)], [sp.zeros(3, 1)]
    for i, link in enumerate(links):
        A, t = dh_step(i, link)
        ob.append(ob[-1] + Rb[-1] * t)
        Rb.append(Rb[-1] * A)
    if first:
        l0 = links[0]
        sa, ca = _num(l0.sin_alpha), _num(l0.cos_alpha)
        RWb = Rb[1]  # W axes in base axes: Rz(theta_1)·Rx(alpha_1)
        RW = [sp.Matrix([[1, 0, 0], [0, ca, sa], [0, -sa, ca]]), sp.eye(3)]  # base, frame 1
        oW = [sp.zeros(3, 1), sp.Matrix([_num(l0.a), _num(l0.d) * sa, _num(l0.d) * ca])]
    else:
        RWb, RW, oW = sp.eye(3), [sp.eye(3)], [sp.zeros(3, 1)]
    for i in range(first, n):
        A, t = dh_step(i, links[i])
        oW.append(oW[-1] + RW[-1] * t)
        RW.append(RW[-1] * A)
    zW = [RW[k][:, 2] for k in range(n)]  # joint axes in W axes

    # The ship (Eq. 21.6 from the sea coordinates): Euler rates -> body rates, base
    # angular velocity, gravity and mount offset, all resolved in W axes. The ship's
    # own translational velocity is left out: R_Wᵀṗ has time derivative -Ω_W × R_Wᵀṗ,
    # and with it its terms cancel identically from the robot rows and from the tip
    # acceleration (only the ship's accelerations matter).
    Sr, Cr = D.sea_trig[0]
    Sp, Cp = D.sea_trig[1]
    Sy, Cy = D.sea_trig[2]
    Rs = (sp.Matrix([[Cy, -Sy, 0], [Sy, Cy, 0], [0, 0, 1]])
          * sp.Matrix([[Cp, 0, Sp], [0, 1, 0], [-Sp, 0, Cp]])
          * sp.Matrix([[1, 0, 0], [0, Cr, -Sr], [0, Sr, Cr]]))
    Rm, tm = _mat(arm.mount[:3, :3]), _mat(arm.mount[:3, 3])
    E = sp.Matrix([[1, 0, -Sp], [0, Cr, Sr * Cp], [0, -Sr, Cr * Cp]])  # body rates = E·(φ̇, θ̇, ψ̇)
    toW = RWb.T * Rm.T  # ship axes -> W axes
    wW = toW * (E * sp.Matrix([eta_d[i] for i in _ANGLES]))        # base angular velocity
    awW = toW * (E * sp.Matrix([eta_dd[i] for i in _ANGLES]))      # ∂ω/∂η̇ · η̈
    A0W = toW * (Rs.T * sp.Matrix([eta_dd[i] for i in _TRANSLATIONS]))  # ∂v/∂ṗ · p̈
    tmW = toW * tm                                                  # mount offset
    gw = _mat(arm.gravity)
    P = sp.Matrix([sea[i] for i in _TRANSLATIONS])
    WW = wW + (zW[0] * qd[0] if first else sp.zeros(3, 1))         # angular velocity of W

    def Dt(x, joints=range(n), angles=True):
        """Σ q̇_i ∂x/∂q_i over the joints and the sea angles (velocities held fixed)."""
        out = sp.zeros(*x.shape)
        for i in joints:
            out += D.dm(x, i) * qd[i]
        if angles:
            for k in _ANGLES:
                out += D.dm(x, n + k) * eta_d[k]
        return out

    DwW, DtmW = Dt(wW, joints=range(first)), Dt(tmW, joints=range(first))

    def point(p, upto):
        """Velocity terms of a point p (W axes, from the base origin) moved by joints < upto.

        Returns J (∂v/∂q̇_k), v, Dv = Σ q̇ ∂v/∂q (q̈ = 0), Av = ∂v/∂η̇·η̈, and LT(k) =
        (∂(J_k·v)/∂q) q̇ - ∂(½vᵀv)/∂q_k for a unit mass. Second derivatives of p are
        formed once per unordered pair of joints (mixed partials commute).
        """
        J = [sp.zeros(3, 1)] * n
        for k in range(upto):
            J[k] = _cross(zW[0], p) if (k == 0 and first) else D.dm(p, k)
        H = {}
        for j in range(first, upto):
            for k in range(j, upto):
                H[j, k] = H[k, j] = D.dm(J[k], j)
        Dp = sum((J[k] * qd[k] for k in range(first, upto)), sp.zeros(3, 1))
        DJ = [sum((H[j, k] * qd[j] for j in range(first, upto)), sp.zeros(3, 1))
              if k >= first else None for k in range(upto)]
        if first and upto > 0:
            DJ[0] = _cross(zW[0], Dp)
        rho = tmW + p
        v = _cross(wW, rho) + sum((J[k] * qd[k] for k in range(upto)), sp.zeros(3, 1))
        Dv = (_cross(DwW, rho) + _cross(wW, DtmW + Dp)
              + sum((DJ[k] * qd[k] for k in range(upto)), sp.zeros(3, 1)))
        Av = A0W + _cross(awW, rho)

        def LT(k):
            if k == 0 and first:
                # ∂v/∂q_1 acts on the W-axes ship terms only (p, J_k are q_1-free).
                dv0 = _cross(D.dm(wW, 0), rho) + _cross(wW, D.dm(tmW, 0))
                return _dot(J[0], Dv) + _dot(v, DJ[0] - dv0)
            # D(J_k) - ∂v/∂q_k = -Ω_W × J_k: the Hessian terms cancel.
            return _dot(J[k], Dv) - _dot(v, _cross(WW, J[k]))
        return J, v, Dv, Av, LT

    # Per robot row k: LT = NLT1 + NLT2 + NLT4 = (∂L_k/∂q) q̇ - ∂T/∂q_k,
    # NLT3 = (∂L_k/∂q̇_s) q̈_s = M_rs q̈_s, dV = NLT5 = ∂V/∂q_k, with
    # L_k = ∂T/∂q̇_k = Σ m J_kᵀ v + J_ω,kᵀ I Ω the generalized momentum.
    LT = [sp.Integer(0)] * n
    NLT3 = [sp.Integer(0)] * n
    dV = [sp.Integer(0)] * n
    M = sp.zeros(n, n)
    for body in _rigid_bodies(arm):
        i, m = body["frame"], _num(body["m"])
        pc = oW[i] + RW[i] * _mat(body["com"])
        if body["m"] > 0:
            J, v, Dv, Av, lt = point(pc, i)
            # Potential energy from the COM height in the inertial frame (Eq. 21.4).
            V = -m * _dot(gw, P + Rs * (tm + Rm * (RWb * pc)))
            for k in range(i):
                LT[k] += m * lt(k)
                NLT3[k] += m * _dot(J[k], Av)
                dV[k] += D.d(V, k)
                for j in range(k, i):
                    M[k, j] += m * _dot(J[k], J[j])
        Ib = _mat(body["I"])
        if not _is_zero(Ib):
            # Rotation, T = ½ Ωᵀ I Ω with Ω = ω_b + Σ z_k q̇_k (Eq. 21.6-21.7), W axes.
            R = RW[i]
            I = R * Ib * R.T
            W = wW + sum((zW[k] * qd[k] for k in range(i) if revolute[k]), sp.zeros(3, 1))
            DR = Dt(R, joints=range(first, i), angles=False)
            DI = DR * Ib * R.T + R * Ib * DR.T
            Dz = [Dt(zW[k], joints=range(first, k), angles=False) for k in range(i)]
            DW = DwW + sum((Dz[k] * qd[k] for k in range(i) if revolute[k]), sp.zeros(3, 1))
            IW = I * W
            for k in range(i):
                if k == 0 and first:
                    lt = -_dot(D.dm(wW, 0), IW)  # I and the z's do not depend on q_1
                else:
                    dR = D.dm(R, k)
                    dI = dR * Ib * R.T + R * Ib * dR.T
                    dW = sum((D.dm(zW[j], k) * qd[j] for j in range(k + 1, i) if revolute[j]),
                             sp.zeros(3, 1))
                    lt = -_dot(dW, IW) - _dot(W, dI * W) / 2
                if revolute[k]:
                    lt += _dot(Dz[k], IW) + _dot(zW[k], DI * W + I * DW)
                    NLT3[k] += _dot(zW[k], I * awW)
                    for j in range(k, i):
                        if revolute[j]:
                            M[k, j] += _dot(zW[k], I * zW[j])
                LT[k] += lt
    for k in range(n):
        for j in range(k):
            M[k, j] = M[j, k]
    D.M = M
    D.nlt = [LT[k] + NLT3[k] + dV[k] for k in range(n)]
    D.coriolis = [LT[k].xreplace(D.still) for k in range(n)]
    D.gravity = [dV[k].xreplace(D.still) for k in range(n)]

    # Tool point: Jacobian (Eq. 21.8), pose, tip velocity and the wrist force.
    Rt, tt = _mat(arm.tool[:3, :3]), _mat(arm.tool[:3, 3])
    pt = oW[n] + RW[n] * tt
    Jt, vt, Dvt, Avt, _ = point(pt, n)
    Jw = [zW[k] if revolute[k] else sp.zeros(3, 1) for k in range(n)]
    D.RW = RWb
    D.JW = sp.Matrix.vstack(sp.Matrix.hstack(*Jt), sp.Matrix.hstack(*Jw))
    D.J = sp.Matrix.vstack(RWb * D.JW[:3, :], RWb * D.JW[3:, :])
    D.pose = (Rb[n] * Rt, ob[n] + Rb[n] * tt)
    D.tipvel = RWb * sum((Jt[k] * qd[k] for k in range(n)), sp.zeros(3, 1))
    # Inertial tool-point acceleration in W axes: d/dt(v_W) + Ω_W × v_W (q̈_r = 0).
    gW = toW * (Rs.T * gw)
    D.load0W = (gW - (Dvt + Avt + _cross(WW, vt))) * _num(arm.payload.mass)
    return D
