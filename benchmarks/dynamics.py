"""Manipulator dynamics: generated (symbolic) code against the numeric Newton–Euler path.

The 3-DOF HAT arm on a base moving in all six DOF. Prints µs per forward-dynamics
call for the raw generated function, the SerialArm API on both paths, the
(q̈, load force) call a simulator makes every step, and the first derivation (cold
cache in a temporary directory) against a cached load, in a fresh process too.
Ratios, not assertions.

    python benchmarks/dynamics.py [--puma]    (--puma adds the 6-DOF Puma 560)
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time
import timeit

import numpy as np


def per_call(fn, seconds=0.5) -> float:
    """Best-of-5 µs per call of fn()."""
    n = max(1, int(seconds / max(timeit.timeit(fn, number=3) / 3, 1e-7) / 5))
    return min(timeit.repeat(fn, number=n, repeat=5)) / n * 1e6


def bench(name, factory, rows):
    with tempfile.TemporaryDirectory() as tmp:
        os.environ["BLOCKSIM_CACHE"] = tmp
        t0 = time.perf_counter()
        sym = factory("symbolic")
        cold = time.perf_counter() - t0
        t0 = time.perf_counter()
        factory("symbolic")
        warm = time.perf_counter() - t0
        code = (f"import time; t=time.perf_counter(); from blocks.robotics import {factory.__name__} as f; "
                f"t1=time.perf_counter(); f('symbolic'); print(time.perf_counter()-t1)")
        fresh = float(subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                                     env=dict(os.environ), check=True).stdout)
        num = factory("numeric")
        rng = np.random.default_rng(1)
        n = sym.n
        q, qd, tau = rng.normal(0, 1, n), rng.normal(0, 1, n), rng.normal(0, 100, n)
        sea = np.concatenate([rng.normal(0, 0.05, 3), rng.normal(0, 1, 3), rng.normal(0, 0.1, 6),
                              rng.normal(0, 0.5, 6)])
        f = rng.normal(0, 20, 6)
        mod = sym._impl.module
        args = (q.tolist(), qd.tolist(), tau.tolist(), sea.tolist(), f.tolist())
        fw, (ql, qdl, taul, seal, fl) = mod.forward, args
        per_call(lambda: fw(ql, qdl, taul, seal, fl))  # warm up
        raw = per_call(lambda: fw(ql, qdl, taul, seal, fl))
        api = per_call(lambda: sym.forward_dynamics(q, qd, tau, sea, f))
        api_load = per_call(lambda: sym.forward_dynamics_with_load(q, qd, tau, sea, f))
        api_still = per_call(lambda: sym.forward_dynamics(q, qd, tau))
        numeric = per_call(lambda: num.forward_dynamics(q, qd, tau, sea, f))
        numeric_load = per_call(lambda: num.forward_dynamics_with_load(q, qd, tau, sea, f))
        lines = len(sym._impl.source().splitlines())
    rows += [
        (name, "generated forward(), raw lists", f"{raw:9.1f} µs", ""),
        (name, "symbolic  arm.forward_dynamics", f"{api:9.1f} µs", ""),
        (name, "symbolic  ... ship at rest", f"{api_still:9.1f} µs", ""),
        (name, "symbolic  forward_dynamics_with_load", f"{api_load:9.1f} µs", ""),
        (name, "numeric   arm.forward_dynamics", f"{numeric:9.1f} µs", f"{numeric / api:6.1f}x symbolic"),
        (name, "numeric   forward_dynamics_with_load", f"{numeric_load:9.1f} µs",
         f"{numeric_load / api_load:6.1f}x symbolic"),
        (name, "first derivation + codegen (cold cache)", f"{cold:9.2f} s", f"{lines} lines"),
        (name, "cached load, same process", f"{warm * 1e3:9.1f} ms", f"{cold / warm:6.0f}x faster"),
        (name, "cached load, fresh process", f"{fresh * 1e3:9.1f} ms", f"{cold / fresh:6.0f}x faster"),
    ]


def main():
    from blocks.robotics import hat_arm, puma560

    def hat(method):
        return hat_arm(method)
    hat.__name__ = "hat_arm"
    rows = []
    bench("HAT 3-DOF", hat, rows)
    if "--puma" in sys.argv:
        bench("Puma 6-DOF", puma560, rows)
    print("Forward dynamics on a base moving in six DOF (sea state + tool wrench)")
    w = max(len(r[1]) for r in rows)
    for r in rows:
        print(f"  {r[0]:<11} {r[1]:<{w}}  {r[2]:>12}  {r[3]}")


if __name__ == "__main__":
    main()
