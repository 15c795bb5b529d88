"""blocksim against PathSim (issue 17's row "PathSim, MSD rk4 1 ms": accelerated ≥ 100×).

The README's driven mass-spring-damper m·x'' + c·x' + k·x = sin(t) (m = 1 kg,
c = 0.5 N·s/m, k = 4 N/m, at rest at t = 0), classical RK4 at dt = 1 ms for 100 s, built
block by block in both tools (a sine source, a sum, a 1/m gain, two integrators, the c
and k gains), every step recorded. All in this process: PathSim, blocksim's normal mode
and its accelerated mode (compiled before it is timed; the compile is shown apart). The
final x is compared between the tools and with the analytic solution.

    pip install -e '.[bench]'            # PathSim is the optional extra `bench`
    python benchmarks/vs_pathsim.py [--quick]     # --quick: 10 s instead of 100 s

(Not named pathsim.py: run as a script, that file would shadow the package.)
"""

from __future__ import annotations

import math
import os
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "examples"))
from msd_api import build  # noqa: E402

from blocksim import simulate  # noqa: E402

M, C, K = 1.0, 0.5, 4.0     # kg, N·s/m, N/m
DT = 1e-3                   # s

INSTALL = ("PathSim is not installed: pip install -e '.[bench]' (the optional extra `bench`, "
           "or pip install pathsim), then run this again.")


def analytic_x(t, m=M, c=C, k=K):
    """x(t) in m of m·x'' + c·x' + k·x = sin(t), x(0) = x'(0) = 0: the steady state
    A·sin t + B·cos t plus the decaying transient e^(−σt)(C1 cos ωd t + C2 sin ωd t)."""
    d = (k - m) ** 2 + c ** 2
    a, b = (k - m) / d, -c / d
    sigma = c / (2 * m)
    wd = math.sqrt(k / m - sigma ** 2)
    c1 = -b
    c2 = (sigma * c1 - a) / wd
    return (a * math.sin(t) + b * math.cos(t)
            + math.exp(-sigma * t) * (c1 * math.cos(wd * t) + c2 * math.sin(wd * t)))


def pathsim_msd(t_final):
    """(seconds, final time, final x) of the MSD in PathSim with its RK4 at DT."""
    import numpy as np
    from pathsim import Connection, Simulation
    from pathsim.blocks import Adder, Amplifier, Integrator, Scope, Source
    from pathsim.solvers import RK4
    force = Source(np.sin)                 # sin(t) N
    total = Adder("+--")                   # sin(t) − c·v − k·x
    acc = Amplifier(1.0 / M)
    v, x = Integrator(0.0), Integrator(0.0)
    damping, spring = Amplifier(C), Amplifier(K)
    scope = Scope()
    connections = [Connection(force, total), Connection(damping, total[1]),
                   Connection(spring, total[2]), Connection(total, acc), Connection(acc, v),
                   Connection(v, x, damping), Connection(x, spring, scope)]
    sim = Simulation([force, total, acc, v, x, damping, spring, scope], connections, dt=DT,
                     Solver=RK4, log=False)
    start = time.perf_counter()
    sim.run(duration=t_final)
    seconds = time.perf_counter() - start
    t, data = scope.read()
    return seconds, float(t[-1]), float(np.asarray(data)[0][-1])


def blocksim_msd(t_final, mode):
    """(seconds, final time, final x) of the MSD in blocksim, rk4 at DT, in `mode`."""
    model = build(M, C, K).compile()
    start = time.perf_counter()
    r = simulate(model, t_final=t_final, solver="rk4", dt=DT, mode=mode)
    return time.perf_counter() - start, float(r.t[-1]), float(r["x.out"][-1])


def compile_seconds():
    """A first accelerated run of a fresh model (1 step): the compile, or the load of
    the compiled code from the disk cache."""
    start = time.perf_counter()
    r = simulate(build(M, C, K).compile(), t_final=DT, solver="rk4", dt=DT, mode="accelerated")
    return time.perf_counter() - start, r.stats["compiled"]


def main(quick=False):
    t_final = 10.0 if quick else 100.0
    try:
        import pathsim
    except ImportError:
        print(INSTALL)
        return None
    compiled_s, compiled = compile_seconds()
    rows = [(f"PathSim {pathsim.__version__}", *pathsim_msd(t_final)),
            ("blocksim normal", *blocksim_msd(t_final, "normal")),
            ("blocksim accelerated", *blocksim_msd(t_final, "accelerated"))]
    pathsim_s = rows[0][1]
    accel_x = rows[2][3]
    case = f"MSD, rk4 dt = 1 ms, {t_final:g} s"
    head = (f"{case:28s} {'seconds':>9s} {'PathSim/this':>12s} "
            f"{'t end − T s':>11s} {'x(t end) m':>22s} {'|x − exact|':>11s} {'|x − accel|':>11s}")
    print(head)
    print("-" * len(head))
    for name, seconds, t_end, x in rows:
        print(f"{name:28s} {seconds:9.3f} {pathsim_s / seconds:12.1f} {t_end - t_final:11.1e} "
              f"{x:22.15e} {abs(x - analytic_x(t_end)):11.1e} {abs(x - accel_x):11.1e}")
    print(f"\naccelerated compile (first run, {'compiled' if compiled else 'from the disk cache'}):"
          f" {compiled_s:.2f} s, not in the row above; goal: accelerated ≥ 100× faster than "
          f"PathSim, measured {pathsim_s / rows[2][1]:.0f}×; normal "
          f"{pathsim_s / rows[1][1]:.1f}×.")
    print("exact: the analytic solution at each tool's final time. PathSim advances its clock "
          "by adding dt each step (rounded each time), blocksim takes t = k·dt: 't end − T' "
          "shows the drift, and the force sin(t) is read on each tool's clock.")
    return {"pathsim": pathsim_s, "normal": rows[1][1], "accelerated": rows[2][1],
            "x": {name: x for name, _, _, x in rows}}


if __name__ == "__main__":
    main(quick="--quick" in sys.argv)
