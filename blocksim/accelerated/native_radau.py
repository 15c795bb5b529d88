"""scipy's Radau IIA (order 5) written for numba: the same algorithm as
`scipy/integrate/_ivp/radau.py` (scipy 1.17), step for step.

`solve_collocation_system`'s simplified Newton iteration on the transformed system (one
real and one complex LU of `MU/h·I − J`, NEWTON_MAXITER = 6, the convergence-rate
tests against `newton_tol = max(10·EPS/rtol, min(0.03, √rtol))`), its prediction of the
stages from the last step's collocation polynomial, the error estimate (solved with the
real LU, re-estimated after a rejection), `predict_factor`'s predictive (Gustafsson)
step-size controller with scipy's safety factor, the Jacobian's reuse rules (a fresh
one when Newton fails on a stale one; recomputed after a step whose Newton took more
than two iterations at a rate above 1e-3; the LU kept while the step size would change
by less than 1.2×), and the dense output `Z.T·P`. The Jacobian is scipy's dense
`num_jac` (`common.py`: its step factors kept from call to call, a column whose
difference is too small re-tried with a 10× step). The LU is a partial-pivoting
factorisation (pivot: the largest |re| + |im|, as LAPACK's getrf picks it) and
plain_lu.py's compiled substitutions. Only rounding differs from scipy's (loops here,
BLAS and LAPACK there).

Ar = (y, f, y_old, Z, atol, J, LU_real, piv_real, LU_complex, piv_complex, Q, factor,
F, work, C, E, T, TI, P): the state, its derivative, the last step's start, its
stages, the absolute tolerances, the Jacobian, the LUs, the dense output's rows, num_jac's
factors, work arrays and scipy's constants.
"""

from __future__ import annotations

import functools
import inspect

import numpy as np
from numba import njit
from scipy.integrate._ivp import radau as scipy_radau
from scipy.integrate._ivp.common import (NUM_JAC_DIFF_BIG, NUM_JAC_DIFF_REJECT,
                                         NUM_JAC_DIFF_SMALL, NUM_JAC_FACTOR_DECREASE,
                                         NUM_JAC_FACTOR_INCREASE, NUM_JAC_MIN_FACTOR)

from .native_common import (HABS, INIT, NRHS, NREJ, RTOL, TNOW, TB, TOLD, FIRST, MAXS,
                            rms)
from .native_rk import initial_step
from .plain_lu import _substitute

PREFIX = "radau"
HOLD, ENOLD, NEWTON_TOL, SOL, LU, CURJAC, NJEV, JFAC = range(13, 21)   # W's own slots
NEWTON_MAXITER = scipy_radau.NEWTON_MAXITER
MIN_FACTOR = scipy_radau.MIN_FACTOR
MAX_FACTOR = float(scipy_radau.MAX_FACTOR)
EPS = float(np.finfo(float).eps)
MU_REAL = float(scipy_radau.MU_REAL)
MU_COMPLEX = complex(scipy_radau.MU_COMPLEX)
NUM_JAC = {"NUM_JAC_DIFF_REJECT": NUM_JAC_DIFF_REJECT, "NUM_JAC_DIFF_SMALL": NUM_JAC_DIFF_SMALL,
           "NUM_JAC_DIFF_BIG": NUM_JAC_DIFF_BIG, "NUM_JAC_MIN_FACTOR": NUM_JAC_MIN_FACTOR,
           "NUM_JAC_FACTOR_INCREASE": NUM_JAC_FACTOR_INCREASE,
           "NUM_JAC_FACTOR_DECREASE": NUM_JAC_FACTOR_DECREASE}
substitute = _substitute


