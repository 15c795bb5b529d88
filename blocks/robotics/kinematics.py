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
import types

import numpy as np

from blocks._jit import jitable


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


def _spd_solve_compiled(A, b):
    """Cholesky A = L·Lᵀ, then L·y = b and Lᵀ·x = y (loops: numba compiles LAPACK's solve
    several times slower)."""
    n = b.size
    L = np.zeros((n, n))
    for j in range(n):
        s = A[j, j]
        for k in range(j):
            s -= L[j, k] * L[j, k]
        L[j, j] = math.sqrt(s)
        for i in range(j + 1, n):
            s = A[i, j]
            for k in range(j):
                s -= L[i, k] * L[j, k]
            L[i, j] = s / L[j, j]
    x = np.empty(n)
    for i in range(n):
        s = b[i]
        for k in range(i):
            s -= L[i, k] * x[k]
        x[i] = s / L[i, i]
    for i in range(n - 1, -1, -1):
        s = x[i]
        for k in range(i + 1, n):
            s -= L[k, i] * x[k]
        x[i] = s / L[i, i]
    return x


@jitable(compiled=_spd_solve_compiled)
def spd_solve(A, b):
    """A⁻¹·b for a symmetric positive definite A: numpy's solve in Python, a Cholesky
    solve where compiled (equal to rounding)."""
    return np.linalg.solve(A, b)


def lm_iterate(tip, q, tol, max_iter, max_step, n):
    """The damped least-squares iteration from q (n, rad): (q, e, |e|, status), status 0
    converged, 1 no direction reduces |e| (a closest point), 2 not converged in
    max_iter. A kernel helper with free names: `tool_position(q)` (3, m) and
    `position_jacobian(q)` (3×n) are the arm's, bound by `bound_to` (numeric in Python,
    the generated module's functions where numba compiles it)."""
    e = tip - tool_position(q)   # noqa: F821 - bound by bound_to / generated_kernels
    err = float(np.linalg.norm(e))
    rho = 1e-3
    for _ in range(max_iter):
        if err <= tol:
            return q, e, err, 0
        J = position_jacobian(q)   # noqa: F821
        H, g = J.T @ J, J.T @ e
        scale = max(float(np.trace(H)) / n, 1e-30)
        while True:
            dq = spd_solve(H + rho * scale * np.eye(n), g)
            big = float(np.abs(dq).max())
            if big > max_step:
                dq = dq * (max_step / big)
            q_new = q + dq
            e_new = tip - tool_position(q_new)   # noqa: F821
            err_new = float(np.linalg.norm(e_new))
            if err_new < err:
                q, e, err = q_new, e_new, err_new
                rho = max(rho / 10.0, 1e-12)
                break
            rho *= 10.0
            if rho > 1e10:   # no direction reduces |e|: a closest point
                return q, e, err, 1
    return q, e, err, 0 if err <= tol else 2


def generated_tool_position(q):
    """The tool point (m) by a generated module's fkine (its globals: see bound_to)."""
    T = fkine(as_floats(q))   # noqa: F821 - the generated module's
    return array((T[3], T[7], T[11]))   # noqa: F821


def generated_position_jacobian(q):
    """J_v (3×n) by a generated module's jacobian."""
    return array(jacobian(as_floats(q))).reshape(6, N)[:3]   # noqa: F821


def bound_to(function, names: dict):
    """`function` with its free names bound to `names` (and this module's globals): one
    body for every arm, each arm's kinematics its own."""
    return types.FunctionType(function.__code__, {**globals(), **names}, function.__name__,
                              function.__defaults__)


def iteration_for(arm):
    """lm_iterate bound to `arm`'s kinematics, in Python (made per call: a few µs; kept
    nowhere, so an arm stays picklable and collectable)."""
    return bound_to(lm_iterate, {"tool_position": lambda q: arm.fkine(q)[:3, 3],
                                 "position_jacobian": lambda q: arm.jacobian(q)[:3]})


