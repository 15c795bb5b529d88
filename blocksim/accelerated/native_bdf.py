"""scipy's variable-order BDF (orders 1–5, NDF's κ) written for numba: the same algorithm
as `scipy/integrate/_ivp/bdf.py` (scipy 1.17), step for step.

The quasi-constant step size on the backward-differences array D (`change_D`'s
`R(order, factor)·U` rescaling whenever the step size changes), the prediction
`y = ΣD[:order+1]` and `psi`, `solve_bdf_system`'s simplified Newton iteration on
`I − c·J` (NEWTON_MAXITER = 4, the convergence-rate tests against `newton_tol`), the
error estimate `error_const[order]·d`, a rejected step's factor
`max(MIN_FACTOR, safety·‖e‖^(−1/(order+1)))` (the LU kept: Newton did converge), half
the step when Newton fails (with a fresh Jacobian first, taken at the prediction), the
differences' update after a step, and after `order + 1` equal steps the choice of order
−1, 0 or +1 by the largest `‖e_k‖^(−1/(k+1))`, the step then scaled by
`min(MAX_FACTOR, safety·factor)` and the LU dropped; the dense output is
`BdfDenseOutput`'s Newton polynomial over D. The Jacobian is scipy's dense `num_jac`,
native_radau.py's `radau_jac` (BDF's `jac_wrapped` first evaluates f itself: one more
evaluation); the LU is native_radau.py's `lu_factor_into` and plain_lu.py's
substitution. Only rounding differs from scipy's (loops here, BLAS and LAPACK there).

Ar = (y, f, y_old, D, atol, J, LU, piv, gamma, alpha, error_const, factor): the
state, the Jacobian's f, the last step's start, the differences (MAX_ORDER + 3 rows),
the absolute tolerances, the Jacobian, its LU, scipy's constants and num_jac's factors
(Ar[4], Ar[5], Ar[11] and W's NJEV, JFAC where radau_jac reads them).
"""

from __future__ import annotations

import functools
import inspect

import numpy as np
from scipy.integrate._ivp import bdf as scipy_bdf

from . import native_radau
from .native_common import (HABS, INIT, NRHS, NREJ, ORDER, RTOL, TNOW, TB, TOLD, FIRST, MAXS,
                            rms)
from .native_radau import NEWTON_TOL, LU, NJEV, JFAC, radau_jac, lu_factor_into, substitute
from .native_rk import initial_step

PREFIX = "bdf"
NEQ = 21   # W's own slot: scipy's n_equal_steps (radau's slots up to JFAC = 20 shared)
MAX_ORDER = scipy_bdf.MAX_ORDER
NEWTON_MAXITER = scipy_bdf.NEWTON_MAXITER
MIN_FACTOR = float(scipy_bdf.MIN_FACTOR)
MAX_FACTOR = float(scipy_bdf.MAX_FACTOR)
EPS = native_radau.EPS
HELPERS = {"lu_factor_into": lu_factor_into, "substitute": substitute}


def constants():
    """scipy's BDF.__init__ constants (gamma, alpha, error_const), as it computes them."""
    kappa = np.array([0, -0.1850, -1 / 9, -0.0823, -0.0415, 0])
    gamma = np.hstack((0, np.cumsum(1 / np.arange(1, MAX_ORDER + 1))))
    alpha = (1 - kappa) * gamma
    error_const = kappa * gamma + 1 / np.arange(1, MAX_ORDER + 2)
    return gamma, alpha, error_const


def arrays(method, n, atol):
    """Ar over n states."""
    return (np.zeros(n), np.zeros(n), np.zeros(n), np.zeros((MAX_ORDER + 3, n)),
            np.broadcast_to(np.asarray(atol, dtype=float), (n,)).copy(), np.zeros((n, n)),
            np.zeros((n, n)), np.zeros(n, dtype=np.int64), *constants(), np.zeros(n))


def configure(W, method, rtol):
    W[NEWTON_TOL] = max(10 * EPS / rtol, min(0.03, rtol ** 0.5))


def restart(W, Ar):
    """A new scipy solver at the next step: order 1, no LU, num_jac's factors anew."""
    W[LU] = W[JFAC] = W[NEQ] = 0.0


def jacobians(W):
    return int(W[NJEV])


# ---- compiled once (`minor`: the diagram's pass, a first-class function argument) ----

def bdf_R(order, factor):
    """scipy's compute_R: the matrix that changes the differences array."""
    R = np.zeros((order + 1, order + 1))
    R[0] = 1.0
    for i in range(1, order + 1):
        for j in range(1, order + 1):
            R[i, j] = (i - 1 - factor * j) / i
    for i in range(1, order + 1):   # cumprod along axis 0
        for j in range(order + 1):
            R[i, j] *= R[i - 1, j]
    return R