@njit   # compiled into the generated modules that call it (cached with them)
def lu_factor_into(a, piv):
    """a ← its LU factors with partial pivoting, as scipy.linalg.lu_factor's (lu, piv):
    row k was interchanged with row piv[k]. A zero pivot is left in place (the
    substitution then gives non-finite values, which fail the Newton iteration)."""
    n = a.shape[0]
    for k in range(n):
        p, big = k, abs(a[k, k].real) + abs(a[k, k].imag)
        for i in range(k + 1, n):
            v = abs(a[i, k].real) + abs(a[i, k].imag)
            if v > big:
                p, big = i, v
        piv[k] = p
        if p != k:
            for j in range(n):
                a[k, j], a[p, j] = a[p, j], a[k, j]
        pivot = a[k, k]
        if pivot == 0:
            continue
        for i in range(k + 1, n):
            a[i, k] /= pivot
            lik = a[i, k]
            if lik != 0:
                for j in range(k + 1, n):
                    a[i, j] -= lik * a[k, j]


@njit   # compiled into the generated modules that call it (cached with them)
def predict_factor(h_abs, h_abs_old, error_norm, error_norm_old):
    """scipy's predict_factor (NaN for its None)."""
    if np.isnan(error_norm_old) or np.isnan(h_abs_old) or error_norm == 0:
        multiplier = 1.0
    else:
        multiplier = h_abs / h_abs_old * (error_norm_old / error_norm) ** 0.25
    if error_norm == 0:
        return np.inf
    return min(1.0, multiplier) * error_norm ** -0.25


HELPERS = {"lu_factor_into": lu_factor_into, "predict_factor": predict_factor,
           "substitute": _substitute}


def arrays(method, n, atol):
    """Ar over n states."""
    r = scipy_radau
    return (np.zeros(n), np.zeros(n), np.zeros(n), np.zeros((3, n)),
            np.broadcast_to(np.asarray(atol, dtype=float), (n,)).copy(), np.zeros((n, n)),
            np.zeros((n, n)), np.zeros(n, dtype=np.int64), np.zeros((n, n), dtype=complex),
            np.zeros(n, dtype=np.int64), np.zeros((3, n)), np.zeros(n), np.zeros((3, n)),
            np.zeros((3, n)), r.C.copy(), r.E.copy(), r.T.copy(), r.TI.copy(), r.P.copy())


def configure(W, method, rtol):
    W[NEWTON_TOL] = max(10 * EPS / rtol, min(0.03, rtol ** 0.5))


def restart(W, Ar):
    """A new scipy solver at the next step: no history, no LU, num_jac's factors anew."""
    W[HOLD] = W[ENOLD] = np.nan
    W[SOL] = W[LU] = W[JFAC] = 0.0


def jacobians(W):
    return int(W[NJEV])


# ---- compiled once (`minor`: the diagram's pass, a first-class function argument) ----

def radau_jac(W, Ar, t, y, f, D, M, H, P, FB, minor):
    """J ← scipy's dense num_jac at (t, y) (threshold: atol), its factors kept."""
    atol, J, factor = Ar[4], Ar[5], Ar[11]
    n = y.size
    W[NJEV] += 1
    if W[JFAC] == 0.0:
        factor[:] = EPS ** 0.5
        W[JFAC] = 1.0
    y_scale = np.empty(n)
    h = np.empty(n)
    for i in range(n):
        y_scale[i] = (1.0 if f[i] >= 0 else -1.0) * max(atol[i], abs(y[i]))
        h[i] = (y[i] + factor[i] * y_scale[i]) - y[i]
        while h[i] == 0:
            factor[i] *= 10
            h[i] = (y[i] + factor[i] * y_scale[i]) - y[i]
    max_diff = np.empty(n)
    scale = np.empty(n)
    for j in range(n):
        yj = y.copy()
        yj[j] += h[j]
        fj = minor(t, yj, D, M, H, P, FB)
        k = 0
        for i in range(n):
            J[i, j] = fj[i] - f[i]
            if abs(J[i, j]) > abs(J[k, j]):
                k = i
        max_diff[j] = abs(J[k, j])
        scale[j] = max(abs(f[k]), abs(fj[k]))
    W[NRHS] += n
    for j in range(n):
        if not max_diff[j] < NUM_JAC_DIFF_REJECT * scale[j]:
            continue
        new_factor = NUM_JAC_FACTOR_INCREASE * factor[j]
        h_new = (y[j] + new_factor * y_scale[j]) - y[j]
        yj = y.copy()
        yj[j] += h_new
        fj = minor(t, yj, D, M, H, P, FB)
        W[NRHS] += 1
        diff_new = fj - f
        k = 0
        for i in range(n):
            if abs(diff_new[i]) > abs(diff_new[k]):
                k = i
        max_diff_new = abs(diff_new[k])
        scale_new = max(abs(f[k]), abs(fj[k]))
        if max_diff[j] * scale_new < max_diff_new * scale[j]:
            factor[j] = new_factor
            h[j] = h_new
            J[:, j] = diff_new
            scale[j] = scale_new
            max_diff[j] = max_diff_new
    for j in range(n):
        for i in range(n):
            J[i, j] /= h[j]
        if max_diff[j] < NUM_JAC_DIFF_SMALL * scale[j]:
            factor[j] *= NUM_JAC_FACTOR_INCREASE
        elif max_diff[j] > NUM_JAC_DIFF_BIG * scale[j]:
            factor[j] *= NUM_JAC_FACTOR_DECREASE
        factor[j] = max(factor[j], NUM_JAC_MIN_FACTOR)


