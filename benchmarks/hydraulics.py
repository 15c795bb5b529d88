"""Hydraulic position servo for 10 s: blocksim solvers against a hand-written scipy RHS.

The servo of tests/blocks/hydraulics/test_hydraulics_servo.py (P controller → HAT-size
servo valve, τ = 3 ms → cylinder 63.5/35 mm → 100 kg mass, viscous friction 2000 N·s/m),
tracking a 0.5 Hz, ±20 mm sine about mid-stroke. The baseline is the same five
equations (spool, p1, p2, x, v) written as one Python function of (t, y) and given to
scipy.integrate.solve_ivp with the same method, tolerances and max_step; for RK4 the
baseline is the same function in a hand-written RK4 loop at the same step. The largest
stable RK4 step is searched for first. Prints wall time, RHS evaluations (Jacobian
columns included) and ratios blocksim/baseline, plus each run's error in x against a
tight reference. Ratios, not assertions.

    python benchmarks/hydraulics.py
"""

from __future__ import annotations

import math
import time

import numpy as np
from scipy.integrate import solve_ivp

import blocks
from blocks.hydraulics import (HydraulicCylinder, ServoValve, cylinder_areas,
                               hydraulic_equilibrium)
from blocksim import Diagram, SimulationError, simulate

T_FINAL = 10.0
RTOL, ATOL = 1e-6, 1e-6
MAX_STEP = T_FINAL / 50            # blocksim's default, given to solve_ivp too

M, C, X0, AMP, FREQ = 100.0, 2000.0, 0.15, 0.02, 2 * math.pi * 0.5
A1, A2 = cylinder_areas(0.0635, 0.035)
S, V0, BETA = 0.32, 1e-4, 1e9
PS, PR, TAU, I_RATED, PCR2 = 20.7e6, 0.2e6, 3e-3, 0.015, 2e4 ** 2
KV = 38e-3 / 60 / math.sqrt(7e6 / 2)
KP = 0.358                          # A/m: a loop time constant of about 0.1 s
PMIN, PMAX = 0.0, 25e6


def blocksim_model():
    valve = ServoValve(rated_flow=38e-3 / 60, rated_pressure_drop=7e6, rated_current=I_RATED,
                       supply_pressure=PS, return_pressure=PR, time_constant=TAU)
    cyl = HydraulicCylinder(cap_area=A1, rod_side_area=A2, stroke=S, dead_volume_cap=V0,
                            dead_volume_rod=V0, bulk_modulus=BETA, viscous_friction=C)
    eq = hydraulic_equilibrium(valve, cyl, 0.0)
    d = Diagram("servo")
    d.add("cmd", blocks.Sine(amplitude=AMP, frequency=FREQ, bias=X0))
    d.add("err", blocks.Sum("+-"))
    d.add("kp", blocks.Gain(KP))
    d.add("valve", valve)
    d.add("cyl", cyl.with_params(p1_0=eq.p1, p2_0=eq.p2))
    d.add("load", blocks.SFunction(output=lambda t, u, x, dd: (x[0], x[1]),
                                   derivative=lambda t, u, x, dd: (x[1], u[0] / M),
                                   inports=["f"], outports=["x", "v"], feedthrough=False,
                                   x0=[X0, 0.0]))
    d.connect("cmd", "err.in1")
    d.connect("load.x", "err.in2")
    d.connect("err", "kp")
    d.connect("kp", "valve.i")
    for a, b in (("valve.Q1", "cyl.Q1"), ("valve.Q2", "cyl.Q2"), ("cyl.p1", "valve.p1"),
                 ("cyl.p2", "valve.p2"), ("load.x", "cyl.x"), ("load.v", "cyl.v"),
                 ("cyl.force", "load.f")):
        d.connect(a, b)
    return d.compile(), [0.0, eq.p1, eq.p2, X0, 0.0]


class Baseline:
    """The same equations as one hand-written RHS, counting its calls."""

    def __init__(self):
        self.calls = 0

    def __call__(self, t, y):
        self.calls += 1
        u, p1, p2, x, v = y
        sg = math.sqrt
        c = KP * (X0 + AMP * math.sin(FREQ * t) - x) / I_RATED
        c = -1.0 if c < -1.0 else (1.0 if c > 1.0 else c)
        s = -1.0 if u < -1.0 else (1.0 if u > 1.0 else u)
        if s >= 0.0:
            dp_a, dp_b = PS - p1, p2 - PR
            q1 = KV * s * dp_a / sg(sg(dp_a * dp_a + PCR2))
            q2 = -KV * s * dp_b / sg(sg(dp_b * dp_b + PCR2))
        else:
            dp_a, dp_b = p1 - PR, PS - p2
            q1 = KV * s * dp_a / sg(sg(dp_a * dp_a + PCR2))
            q2 = -KV * s * dp_b / sg(sg(dp_b * dp_b + PCR2))
        xc = 0.0 if x < 0.0 else (S if x > S else x)
        r1 = BETA / (V0 + A1 * xc) * (q1 - A1 * v)
        r2 = BETA / (V0 + A2 * (S - xc)) * (q2 + A2 * v)
        if (r1 > 0 and p1 >= PMAX) or (r1 < 0 and p1 <= PMIN):
            r1 = 0.0
        if (r2 > 0 and p2 >= PMAX) or (r2 < 0 and p2 <= PMIN):
            r2 = 0.0
        force = p1 * A1 - p2 * A2 - C * v
        return [(c - u) / TAU, r1, r2, v, force / M]


