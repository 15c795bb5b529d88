"""scipy's explicit embedded Runge–Kutta methods (RK23, RK45, DOP853), written for numba.

The same algorithm as `scipy/integrate/_ivp/rk.py` (scipy 1.17), step for step: its
tableaux (read from scipy's classes, `tableau()`), `rk_step`'s stages, the error norm
`norm(error / scale)` with `norm(x) = ‖x‖₂ / √n`, DOP853's own 5(3) estimator,
`select_initial_step` (`common.py`), the step-size rule with SAFETY, MIN_FACTOR and
MAX_FACTOR and a rejected step's `factor ≤ 1`, and the dense output from the `P`
matrix (DOP853: its three extra stages and `D` matrix). Only the rounding of sums
differs (loops here, BLAS's `dot` there).

The functions that evaluate the derivatives call the diagram's `minor` pass, their last
argument (a numba first-class function): they are compiled once, in a module of their
own shared by every diagram whose passes take arguments of the same types
(variable_step.py). The solver's state lives in arrays the Python stepper holds, so a step
the Python loop takes and a native segment's steps continue one another:

    W: the scalars (slots below); Ar = (y, f, y_old, K, atol, A, B, C, E, E3, Pd, A_x,
    C_x, Dd, F, work): state, derivative, last step's start, stages, absolute tolerances,
    the tableau, DOP853's extra stages (empty otherwise) and the dense output's rows F.
"""

from __future__ import annotations

import functools
import inspect

import numpy as np
from scipy.integrate import DOP853, RK23, RK45
from scipy.integrate._ivp import dop853_coefficients

from .native_common import (HABS, INIT, NRHS, NREJ, RTOL, TNOW, TB, TOLD, FIRST, MAXS, HPREV,
                            DENSE, ORDER, rms)

SAFETY = 0.9       # rk.py's
MIN_FACTOR = 0.2
MAX_FACTOR = 10.0
DOP = 16           # W slot: 1.0 for DOP853


def tableau(method):
    """The arrays of Ar after the state ones (A, B, C, E, E3, P, A_extra, C_extra, D) of
    scipy's class, and (n_stages, error estimator order)."""
    cls = {"rk23": RK23, "rk45": RK45, "dop853": DOP853}[method]
    if cls is DOP853:
        c = dop853_coefficients
        arrays = (c.A[:cls.n_stages, :cls.n_stages], c.B, c.C[:cls.n_stages], c.E5, c.E3,
                  np.zeros((cls.n_stages + 1, 1)), c.A[cls.n_stages + 1:], c.C[cls.n_stages + 1:],
                  c.D)
    else:
        arrays = (cls.A, cls.B, cls.C, cls.E, np.zeros(cls.n_stages + 1), cls.P,
                  np.zeros((0, cls.n_stages + 1)), np.zeros(0), np.zeros((0, cls.n_stages + 1)))
    arrays = tuple(np.ascontiguousarray(a, dtype=float) for a in arrays)
    return arrays, cls.n_stages, cls.error_estimator_order


def arrays(method, n, atol):
    """Ar for `method` over n states."""
    tab, n_stages, _ = tableau(method)
    k_rows = (dop853_coefficients.N_STAGES_EXTENDED if method == "dop853" else n_stages + 1)
    f_rows = (dop853_coefficients.INTERPOLATOR_POWER if method == "dop853"
              else tab[5].shape[1])
    return (np.zeros(n), np.zeros(n), np.zeros(n), np.zeros((k_rows, n)),
            np.broadcast_to(np.asarray(atol, dtype=float), (n,)).copy(), *tab,
            np.zeros((f_rows, n)), np.zeros(n))


# ---- compiled once (`minor`: the diagram's pass, a first-class function argument) ----