def bdf_change_D(Dd, order, factor):
    """scipy's change_D: D[:order+1] ← (R·U)ᵀ D[:order+1] for a step size × factor."""
    R = bdf_R(order, factor)
    U = bdf_R(order, 1.0)
    m = order + 1
    RU = np.zeros((m, m))
    for i in range(m):
        for k in range(m):
            for j in range(m):
                RU[i, j] += R[i, k] * U[k, j]
    old = Dd[:m].copy()
    for j in range(m):
        acc = np.zeros(Dd.shape[1])
        for i in range(m):
            acc += RU[i, j] * old[i]
        Dd[j] = acc


def bdf_start(W, Ar, D, M, H, P, FB, minor):
    """BDF.__init__ at (W[TNOW], y): the first step size, the Jacobian, D = (y, h·f)."""
    y, f, Dd, atol = Ar[0], Ar[1], Ar[3], Ar[4]
    t = W[TNOW]
    f0 = minor(t, y, D, M, H, P, FB)
    W[NRHS] += 1
    if W[FIRST] > 0:
        W[HABS] = min(W[FIRST], max(W[TB] - t, 1e-300))
    else:
        W[HABS] = initial_step(t, y, f0, W[TB], W[MAXS], 1, W[RTOL], atol,
                               D, M, H, P, FB, minor)
        W[NRHS] += 1
    f[:] = minor(t, y, D, M, H, P, FB)   # jac_wrapped's own f
    W[NRHS] += 1
    radau_jac(W, Ar, t, y, f, D, M, H, P, FB, minor)
    Dd[0] = y
    Dd[1] = f0 * W[HABS]
    W[ORDER] = 1.0
    W[NEQ] = 0.0
    W[LU] = 0.0
    W[INIT] = 0.0


def bdf_newton(W, Ar, t_new, y_predict, c, psi, scale, D, M, H, P, FB, minor):
    """scipy's solve_bdf_system: (converged, iterations, y, d)."""
    LUm, piv = Ar[6], Ar[7]
    tol = W[NEWTON_TOL]
    n = y_predict.size
    d = np.zeros(n)
    y = y_predict.copy()
    dy_norm_old, have_old = 0.0, False
    converged = False
    k = 0
    for k in range(NEWTON_MAXITER):
        f = minor(t_new, y, D, M, H, P, FB)
        W[NRHS] += 1
        finite = True
        for i in range(n):
            if not np.isfinite(f[i]):
                finite = False
        if not finite:
            break
        dy = c * f - psi - d
        substitute(LUm, piv, dy)
        dy_norm = rms(dy / scale)
        rate = dy_norm / dy_norm_old if have_old else 0.0
        if have_old and (rate >= 1 or
                         rate ** (NEWTON_MAXITER - k) / (1 - rate) * dy_norm > tol):
            break
        y += dy
        d += dy
        if dy_norm == 0 or (have_old and rate / (1 - rate) * dy_norm < tol):
            converged = True
            break
        dy_norm_old, have_old = dy_norm, True
    return converged, k + 1, y, d


def bdf_order_factor(norm, k):
    """norm ** (−1/k), inf at 0 (numpy's, under errstate(divide='ignore'))."""
    if norm == 0.0:
        return np.inf
    return norm ** (-1 / k)