def rk4_loop(f, y0, dt, grid):
    """Classic RK4 at step dt, sampled at `grid` (a multiple of dt)."""
    n = int(round(T_FINAL / dt))
    y, t = np.array(y0, float), 0.0
    every = int(round((grid[1] - grid[0]) / dt))
    out = [y.copy()]
    for k in range(n):
        k1 = np.asarray(f(t, y))
        k2 = np.asarray(f(t + dt / 2, y + dt / 2 * k1))
        k3 = np.asarray(f(t + dt / 2, y + dt / 2 * k2))
        k4 = np.asarray(f(t + dt, y + dt * k3))
        y = y + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        t = (k + 1) * dt
        if not np.all(np.isfinite(y)):
            raise FloatingPointError(f"RK4 diverged at t = {t:g} s")
        if (k + 1) % every == 0:
            out.append(y.copy())
    return np.array(out)


def largest_stable_rk4_step(model, reference, grid):
    """Largest dt (from a list) whose 10-s run stays finite and within 1e-3·AMP of reference."""
    best = None
    for dt in (1e-3, 2e-3, 2.5e-3, 4e-3, 5e-3, 6.25e-3, 8e-3, 1e-2, 1.25e-2):   # divide 0.1 s
        try:
            r = simulate(model, t_final=T_FINAL, solver="rk4", dt=dt, output_times=grid)
        except SimulationError:
            break
        if np.max(np.abs(r["load.x"] - reference)) > 1e-3 * AMP:
            break
        best = dt
    return best


def main():
    model, y0 = blocksim_model()
    grid = np.linspace(0.0, T_FINAL, 101)
    ref = solve_ivp(Baseline(), (0, T_FINAL), y0, method="Radau", rtol=1e-10, atol=1e-8,
                    t_eval=grid, max_step=MAX_STEP).y[3]
    dt = largest_stable_rk4_step(model, ref, grid)
    rows = []
    for solver, method in (("radau", "Radau"), ("bdf", "BDF"), ("lsoda", "LSODA"), ("rk4", None)):
        kw = dict(dt=dt) if solver == "rk4" else dict(rtol=RTOL, atol=ATOL, max_step=MAX_STEP)
        simulate(model, t_final=0.1, solver=solver, **kw)            # warm up
        t0 = time.perf_counter()
        r = simulate(model, t_final=T_FINAL, solver=solver, output_times=grid, **kw)
        wall = time.perf_counter() - t0
        evals = r.stats["rhs_evaluations"]
        err = np.max(np.abs(r["load.x"] - ref))
        f = Baseline()
        t0 = time.perf_counter()
        if method:
            x_base = solve_ivp(f, (0, T_FINAL), y0, method=method, rtol=RTOL, atol=ATOL,
                               t_eval=grid, max_step=MAX_STEP).y[3]
        else:
            x_base = rk4_loop(f, y0, dt, grid)[:, 3]
        base_wall = time.perf_counter() - t0
        base_err = np.max(np.abs(x_base - ref))
        label = f"rk4 dt={dt * 1e3:g} ms" if solver == "rk4" else solver
        rows.append((label, wall, evals, base_wall, f.calls, err, base_err))

    print(f"hydraulic position servo, {T_FINAL:g} s, rtol {RTOL:g}, atol {ATOL:g} "
          f"(largest stable RK4 step found: {dt * 1e3:g} ms)")
    head = (f"{'solver':<16}{'wall s':>9}{'RHS':>9}{'µs/RHS':>8}{'base s':>9}{'base RHS':>10}"
            f"{'wall ×':>8}{'RHS ×':>7}{'x err m':>10}{'base err':>10}")
    print(head)
    print("-" * len(head))
    for label, wall, evals, bw, bev, err, berr in rows:
        print(f"{label:<16}{wall:>9.3f}{evals:>9d}{wall / evals * 1e6:>8.1f}{bw:>9.3f}{bev:>10d}"
              f"{wall / bw:>8.2f}{evals / bev:>7.2f}{err:>10.1e}{berr:>10.1e}")
    print("base: the same equations hand-written, solve_ivp with the same method "
          "(RK4: a numpy RK4 loop at the same step); × = blocksim / base")


if __name__ == "__main__":
    main()