def raise_unsolved(status, tip, q_guess, q, e, err, tol, max_iter):
    """The InverseKinematicsError of an iteration's status (1: a closest point, 2: not
    converged) with its numbers."""
    if status == 1:
        p = tip - e
        raise InverseKinematicsError(
            f"inverse_kinematics: tip {_fmt(tip)} m is out of reach from q_guess "
            f"{_fmt(q_guess)} rad: the closest tip position found is {_fmt(p)} m, "
            f"{err:.3g} m away (tolerance {tol:g} m)", q, err)
    raise InverseKinematicsError(
        f"inverse_kinematics: did not converge to tip {_fmt(tip)} m from q_guess "
        f"{_fmt(q_guess)} rad in {max_iter} iterations: tip error {err:.3g} m "
        f"(tolerance {tol:g} m)", q, err)


def _tip_refused_compiled(tip, guess, bound):
    raise ValueError("inverse_kinematics: the tip is not 3 finite numbers or out of reach "
                     "(the normal mode's message gives its numbers)")


@jitable(compiled=_tip_refused_compiled)
def refuse_tip(tip, guess, bound):
    """The error for a tip (m) that is not finite or beyond the reach bound (m)."""
    if tip.shape != (3,) or not np.all(np.isfinite(tip)):
        raise ValueError(f"inverse_kinematics: tip must be 3 finite numbers (m), "
                         f"got {tip.tolist()}")
    check_reach(tip, bound, guess)


def _unsolved_compiled(status, tip, q_guess, q, e, err, tol, max_iter):
    raise ValueError("inverse_kinematics: no joint solution (the normal mode's message "
                     "gives its numbers)")


@jitable(compiled=_unsolved_compiled)
def unsolved(status, tip, q_guess, q, e, err, tol, max_iter):
    """raise_unsolved, as a kernel helper (a constant message where compiled)."""
    raise_unsolved(status, tip, q_guess, q, e, err, tol, max_iter)


def solve_tip(tip, guess, bound, tol, max_iter):
    """inverse_kinematics for a tip (3, m) from a guess (n, rad) with the arm's reach
    bound (m) and max_step 0.5 rad, as a kernel helper (free name `iterate`: lm_iterate
    bound to the arm, see generated_kernels)."""
    if not np.all(np.isfinite(tip)) or np.linalg.norm(tip) > bound:
        refuse_tip(tip, guess, bound)
    q, e, err, status = iterate(tip, guess.copy(), tol, max_iter, 0.5, guess.size)  # noqa: F821
    if status != 0:
        unsolved(status, tip, guess, q, e, err, tol, max_iter)
    return q


def ik_from_state(t, u, x, d, bound, tol, max_iter):
    """InverseKinematics' kernel warm-started from the last solution (its work state d):
    its output and its update."""
    return solve_tip(u[0], d, bound, tol, max_iter)


def ik_from_guess(t, u, x, d, q_guess, bound, tol, max_iter):
    """InverseKinematics' kernel started from q_guess at every evaluation."""
    return solve_tip(u[0], q_guess, bound, tol, max_iter)


_generated: dict = {}   # a generated module's name -> its bound kernels


def generated_kernels(module):
    """(ik_from_state, ik_from_guess) of a symbolic arm's generated module: the same
    bodies, their free names bound to the module's fkine and jacobian (numba compiles
    them), once per module."""
    if module.__name__ not in _generated:
        names = {**globals(), **vars(module)}
        for name, function in (("tool_position", generated_tool_position),
                               ("position_jacobian", generated_position_jacobian),
                               ("iterate", lm_iterate), ("solve_tip", solve_tip),
                               ("ik_from_state", ik_from_state),
                               ("ik_from_guess", ik_from_guess)):
            names[name] = types.FunctionType(function.__code__, names, function.__name__)
        _generated[module.__name__] = names["ik_from_state"], names["ik_from_guess"]
    return _generated[module.__name__]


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
    check_reach(tip, reach_bound(arm), q)
    q, e, err, status = iteration_for(arm)(tip, q, tol, max_iter, max_step, arm.n)
    if status:
        raise_unsolved(status, tip, q_guess, q, e, err, tol, max_iter)
    return q


def check_reach(tip, bound, q):
    """Refuse a tip (m) farther from the base origin than the arm's reach bound (m)."""
    if np.linalg.norm(tip) > bound:
        raise InverseKinematicsError(
            f"inverse_kinematics: tip {_fmt(tip)} m is out of reach: it is "
            f"{np.linalg.norm(tip):.4g} m from the base origin, the arm reaches at most "
            f"{bound:.4g} m", q, math.nan)