def initial_step(t, y, f, t_bound, max_step, order, rtol, atol, D, M, H, P, FB, minor):
    """scipy's select_initial_step (Hairer, Nørsett & Wanner I, II.4), one evaluation."""
    n = y.size
    interval = abs(t_bound - t)
    if interval == 0.0:
        return 0.0
    scale = atol + np.abs(y) * rtol
    d0 = rms(y / scale)
    d1 = rms(f / scale)
    if d0 < 1e-5 or d1 < 1e-5:
        h0 = 1e-6
    else:
        h0 = 0.01 * d0 / d1
    h0 = min(h0, interval)
    f1 = minor(t + h0, y + h0 * f, D, M, H, P, FB)
    d2 = rms((f1 - f) / scale) / h0
    if d1 <= 1e-15 and d2 <= 1e-15:
        h1 = max(1e-6, h0 * 1e-3)
    else:
        h1 = (0.01 / max(d1, d2)) ** (1 / (order + 1))
    if n == 0:
        return np.inf
    return min(100 * h0, h1, interval, max_step)


def rk_start(W, Ar, D, M, H, P, FB, minor):
    """RungeKutta.__init__ at (W[TNOW], y): f, and the first step size."""
    y, f, atol = Ar[0], Ar[1], Ar[4]
    t = W[TNOW]
    f[:] = minor(t, y, D, M, H, P, FB)
    W[NRHS] += 1
    if W[FIRST] > 0:
        W[HABS] = min(W[FIRST], max(W[TB] - t, 1e-300))
    else:
        W[HABS] = initial_step(t, y, f, W[TB], W[MAXS], W[ORDER], W[RTOL], atol,
                               D, M, H, P, FB, minor)
        W[NRHS] += 1
    W[INIT] = 0.0


def rk_error_norm(W, K, E, E3, h, scale):
    """‖error / scale‖ as scipy's `_estimate_error_norm` (DOP853: its own)."""
    n, s = K.shape[1], E.size
    if W[DOP] == 0.0:
        acc = 0.0
        for i in range(n):
            e = 0.0
            for j in range(s):
                e += K[j, i] * E[j]
            v = e * h / scale[i]
            acc += v * v
        return np.sqrt(acc) / n ** 0.5
    e5, e3 = 0.0, 0.0
    for i in range(n):
        a, b = 0.0, 0.0
        for j in range(s):
            a += K[j, i] * E[j]
            b += K[j, i] * E3[j]
        a /= scale[i]
        b /= scale[i]
        e5 += a * a
        e3 += b * b
    if e5 == 0 and e3 == 0:
        return 0.0
    return abs(h) * e5 / np.sqrt((e5 + 0.01 * e3) * n)


def rk_advance(W, Ar, D, M, H, P, FB, minor):
    """One accepted step (RungeKutta._step_impl): 0, or 1 if the step size fell below
    10 ulp of t (scipy's TOO_SMALL_STEP)."""
    y, f, y_old, K, atol, A, B, C, E, E3 = Ar[:10]
    if W[INIT] != 0.0:
        rk_start(W, Ar, D, M, H, P, FB, minor)
    t, rtol, t_bound = W[TNOW], W[RTOL], W[TB]
    n, s_count = y.size, B.size
    exponent = -1.0 / (W[ORDER] + 1)
    min_step = 10 * abs(np.nextafter(t, np.inf) - t)
    h_abs = W[HABS]
    if h_abs > W[MAXS]:
        h_abs = W[MAXS]
    elif h_abs < min_step:
        h_abs = min_step
    rejected = False
    dy = np.empty(n)
    while True:
        if h_abs < min_step:
            return 1
        t_new = t + h_abs
        if t_new - t_bound > 0:
            t_new = t_bound
        h = t_new - t
        h_abs = abs(h)
        K[0] = f
        for s in range(1, s_count):
            dy[:] = 0.0
            for j in range(s):
                dy += K[j] * A[s, j]
            K[s] = minor(t + C[s] * h, y + dy * h, D, M, H, P, FB)
        dy[:] = 0.0
        for j in range(s_count):
            dy += K[j] * B[j]
        y_new = y + h * dy
        f_new = minor(t + h, y_new, D, M, H, P, FB)
        K[s_count] = f_new
        W[NRHS] += s_count
        scale = atol + np.maximum(np.abs(y), np.abs(y_new)) * rtol
        error_norm = rk_error_norm(W, K[:s_count + 1], E, E3, h, scale)
        if error_norm < 1:
            if error_norm == 0:
                factor = MAX_FACTOR
            else:
                factor = min(MAX_FACTOR, SAFETY * error_norm ** exponent)
            if rejected:
                factor = min(1.0, factor)
            h_abs *= factor
            break
        h_abs *= max(MIN_FACTOR, SAFETY * error_norm ** exponent)
        rejected = True
        W[NREJ] += 1
    W[HPREV] = h
    y_old[:] = y
    W[TOLD] = t
    W[TNOW] = t_new
    y[:] = y_new
    W[HABS] = h_abs
    f[:] = f_new
    W[DENSE] = 0.0
    return 0