def radau_start(W, Ar, D, M, H, P, FB, minor):
    """Radau.__init__ at (W[TNOW], y): f, the first step size, the first Jacobian."""
    y, f, atol = Ar[0], Ar[1], Ar[4]
    t = W[TNOW]
    f[:] = minor(t, y, D, M, H, P, FB)
    W[NRHS] += 1
    if W[FIRST] > 0:
        W[HABS] = min(W[FIRST], max(W[TB] - t, 1e-300))
    else:
        W[HABS] = initial_step(t, y, f, W[TB], W[MAXS], 3, W[RTOL], atol,
                               D, M, H, P, FB, minor)
        W[NRHS] += 1
    radau_jac(W, Ar, t, y, f, D, M, H, P, FB, minor)
    W[CURJAC] = 1.0
    W[INIT] = 0.0


def radau_newton(W, Ar, t, y, h, scale, D, M, H, P, FB, minor):
    """scipy's solve_collocation_system from the stages in Z (their prediction), which
    it overwrites: (converged, iterations, rate; NaN for None)."""
    Z, LUr, pr, LUc, pc, F, Wt = Ar[3], Ar[6], Ar[7], Ar[8], Ar[9], Ar[12], Ar[13]
    C, Tm, TI = Ar[14], Ar[16], Ar[17]
    n = y.size
    m_real = MU_REAL / h
    m_complex = MU_COMPLEX / h
    for i in range(3):
        Wt[i] = TI[i, 0] * Z[0] + TI[i, 1] * Z[1] + TI[i, 2] * Z[2]
    dW_norm_old = np.nan
    rate = np.nan
    converged = False
    k = 0
    f_real = np.empty(n)
    f_complex = np.empty(n, dtype=np.complex128)
    dW = np.empty((3, n))
    for k in range(NEWTON_MAXITER):
        finite = True
        for i in range(3):
            F[i] = minor(t + h * C[i], y + Z[i], D, M, H, P, FB)
            if not np.isfinite(F[i].sum()):
                finite = False
        W[NRHS] += 3
        if not finite:
            break
        for j in range(n):
            f_real[j] = (F[0, j] * TI[0, 0] + F[1, j] * TI[0, 1] + F[2, j] * TI[0, 2]
                         - m_real * Wt[0, j])
            f_complex[j] = (complex(F[0, j] * TI[1, 0] + F[1, j] * TI[1, 1] + F[2, j] * TI[1, 2],
                                    F[0, j] * TI[2, 0] + F[1, j] * TI[2, 1] + F[2, j] * TI[2, 2])
                            - m_complex * complex(Wt[1, j], Wt[2, j]))
        substitute(LUr, pr, f_real)
        substitute(LUc, pc, f_complex)
        for j in range(n):
            dW[0, j] = f_real[j] / scale[j]
            dW[1, j] = f_complex[j].real / scale[j]
            dW[2, j] = f_complex[j].imag / scale[j]
        dW_norm = rms(dW)
        if not np.isnan(dW_norm_old):
            rate = dW_norm / dW_norm_old
        if not np.isnan(rate) and (rate >= 1 or
                                   rate ** (NEWTON_MAXITER - k) / (1 - rate) * dW_norm > tol_of(W)):
            break
        for j in range(n):
            Wt[0, j] += f_real[j]
            Wt[1, j] += f_complex[j].real
            Wt[2, j] += f_complex[j].imag
        for i in range(3):
            Z[i] = Tm[i, 0] * Wt[0] + Tm[i, 1] * Wt[1] + Tm[i, 2] * Wt[2]
        if dW_norm == 0 or (not np.isnan(rate) and rate / (1 - rate) * dW_norm < tol_of(W)):
            converged = True
            break
        dW_norm_old = dW_norm
    return converged, k + 1, rate


