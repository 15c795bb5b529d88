"""Linearising the flagship: diagrams/hat.yaml at rest (goal: under 2 s), as a table.

Times the stages (load + compile, the steady-state solve, the Jacobians and their
interconnection) of `linearize(model, ["id_command.out"], ["arm.q"])`, the best of a
few repeats.

    python benchmarks/linearize.py [--repeats N]
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

import blocksim
from blocksim.linear.operating_point import operating_point

HAT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "diagrams", "hat.yaml")
AT_REST = {"sea_state_on": 0, "hand_motion_on": 0}
GOAL = 2.0   # s


def best(fn, repeats):
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        value = fn()
        times.append(time.perf_counter() - start)
    return min(times), value


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    repeats = parser.parse_args(argv).repeats
    t_compile, model = best(lambda: blocksim.load(HAT, AT_REST).compile(), repeats)

    t_steady, point = best(lambda: operating_point(model, None), repeats)
    t_total, lin = best(lambda: blocksim.linearize(model, ["id_command.out"], ["arm.q"]), repeats)
    t_at, _ = best(lambda: blocksim.linearize(model, ["id_command.out"], ["arm.q"], at=point),
                   repeats)
    rows = [("load + compile hat.yaml", t_compile),
            ("steady state (the file's steady_state)", t_steady),
            ("linearize at a given point (Jacobians + wiring)", t_at),
            ("linearize at rest (steady state included)", t_total)]
    print(f"linearize diagrams/hat.yaml: {len(lin.states)} states, {len(lin.inputs)} inputs, "
          f"{len(lin.outputs)} outputs, {len(model.blocks)} blocks (best of {repeats})")
    print(f"{'stage':<50} {'time [s]':>10}")
    for name, value in rows:
        print(f"{name:<50} {value:>10.4f}")
    methods = {}
    for method in lin.report.values():
        methods[method] = methods.get(method, 0) + 1
    print("blocks by method: " + ", ".join(f"{k} {v}" for k, v in sorted(methods.items())))
    verdict = "meets" if t_total < GOAL else "MISSES"
    print(f"linearize at rest: {t_total:.3f} s, {verdict} the goal of {GOAL:g} s "
          f"({np.round(t_total / GOAL, 3)} of it)")


if __name__ == "__main__":
    main()
