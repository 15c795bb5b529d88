"""The flagship's RHS by hand in numba: benchmarks/hat_reference.py's equations, compiled.

Two anchors of the flagship study a knowledgeable user would write by hand (issue 25),
over one njit core `hat_rhs(t, x, dx, omega_e, mc, ms)` (x, dx: the 24 states and their
rates in the diagram's layout, see hat_reference.py; SI units throughout):

* `make_rhs(seed, heading)`: rhs(t, x) -> dx for scipy's solve_ivp, run by `run_radau`
  (Radau, rtol = atol = 1e-6, max_step t_final/50: benchmarks/accelerated.py's settings);
* `lsoda_rhs()`: a numba cfunc (numbalsoda.lsoda_sig) for numbalsoda's LSODA, its data
  `lsoda_data(seed, heading)`, run by `run_lsoda` (rtol = atol = 1e-6).

The equations are HatReference's, line by line, with its constants, as scalar code over
float64 arrays. The two library pieces HatReference shares are native here too:

* the sea: `ShipMotion.kernel_params()` gives its sum of sinusoids as arrays, taken out
  of the Python object once: ω_e (N,) rad/s and the cosine and sine coefficients (N, 18)
  of the 18 signals (rad, m; /s; /s²); `sea_at` sums them and applies the 10-s ramp;
* the arm: `SerialArm(method="symbolic")` generates a Python module of straight-line
  float code (blocks/robotics/codegen.py: math.sin/cos, tuples in and out), the very
  functions blocksim's accelerated mode compiles for ManipulatorDynamics; they are
  wrapped in numba.njit as they are (no sympy lambdify needed). The arm is passed
  tuples of floats, so each compiles once whatever the layout of x.

J_v(q_des)·q̇_des = v is solved by Cramer's rule (3×3; the arm is far from singular
here) rather than numba's np.linalg.solve, whose LAPACK binding compiles slowly.
"""

from __future__ import annotations

import functools
import math

import numba
import numpy as np
from hat_reference import (A1, A2, ALPHA, ANGLE, B_H, BETA, C_CYL, C_VANE, D_VANE, FC_CYL,
                           HAND_AMP, HAND_W, I_MAX, I_RATED, K_A, K_H, KD, KI, KP,
                           L_RETRACTED, N_FILTER, P_CR2, PIN_A, PIN_B, PR, PS, SEA_RAMP,
                           STROKE, TAU_SPOOL, TC_VANE, V0_CYL, V0_VANE, VALVE_LEAK, G,
                           M_PAYLOAD, TIP_HOME, hat_arm)
from hat_reference import CI as _CI
from hat_reference import KV as _KV
from hat_reference import PHI0 as _PHI0

from blocks.marine import ShipMotion, destroyer, knots

# numba freezes globals as constants: tuples for hat_reference's lists
KV, CI = tuple(_KV), tuple(_CI)
PHI0 = (0.0, _PHI0[1], _PHI0[2])            # joint 1 has no linkage
HAND_POINT = TIP_HOME + np.array([0, 0, M_PAYLOAD * G / (ALPHA * K_H)])   # m, as HatReference
N_STATES = 24

_arm = hat_arm()._impl.module               # the arm's generated module (ManipulatorDynamics'
fkine = numba.njit(_arm.fkine)              # kernels are made of these functions too)
tip_velocity = numba.njit(_arm.tip_velocity)
jacobian = numba.njit(_arm.jacobian)
forward = numba.njit(_arm.forward)          # (q̈, wrist load force) for τ, sea, tool wrench


def sea_coefficients(seed=1, heading=3 * math.pi / 4):
    """(ω_e (N,) rad/s, cosine and sine coefficients (N, 18)) of HatReference's sea."""
    sea = ShipMotion.from_sea_state(5, speed=knots(20.0), heading=heading, raos=destroyer(),
                                    n_components=100, seed=seed)
    return sea.kernel_params()


@numba.njit
def sea_at(t, omega_e, mc, ms, sea):
    """The 18 sea-state signals at t (s) into `sea`, faded in over SEA_RAMP s."""
    n = omega_e.shape[0]
    c, s = np.empty(n), np.empty(n)
    for k in range(n):
        c[k] = math.cos(omega_e[k] * t)
        s[k] = math.sin(omega_e[k] * t)
    for i in range(18):
        a = 0.0
        b = 0.0
        for k in range(n):
            a += mc[k, i] * c[k]
            b += ms[k, i] * s[k]
        sea[i] = a + b
    if t < SEA_RAMP:
        u = max(t, 0.0) / SEA_RAMP
        r = u ** 3 * (10 - 15 * u + 6 * u * u)
        r1 = 30 * u * u * (1 - u) ** 2 / SEA_RAMP
        r2 = 60 * u * (1 - u) * (1 - 2 * u) / SEA_RAMP ** 2
        for i in range(6):
            p, v, a = sea[i], sea[6 + i], sea[12 + i]
            sea[i] = r * p
            sea[6 + i] = r1 * p + r * v
            sea[12 + i] = r2 * p + 2 * r1 * v + r * a