def tol_of(W):
    return W[NEWTON_TOL]


def radau_factor(W, Ar, h):
    """The LUs of MU_REAL/h·I − J and MU_COMPLEX/h·I − J."""
    J, LUr, pr, LUc, pc = Ar[5], Ar[6], Ar[7], Ar[8], Ar[9]
    n = J.shape[0]
    for i in range(n):
        for j in range(n):
            LUr[i, j] = -J[i, j]
            LUc[i, j] = -J[i, j]
        LUr[i, i] += MU_REAL / h
        LUc[i, i] += MU_COMPLEX / h
    lu_factor_into(LUr, pr)
    lu_factor_into(LUc, pc)


def radau_predict(W, Ar, t, h):
    """Z ← the stages' first guess: the last step's collocation polynomial at this
    step's nodes minus y (zero after a restart)."""
    y, y_old, Z, Q, C = Ar[0], Ar[2], Ar[3], Ar[10], Ar[14]
    if W[SOL] == 0.0:
        Z[:] = 0.0
        return
    t_sol, h_sol = W[TOLD], W[TNOW] - W[TOLD]
    for i in range(3):
        x = (t + h * C[i] - t_sol) / h_sol
        Z[i] = (Q[0] * x + Q[1] * (x * x) + Q[2] * (x * x * x)) + y_old - y


