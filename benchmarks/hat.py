"""The flagship's speed: the 120-s HAT run per solver, against a hand-written RHS.

    python benchmarks/hat.py [--quick]

Runs diagrams/hat.yaml (sea state 5 and the hand's sines) for 120 s with each solver
and the hand-written monolithic model of benchmarks/hat_reference.py (same equations,
one function) under scipy's solve_ivp, from the same rest state, in this process.
Prints wall time, steps, RHS evaluations, µs per evaluation and the ratio to the
hand-written model under the same method, and the largest tip difference to a tight
reference run (rtol 1e-9).
"""

from __future__ import annotations

import os
import sys
import time
import warnings

import numpy as np
from scipy.integrate import solve_ivp

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

import blocksim  # noqa: E402
from hat_reference import HatReference  # noqa: E402

DIAGRAM = os.path.join(HERE, "..", "diagrams", "hat.yaml")


def main(quick=False):
    t_final = 20.0 if quick else 120.0
    grid = np.linspace(0.0, t_final, int(t_final * 10) + 1)
    model = blocksim.load(DIAGRAM).compile()
    tight = blocksim.simulate(model, t_final=t_final, solver="radau", rtol=1e-9, atol=1e-9,
                              output_times=grid)
    x0 = tight.states[0]
    ref = HatReference(seed=1)
    rows = []
    baseline = {}
    for method in ("BDF", "Radau", "LSODA"):
        start = time.perf_counter()
        calls = [0]

        def fun(t, x):
            calls[0] += 1
            return ref(t, x)
        sol = solve_ivp(fun, (0.0, t_final), x0, method=method, rtol=1e-6, atol=1e-6,
                        max_step=t_final / 50, t_eval=grid)
        wall = time.perf_counter() - start
        baseline[method.lower()] = wall
        err = np.max(np.abs(ref.tip(sol.y.T) - tight["arm.tip"]))
        rows.append((f"hand-written {method}", wall, None, calls[0], None, err))
    cases = [("bdf", {"rtol": 1e-6, "atol": 1e-6}), ("radau", {"rtol": 1e-6, "atol": 1e-6}),
             ("lsoda", {"rtol": 1e-6, "atol": 1e-6}), ("rk4", {"dt": 4e-3}),
             ("radau", {"rtol": 1e-6, "atol": 1e-6, "mode": "accelerated"}),
             ("rk4", {"dt": 4e-3, "mode": "accelerated"})]
    with warnings.catch_warnings():   # the fallbacks' warning; compiled (or loaded) first
        warnings.simplefilter("ignore")
        blocksim.simulate(model, t_final=0.1, solver="radau", mode="accelerated",
                          output_times=[0.0, 0.05, 0.1])
        blocksim.simulate(model, t_final=0.1, solver="rk4", dt=4e-3, mode="accelerated",
                          output_times=[0.0, 0.05, 0.1])
    for solver, opts in cases:
        start = time.perf_counter()
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            r = blocksim.simulate(model, t_final=t_final, solver=solver, output_times=grid,
                                  **opts)
        wall = time.perf_counter() - start
        err = np.max(np.abs(r["arm.tip"] - tight["arm.tip"]))
        label = " dt=4ms" if solver == "rk4" else " rtol=1e-6"
        rows.append((f"blocksim {solver}{label}" + (" accel" if "mode" in opts else ""),
                     wall, r.stats["steps"], r.stats["rhs_evaluations"],
                     wall / baseline[solver] if solver in baseline else None, err))
    print(f"HAT flagship, {t_final:g} s simulated (sea state 5 and hand motion), "
          f"{model.n_states} states, {len(model.blocks)} blocks")
    head = (f"{'run':32s} {'wall s':>7s} {'steps':>7s} {'RHS evals':>10s} {'µs/eval':>8s} "
            f"{'× hand-written':>15s} {'max |tip - ref| m':>18s}")
    print(head)
    print("-" * len(head))
    for name, wall, steps, evals, ratio, err in rows:
        ratio_text = f"{ratio:15.2f}" if ratio is not None else f"{'':15s}"
        steps_text = f"{steps:7d}" if steps is not None else f"{'-':>7s}"
        print(f"{name:32s} {wall:7.2f} {steps_text} {evals:10d} {wall / evals * 1e6:8.0f} "
              f"{ratio_text} {err:18.1e}")
    print("\n× hand-written: wall time over the hand-written model's under the same scipy "
          "method (solve_ivp does not count its steps).\nref: a blocksim radau run at rtol 1e-9; "
          "µs/eval includes the solver's own work.")


if __name__ == "__main__":
    main(quick="--quick" in sys.argv)