@numba.njit
def sg(dp):
    return dp / math.sqrt(math.sqrt(dp * dp + P_CR2))


@numba.njit
def valve_flows(u, p1, p2, kv):
    """Flows (m³/s) into chambers 1 and 2 of a servo valve at spool u (-1..1)."""
    u = min(max(u, -1.0), 1.0)
    if u >= 0.0:
        q1 = kv * u * sg(PS - p1)
        q2 = -kv * u * sg(p2 - PR)
    else:
        q1 = kv * u * sg(p1 - PR)
        q2 = -kv * u * sg(PS - p2)
    q1 += VALVE_LEAK * ((PS - p1) - (p1 - PR))
    q2 += VALVE_LEAK * ((PS - p2) - (p2 - PR))
    return q1, q2


@numba.njit
def solve3(J, v0, v1, v2):
    """x with A x = v, A the first 3 rows of the row-major 6×3 Jacobian J (Cramer)."""
    a, b, c, d, e, f, g, h, k = J[0], J[1], J[2], J[3], J[4], J[5], J[6], J[7], J[8]
    A, B, C = e * k - f * h, f * g - d * k, d * h - e * g
    det = a * A + b * B + c * C
    return ((A * v0 + (c * h - b * k) * v1 + (b * f - c * e) * v2) / det,
            (B * v0 + (a * k - c * g) * v1 + (c * d - a * f) * v2) / det,
            (C * v0 + (b * g - a * h) * v1 + (a * e - b * d) * v2) / det)


@numba.njit
def hat_rhs(t, x, dx, omega_e, mc, ms):
    """dx = f(t, x) of the HAT model (HatReference.__call__), sea and hand on."""
    q_des = (x[0], x[1], x[2])
    q = (x[18], x[19], x[20])
    qd = (x[21], x[22], x[23])
    # human: hand on the deck plus its sines, impedance to the tip (N)
    T = fkine(q)
    tip = (T[3], T[7], T[11])
    v_tip = tip_velocity(q, qd)
    f_h = np.empty(3)
    for i in range(3):
        hand = HAND_POINT[i] + HAND_AMP[i] * math.sin(HAND_W[i] * t)
        hand_v = HAND_AMP[i] * HAND_W[i] * math.cos(HAND_W[i] * t)
        f_h[i] = K_H * (hand - tip[i]) + B_H * (hand_v - v_tip[i])
    # joint controllers (A)
    current = np.empty(3)
    for j in range(3):
        e = q_des[j] - q[j]
        integral, filt = x[3 + 2 * j], x[4 + 2 * j]
        v = KP[j] * e + integral + KD[j] * N_FILTER * (e - filt)
        current[j] = min(max(v, -I_MAX), I_MAX)
        dx[3 + 2 * j] = KI[j] * e
        dx[4 + 2 * j] = N_FILTER * (e - filt)
    # joint 1: valve and vane actuator (Pa/s, N·m)
    spool, p1, p2 = x[9], x[10], x[11]
    dx[9] = (min(max(current[0] / I_RATED, -1.0), 1.0) - spool) / TAU_SPOOL
    q1, q2 = valve_flows(spool, p1, p2, KV[0])
    th = min(max(q[0], -ANGLE), ANGLE)
    v1, v2 = V0_VANE + D_VANE * (th + ANGLE), V0_VANE + D_VANE * (ANGLE - th)
    leak = CI[0] * (p1 - p2)
    dx[10] = BETA / v1 * (q1 - D_VANE * qd[0] - leak)
    dx[11] = BETA / v2 * (q2 + D_VANE * qd[0] + leak)
    tau0 = D_VANE * (p1 - p2) - C_VANE * qd[0] - TC_VANE * math.tanh(qd[0] / 0.01)
    # joints 2, 3: valve, cylinder, "theta to L" (N·m)
    tau = np.empty(3)
    for j in range(1, 3):
        k = 12 + 3 * (j - 1)
        spool, p1, p2 = x[k], x[k + 1], x[k + 2]
        dx[k] = (min(max(current[j] / I_RATED, -1.0), 1.0) - spool) / TAU_SPOOL
        q1, q2 = valve_flows(spool, p1, p2, KV[j])
        phi = q[j] + PHI0[j]
        length = math.sqrt(PIN_A ** 2 + PIN_B ** 2 - 2 * PIN_A * PIN_B * math.cos(phi))
        arm_ratio = PIN_A * PIN_B * math.sin(phi) / length          # dL/dθ, m/rad
        ext = min(max(length - L_RETRACTED, 0.0), STROKE)
        vel = arm_ratio * qd[j]
        v1, v2 = V0_CYL + A1 * ext, V0_CYL + A2 * (STROKE - ext)
        leak = CI[j] * (p1 - p2)
        dx[k + 1] = BETA / v1 * (q1 - A1 * vel - leak)
        dx[k + 2] = BETA / v2 * (q2 + A2 * vel + leak)
        force = p1 * A1 - p2 * A2 - C_CYL * vel - FC_CYL * math.tanh(vel / 0.01)
        tau[j] = force * arm_ratio
    # arm on the moving deck; accommodation and resolved rate
    sea = np.empty(18)
    sea_at(t, omega_e, mc, ms, sea)
    qdd, load = forward(q, qd, (tau0, tau[1], tau[2]), sea,
                        (f_h[0], f_h[1], f_h[2], 0.0, 0.0, 0.0))
    for i in range(3):
        dx[18 + i] = qd[i]
        dx[21 + i] = qdd[i]
    velocity = np.empty(3)
    for i in range(3):
        velocity[i] = K_A * (ALPHA * f_h[i] + load[i])
    dx[0], dx[1], dx[2] = solve3(jacobian(q_des), velocity[0], velocity[1], velocity[2])