def bdf_advance(W, Ar, D, M, H, P, FB, minor):
    """One accepted step (BDF._step_impl): 0, or 1 if the step size fell below 10 ulp
    of t (scipy's TOO_SMALL_STEP)."""
    y, f, y_old, Dd, atol, J, LUm, piv = Ar[0], Ar[1], Ar[2], Ar[3], Ar[4], Ar[5], Ar[6], Ar[7]
    gamma, alpha, error_const = Ar[8], Ar[9], Ar[10]
    if W[INIT] != 0.0:
        bdf_start(W, Ar, D, M, H, P, FB, minor)
    t, rtol, t_bound, max_step = W[TNOW], W[RTOL], W[TB], W[MAXS]
    n = y.size
    order = int(W[ORDER])
    min_step = 10 * abs(np.nextafter(t, np.inf) - t)
    if W[HABS] > max_step:
        h_abs = max_step
        bdf_change_D(Dd, order, max_step / W[HABS])
        W[NEQ] = 0.0
    elif W[HABS] < min_step:
        h_abs = min_step
        bdf_change_D(Dd, order, min_step / W[HABS])
        W[NEQ] = 0.0
    else:
        h_abs = W[HABS]
    lu_ok = W[LU] != 0.0
    current_jac = False
    t_new, n_iter, safety = t, 0, 0.0
    y_new = y.copy()
    d = np.zeros(n)
    scale = np.empty(n)
    while True:
        if h_abs < min_step:
            return 1
        t_new = t + h_abs
        if t_new - t_bound > 0:
            t_new = t_bound
            bdf_change_D(Dd, order, abs(t_new - t) / h_abs)
            W[NEQ] = 0.0
            lu_ok = False
        h = t_new - t
        h_abs = abs(h)
        y_predict = Dd[0].copy()
        for i in range(1, order + 1):
            y_predict += Dd[i]
        scale = atol + rtol * np.abs(y_predict)
        psi = np.zeros(n)
        for i in range(1, order + 1):
            psi += Dd[i] * gamma[i]
        psi /= alpha[order]
        converged = False
        c = h / alpha[order]
        while not converged:
            if not lu_ok:
                for i in range(n):
                    for j in range(n):
                        LUm[i, j] = (1.0 if i == j else 0.0) - c * J[i, j]
                lu_factor_into(LUm, piv)
                lu_ok = True
            converged, n_iter, y_new, d = bdf_newton(W, Ar, t_new, y_predict, c, psi, scale,
                                                     D, M, H, P, FB, minor)
            if not converged:
                if current_jac:
                    break
                f[:] = minor(t_new, y_predict, D, M, H, P, FB)   # jac_wrapped's own f
                W[NRHS] += 1
                radau_jac(W, Ar, t_new, y_predict, f, D, M, H, P, FB, minor)
                lu_ok = False
                current_jac = True
        if not converged:
            h_abs *= 0.5
            bdf_change_D(Dd, order, 0.5)
            W[NEQ] = 0.0
            lu_ok = False
            W[NREJ] += 1
            continue
        safety = 0.9 * (2 * NEWTON_MAXITER + 1) / (2 * NEWTON_MAXITER + n_iter)
        scale = atol + rtol * np.abs(y_new)
        error_norm = rms(error_const[order] * d / scale)
        if error_norm > 1:
            factor = max(MIN_FACTOR, safety * error_norm ** (-1 / (order + 1)))
            h_abs *= factor
            bdf_change_D(Dd, order, factor)
            W[NEQ] = 0.0
            W[NREJ] += 1   # the LU is kept: Newton converged
        else:
            break
    W[NEQ] += 1
    y_old[:] = y
    W[TOLD] = t
    W[TNOW] = t_new
    y[:] = y_new
    W[HABS] = h_abs
    W[LU] = 1.0 if lu_ok else 0.0
    Dd[order + 2] = d - Dd[order + 1]
    Dd[order + 1] = d
    for i in range(order, -1, -1):
        Dd[i] += Dd[i + 1]
    if W[NEQ] < order + 1:
        return 0
    error_m_norm = (rms(error_const[order - 1] * Dd[order] / scale) if order > 1
                    else np.inf)
    error_p_norm = (rms(error_const[order + 1] * Dd[order + 2] / scale) if order < MAX_ORDER
                    else np.inf)
    factors = np.array([bdf_order_factor(error_m_norm, order),
                        bdf_order_factor(error_norm, order + 1),
                        bdf_order_factor(error_p_norm, order + 2)])
    order += int(np.argmax(factors)) - 1
    W[ORDER] = float(order)
    factor = min(MAX_FACTOR, safety * factors.max())
    W[HABS] *= factor
    bdf_change_D(Dd, order, factor)
    W[NEQ] = 0.0
    W[LU] = 0.0
    return 0


def bdf_dense(W, Ar, Ts, X, D, M, H, P, FB, minor):
    """X[k] ← BdfDenseOutput at Ts[k]: D[0] + Σ D[i+1]·Π_{j≤i} (t − (t_n − j·h))/((j+1)·h),
    with the order and step size the last step left for the next (D is rescaled to it)."""
    Dd = Ar[3]
    order = int(W[ORDER])
    h, t = W[HABS], W[TNOW]
    for k in range(Ts.size):
        acc = np.zeros(Dd.shape[1])
        p = 1.0
        for i in range(order):
            p *= (Ts[k] - (t - h * i)) / (h * (1 + i))
            acc += Dd[i + 1] * p
        X[k] = acc + Dd[0]
    return X


COMPILED = (initial_step, radau_jac, bdf_R, bdf_change_D, bdf_start, bdf_newton,
            bdf_order_factor, bdf_advance, bdf_dense)


@functools.cache   # read once a process (inspect's tokenizer)
def source() -> str:
    """The compiled functions' source, with the constants they read."""
    head = [f"NEWTON_TOL, LU, NJEV, JFAC, NEQ = {NEWTON_TOL}, {LU}, {NJEV}, {JFAC}, {NEQ}",
            f"MAX_ORDER = {MAX_ORDER!r}", f"NEWTON_MAXITER = {NEWTON_MAXITER!r}",
            f"MIN_FACTOR = {MIN_FACTOR!r}", f"MAX_FACTOR = {MAX_FACTOR!r}", f"EPS = {EPS!r}",
            *(f"{name} = {float(value)!r}" for name, value in native_radau.NUM_JAC.items())]
    return "\n".join(head) + "\n\n\n" + "\n\n".join(inspect.getsource(f) for f in COMPILED)