def radau_advance(W, Ar, D, M, H, P, FB, minor):
    """One accepted step (Radau._step_impl): 0, or 1 if the step size fell below 10 ulp
    of t (scipy's TOO_SMALL_STEP)."""
    y, f, y_old, Z, atol, LUr, pr = Ar[0], Ar[1], Ar[2], Ar[3], Ar[4], Ar[6], Ar[7]
    Q, E, Pm = Ar[10], Ar[15], Ar[18]
    if W[INIT] != 0.0:
        radau_start(W, Ar, D, M, H, P, FB, minor)
    t, rtol, t_bound, max_step = W[TNOW], W[RTOL], W[TB], W[MAXS]
    n = y.size
    min_step = 10 * abs(np.nextafter(t, np.inf) - t)
    if W[HABS] > max_step:
        h_abs, h_abs_old, error_norm_old = max_step, np.nan, np.nan
    elif W[HABS] < min_step:
        h_abs, h_abs_old, error_norm_old = min_step, np.nan, np.nan
    else:
        h_abs, h_abs_old, error_norm_old = W[HABS], W[HOLD], W[ENOLD]
    lu_ok = W[LU] != 0.0
    current_jac = W[CURJAC] != 0.0
    rejected = False
    n_iter, rate, error_norm, safety = 0, np.nan, 0.0, 0.0
    t_new, h = t, 0.0
    y_new = y.copy()
    ZE = np.empty(n)
    while True:
        if h_abs < min_step:
            return 1
        t_new = t + h_abs
        if t_new - t_bound > 0:
            t_new = t_bound
        h = t_new - t
        h_abs = abs(h)
        radau_predict(W, Ar, t, h)
        scale = atol + np.abs(y) * rtol
        converged = False
        while not converged:
            if not lu_ok:
                radau_factor(W, Ar, h)
                lu_ok = True
            converged, n_iter, rate = radau_newton(W, Ar, t, y, h, scale,
                                                   D, M, H, P, FB, minor)
            if not converged:
                if current_jac:
                    break
                radau_jac(W, Ar, t, y, f, D, M, H, P, FB, minor)
                current_jac = True
                lu_ok = False
                radau_predict(W, Ar, t, h)   # scipy's Newton restarts from Z0
        if not converged:
            h_abs *= 0.5
            lu_ok = False
            continue
        y_new = y + Z[2]
        ZE[:] = (Z[0] * E[0] + Z[1] * E[1] + Z[2] * E[2]) / h
        error = f + ZE
        substitute(LUr, pr, error)
        scale = atol + np.maximum(np.abs(y), np.abs(y_new)) * rtol
        error_norm = rms(error / scale)
        safety = 0.9 * (2 * NEWTON_MAXITER + 1) / (2 * NEWTON_MAXITER + n_iter)
        if rejected and error_norm > 1:
            error = minor(t, y + error, D, M, H, P, FB) + ZE
            W[NRHS] += 1
            substitute(LUr, pr, error)
            error_norm = rms(error / scale)
        if error_norm > 1:
            factor = predict_factor(h_abs, h_abs_old, error_norm, error_norm_old)
            h_abs *= max(MIN_FACTOR, safety * factor)
            lu_ok = False
            rejected = True
            W[NREJ] += 1
        else:
            break
    recompute_jac = n_iter > 2 and rate > 1e-3
    factor = predict_factor(h_abs, h_abs_old, error_norm, error_norm_old)
    factor = min(MAX_FACTOR, safety * factor)
    if not recompute_jac and factor < 1.2:
        factor = 1.0
    else:
        lu_ok = False
    f_new = minor(t_new, y_new, D, M, H, P, FB)
    W[NRHS] += 1
    if recompute_jac:
        radau_jac(W, Ar, t_new, y_new, f_new, D, M, H, P, FB, minor)
        current_jac = True
    else:
        current_jac = False
    W[HOLD] = W[HABS]
    W[ENOLD] = error_norm
    W[HABS] = h_abs * factor
    y_old[:] = y
    W[TOLD] = t
    W[TNOW] = t_new
    y[:] = y_new
    f[:] = f_new
    W[LU] = 1.0 if lu_ok else 0.0
    W[CURJAC] = 1.0 if current_jac else 0.0
    for j in range(3):   # the dense output Q = Z.T·P, stored transposed
        Q[j] = Z[0] * Pm[0, j] + Z[1] * Pm[1, j] + Z[2] * Pm[2, j]
    W[SOL] = 1.0
    return 0


def radau_dense(W, Ar, Ts, X, D, M, H, P, FB, minor):
    """X[k] ← the last step's collocation polynomial at Ts[k] (RadauDenseOutput)."""
    y, y_old, Q = Ar[0], Ar[2], Ar[10]
    t_old = W[TOLD]
    h = W[TNOW] - t_old
    for k in range(Ts.size):
        if h == 0.0:
            X[k] = y
            continue
        x = (Ts[k] - t_old) / h
        X[k] = (Q[0] * x + Q[1] * (x * x) + Q[2] * (x * x * x)) + y_old
    return X


COMPILED = (initial_step, radau_jac, radau_start, tol_of, radau_newton, radau_factor,
            radau_predict, radau_advance, radau_dense)


@functools.cache   # read once a process (inspect's tokenizer: ~40 ms)
def source() -> str:
    """The compiled functions' source, with the constants they read."""
    mu = MU_COMPLEX
    head = [f"HOLD, ENOLD, NEWTON_TOL, SOL, LU, CURJAC, NJEV, JFAC = {HOLD}, {ENOLD}, "
            f"{NEWTON_TOL}, {SOL}, {LU}, {CURJAC}, {NJEV}, {JFAC}",
            f"NEWTON_MAXITER = {NEWTON_MAXITER!r}", f"MIN_FACTOR = {MIN_FACTOR!r}",
            f"MAX_FACTOR = {MAX_FACTOR!r}", f"EPS = {EPS!r}",
            f"MU_REAL = {MU_REAL!r}", f"MU_COMPLEX = complex({mu.real!r}, {mu.imag!r})",
            *(f"{name} = {float(value)!r}" for name, value in NUM_JAC.items())]
    return "\n".join(head) + "\n\n\n" + "\n\n".join(inspect.getsource(f) for f in COMPILED)