@numba.njit
def derivatives(t, x, omega_e, mc, ms):
    """hat_rhs into a new array (24,)."""
    dx = np.empty(N_STATES)
    hat_rhs(t, x, dx, omega_e, mc, ms)
    return dx


def make_rhs(seed=1, heading=3 * math.pi / 4):
    """rhs(t, x) -> dx for solve_ivp: HatReference(seed, heading) compiled (t in s)."""
    omega_e, mc, ms = sea_coefficients(seed, heading)

    def rhs(t, x):
        return derivatives(t, x, omega_e, mc, ms)
    return rhs


def output_grid(t_final):
    """benchmarks/accelerated.py's output times: every 0.05 s (s)."""
    return np.linspace(0.0, t_final, int(round(t_final / 0.05)) + 1)


def run_radau(x0, seed=1, heading=3 * math.pi / 4, t_final=120.0, t_eval=None):
    """The numba anchor: solve_ivp's Radau over make_rhs, rtol = atol = 1e-6, max_step
    t_final/50, from x0 (the rest state) to t_final (s); t_eval as solve_ivp's."""
    from scipy.integrate import solve_ivp
    sol = solve_ivp(make_rhs(seed, heading), (0.0, t_final), x0, method="Radau", rtol=1e-6,
                    atol=1e-6, max_step=t_final / 50, t_eval=t_eval)
    assert sol.success, sol.message
    return sol


def lsoda_data(seed=1, heading=3 * math.pi / 4):
    """The cfunc's data: [evaluations so far, N, ω_e (N), cosine (N·18), sine (N·18)]."""
    omega_e, mc, ms = sea_coefficients(seed, heading)
    return np.concatenate([[0.0, omega_e.size], omega_e, mc.ravel(), ms.ravel()])


@functools.cache
def lsoda_rhs():
    """numbalsoda's RHS: a cfunc (t, u, du, p) over hat_rhs, p the lsoda_data (compiled
    on the first call)."""
    from numbalsoda import lsoda_sig

    @numba.cfunc(lsoda_sig)
    def rhs(t, u, du, p):
        n = int(p[1])
        data = numba.carray(p, (2 + 37 * n,))
        data[0] += 1.0
        hat_rhs(t, numba.carray(u, (N_STATES,)), numba.carray(du, (N_STATES,)), data[2:2 + n],
                data[2 + n:2 + 19 * n].reshape((n, 18)), data[2 + 19 * n:].reshape((n, 18)))
    return rhs


def run_lsoda(x0, seed=1, heading=3 * math.pi / 4, t_final=120.0, grid=None):
    """The numbalsoda anchor: LSODA over lsoda_rhs, rtol = atol = 1e-6, from x0 to
    t_final (s) with outputs on `grid` (default output_grid). Returns (states (n_t, 24),
    RHS evaluations)."""
    from numbalsoda import lsoda
    data = lsoda_data(seed, heading)
    grid = output_grid(t_final) if grid is None else grid
    states, ok = lsoda(lsoda_rhs().address, np.array(x0, dtype=float), grid, data=data,
                       rtol=1e-6, atol=1e-6)
    assert ok, "numbalsoda's LSODA failed"
    return states, int(data[0])