def rk_dense(W, Ar, Ts, X, D, M, H, P, FB, minor):
    """X[k] ← the last step's dense output at Ts[k] (scipy's RkDenseOutput, DOP853's
    Dop853DenseOutput with its three extra stages, evaluated once a step)."""
    y, f, y_old, K, Pd, A_x, C_x, Dd, F = (Ar[0], Ar[1], Ar[2], Ar[3], Ar[10], Ar[11],
                                           Ar[12], Ar[13], Ar[14])
    t_old, t = W[TOLD], W[TNOW]
    h = t - t_old
    if W[DENSE] == 0.0:
        s_ext = Ar[6].size + 1
        if W[DOP] != 0.0:
            hp = W[HPREV]
            for r in range(A_x.shape[0]):
                s = s_ext + r
                dy = np.zeros(y.size)
                for j in range(s):
                    dy += K[j] * A_x[r, j]
                K[s] = minor(t_old + C_x[r] * hp, y_old + dy * hp, D, M, H, P, FB)
            W[NRHS] += A_x.shape[0]
            delta = y - y_old
            F[0] = delta
            F[1] = hp * K[0] - delta
            F[2] = 2 * delta - hp * (f + K[0])
            for r in range(Dd.shape[0]):
                acc = np.zeros(y.size)
                for j in range(Dd.shape[1]):
                    acc += Dd[r, j] * K[j]
                F[3 + r] = hp * acc
        else:
            for r in range(F.shape[0]):   # Q = K.T·P, stored transposed
                acc = np.zeros(y.size)
                for j in range(s_ext):
                    acc += K[j] * Pd[j, r]
                F[r] = acc
        W[DENSE] = 1.0
    for k in range(Ts.size):
        if h == 0.0:
            X[k] = y
            continue
        x = (Ts[k] - t_old) / h
        if W[DOP] != 0.0:
            v = np.zeros(y.size)
            for i in range(F.shape[0]):
                v += F[F.shape[0] - 1 - i]
                if i % 2 == 0:
                    v *= x
                else:
                    v *= 1 - x
            X[k] = v + y_old
        else:
            v = np.zeros(y.size)
            p = 1.0
            for r in range(F.shape[0]):
                p *= x
                v += F[r] * p
            X[k] = h * v + y_old
    return X


PREFIX = "rk"
HELPERS: dict = {}


def configure(W, method, rtol):
    """The method's constants in W."""
    W[ORDER] = tableau(method)[2]
    W[DOP] = 1.0 if method == "dop853" else 0.0


def restart(W, Ar):
    """Nothing besides W[INIT]: the next step starts afresh (a new scipy solver)."""


def jacobians(W):
    return 0


COMPILED = (initial_step, rk_start, rk_error_norm, rk_advance, rk_dense)


@functools.cache   # read once a process (inspect's tokenizer: ~40 ms)
def source() -> str:
    """The compiled functions' source, with the constants they read."""
    head = [f"SAFETY = {SAFETY!r}", f"MIN_FACTOR = {MIN_FACTOR!r}",
            f"MAX_FACTOR = {MAX_FACTOR!r}", f"DOP = {DOP!r}"]
    return "\n".join(head) + "\n\n\n" + "\n\n".join(inspect.getsource(f) for f in COMPILED)
