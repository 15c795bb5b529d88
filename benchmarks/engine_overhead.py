"""Engine overhead: blocksim against hand-written numpy and scipy versions of the same ODEs.

Two diagrams — the driven mass-spring-damper of the README (7 blocks) and a chain of
50 first-order lags (x' = −x + u, each a Sum and an Integrator: 101 blocks) — each run
with rk4 at dt = 1e-3 and with rk45, beside (a) a hand-written numpy RK4 loop and
(b) a hand-written solve_ivp RHS of the same equations, all in this process. Prints
wall times, ratios to the baselines and µs per block per RHS evaluation.

    python benchmarks/engine_overhead.py [--quick]
"""

from __future__ import annotations

import math
import os
import sys
import time

import numpy as np
from scipy.integrate import solve_ivp

from blocksim import simulate

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "examples"))
from lag_chain import build as build_chain  # noqa: E402
from msd_api import build as build_msd  # noqa: E402


def msd_diagram():
    """The README's mass-spring-damper (examples/msd_api.py): m = 1, c = 0.5, k = 4."""
    return build_msd()


def msd_rhs(t, y):
    x, v = y
    return np.array([v, math.sin(t) - 0.5 * v - 4.0 * x])


def chain_diagram(n=50):
    """n first-order lags in series (examples/lag_chain.py): 2n + 1 blocks."""
    return build_chain(n)


def chain_rhs(t, y):
    u = np.empty_like(y)
    u[0] = 1.0
    u[1:] = y[:-1]
    return u - y


def rk4_loop(f, y0, t_final, dt):
    """The hand-written baseline: classical RK4 with numpy arrays."""
    y, t = np.array(y0, dtype=float), 0.0
    n = int(round(t_final / dt))
    out = np.empty((n + 1, len(y)))
    out[0] = y
    for k in range(n):
        t = k * dt
        k1 = f(t, y)
        k2 = f(t + dt / 2, y + dt / 2 * k1)
        k3 = f(t + dt / 2, y + dt / 2 * k2)
        k4 = f(t + dt, y + dt * k3)
        y = y + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        out[k + 1] = y
    return out


def timed(fn):
    start = time.perf_counter()
    value = fn()
    return time.perf_counter() - start, value


def run_case(name, diagram, rhs, y0, t_final, dt, n_blocks, check_signal, check_index):
    rows = []
    model = diagram.compile()
    w_rk4, r = timed(lambda: simulate(model, t_final=t_final, solver="rk4", dt=dt))
    w_loop, ref = timed(lambda: rk4_loop(rhs, y0, t_final, dt))
    err = abs(r[check_signal][-1] - ref[-1, check_index])
    n_eval = r.stats["rhs_evaluations"]
    rows.append((name, "rk4 dt=1e-3", w_rk4, "numpy RK4 loop", w_loop, n_eval, n_blocks, err))
    w_45, r45 = timed(lambda: simulate(model, t_final=t_final, solver="rk45", rtol=1e-6, atol=1e-9))
    w_ivp, sol = timed(lambda: solve_ivp(rhs, (0, t_final), y0, method="RK45", rtol=1e-6,
                                         atol=1e-9, max_step=t_final / 50))
    err45 = abs(r45[check_signal][-1] - sol.y[check_index, -1])
    rows.append((name, "rk45 rtol=1e-6", w_45, "solve_ivp RK45", w_ivp,
                 r45.stats["rhs_evaluations"], n_blocks, err45))
    return rows


def main(quick=False):
    scale = 0.1 if quick else 1.0
    rows = []
    rows += run_case("mass-spring-damper", msd_diagram(), msd_rhs, [0.0, 0.0], 100.0 * scale,
                     1e-3, 7, "x.out", 0)
    rows += run_case("50-lag chain", chain_diagram(50), chain_rhs, np.zeros(50), 10.0 * scale,
                     1e-3, 101, "x9.out", 9)
    head = (f"{'diagram':20s} {'solver':16s} {'blocksim s':>10s} {'baseline':16s} {'base s':>8s} "
            f"{'ratio':>6s} {'RHS evals':>10s} {'µs/blk/eval':>11s} {'overhead µs':>11s} {'|diff|':>8s}")
    print(head)
    print("-" * len(head))
    for name, solver, w, base, wb, n_eval, n_blocks, err in rows:
        per = w / (n_eval * n_blocks) * 1e6
        over = max(w - wb, 0.0) / (n_eval * n_blocks) * 1e6
        print(f"{name:20s} {solver:16s} {w:10.3f} {base:16s} {wb:8.3f} {w / wb:6.2f} {n_eval:10d} "
              f"{per:11.3f} {over:11.3f} {err:8.1e}")
    print("\nµs/blk/eval: blocksim wall time / (RHS evaluations × blocks), everything included"
          " (solver, major steps, logging).\noverhead µs: the same for the time beyond the "
          "hand-written baseline. |diff|: final-value difference between the two.")


if __name__ == "__main__":
    main(quick="--quick" in sys.argv)
