"""Numeric inverse kinematics of a serial arm's tool point: joint angles from a tip position.

Levenberg–Marquardt (damped least squares Newton) on the position rows J_v of the
arm's Jacobian: with e = tip − p(q),

    (J_vᵀJ_v + μ·I)·Δq = J_vᵀ·e,    μ = ρ·trace(J_vᵀJ_v)/n,

ρ divided by 10 after a step that reduces |e| (Gauss–Newton, quadratic convergence
near a regular solution), multiplied by 10 and the step retried otherwise. A step
is shortened to at most `max_step` rad so the iteration stays on the branch of
`q_guess` (e.g. elbow-up). The solver stops when |e| <= tol; it reports a target
out of reach when |e| can no longer be reduced (a closest point: J_vᵀe = 0).
"""
from __future__ import annotations

import math

import numpy as np


class InverseKinematicsError(ValueError):
    """No joint angles reach the tip: `q` is the best found, `residual` its tip error (m)."""

    def __init__(self, message, q, residual):
        super().__init__(message)
        self.q, self.residual = q, residual


def _fmt(v, digits=4):
    return "(" + ", ".join(f"{x:.{digits}g}" for x in v) + ")"


def reach_bound(arm):
    """An upper bound (m) on the tool point's distance from the base origin, or inf.

    For revolute joints consecutive joint origins keep their distance √(a² + d²),
    so the tool point lies within Σ√(a_i² + d_i²) + |tool offset|."""
    if not all(link.revolute for link in arm.links):
        return math.inf
    return (sum(math.hypot(link.a, link.d) for link in arm.links)
            + float(np.linalg.norm(arm.tool[:3, 3])))


def inverse_kinematics(arm, tip, q_guess, tol=1e-10, max_iter=200, max_step=0.5):
    """Joint angles q (n,) with fkine(q)'s tool point at `tip` (3, m, base frame).

    q_guess (n, rad) picks the branch (e.g. elbow-up); tol (m) on |tip − p(q)|;
    max_iter Newton iterations; max_step (rad) the largest joint change per step.
    Raises InverseKinematicsError when the target is out of reach or the iteration
    does not converge.
    """
    tip = np.asarray(tip, dtype=float).reshape(-1)
    q = np.array(q_guess, dtype=float).reshape(-1)
    if tip.shape != (3,) or not np.all(np.isfinite(tip)):
        raise ValueError(f"inverse_kinematics: tip must be 3 finite numbers (m), "
                         f"got {tip.tolist()}")
    if q.shape != (arm.n,) or not np.all(np.isfinite(q)):
        raise ValueError(f"inverse_kinematics: q_guess must be {arm.n} finite joint values, "
                         f"got {q.tolist()}")
    bound = reach_bound(arm)
    if np.linalg.norm(tip) > bound:
        raise InverseKinematicsError(
            f"inverse_kinematics: tip {_fmt(tip)} m is out of reach: it is "
            f"{np.linalg.norm(tip):.4g} m from the base origin, the arm reaches at most "
            f"{bound:.4g} m", q, math.nan)
    e = tip - arm.fkine(q)[:3, 3]
    err = float(np.linalg.norm(e))
    rho = 1e-3
    for _ in range(max_iter):
        if err <= tol:
            return q
        J = arm.jacobian(q)[:3]
        H, g = J.T @ J, J.T @ e
        scale = max(float(np.trace(H)) / arm.n, 1e-30)
        while True:
            dq = np.linalg.solve(H + rho * scale * np.eye(arm.n), g)
            big = float(np.abs(dq).max())
            if big > max_step:
                dq *= max_step / big
            q_new = q + dq
            e_new = tip - arm.fkine(q_new)[:3, 3]
            err_new = float(np.linalg.norm(e_new))
            if err_new < err:
                q, e, err = q_new, e_new, err_new
                rho = max(rho / 10.0, 1e-12)
                break
            rho *= 10.0
            if rho > 1e10:   # no direction reduces |e|: a closest point
                p = tip - e
                raise InverseKinematicsError(
                    f"inverse_kinematics: tip {_fmt(tip)} m is out of reach from q_guess "
                    f"{_fmt(q_guess)} rad: the closest tip position found is {_fmt(p)} m, "
                    f"{err:.3g} m away (tolerance {tol:g} m)", q, err)
    if err <= tol:
        return q
    raise InverseKinematicsError(
        f"inverse_kinematics: did not converge to tip {_fmt(tip)} m from q_guess "
        f"{_fmt(q_guess)} rad in {max_iter} iterations: tip error {err:.3g} m "
        f"(tolerance {tol:g} m)", q, err)
