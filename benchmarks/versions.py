"""This tree's speed against another checkout's (an earlier version), in one run.

    python benchmarks/versions.py OTHER_TREE [--rounds N]

OTHER_TREE is a checkout with its own `.venv` (e.g. `git worktree add ../before <commit>`
and `make -C ../before .venv/.installed`). Each case — the mass-spring-damper and the
50-lag chain with rk4 at 1 ms, the flagship (diagrams/hat.yaml) for 20 s under radau —
runs in a fresh process of each tree's interpreter, the two trees taking turns for N
rounds, so both see the same machine load; the best of each is compared. Only the public
API (`load`, `simulate`, `blocks`) is used, so any version runs it.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
THIS_TREE = os.path.dirname(HERE)

# each prints the best of 3 wall times (s) of simulate(), after a first run that
# compiles and warms every cache; the lag chain is examples/lag_chain.py's, written out
# here because an earlier checkout may not have that file
CASE = r"""
import json, sys, time
sys.path.insert(0, {tree!r} + "/examples")
import blocks, blocksim
def lag_chain(n):
    d = blocksim.Diagram("lags")
    d.add("u", blocks.Step(step_time=0.0))
    src = "u"
    for i in range(n):
        d.add(f"e{{i}}", blocks.Sum("+-"))
        d.add(f"x{{i}}", blocks.Integrator(0.0))
        d.connect(src, f"e{{i}}.in1")
        d.connect(f"x{{i}}", f"e{{i}}.in2")
        d.connect(f"e{{i}}", f"x{{i}}")
        src = f"x{{i}}"
    return d
case = {case!r}
if case == "msd":
    model, kw = blocksim.load({tree!r} + "/diagrams/msd.yaml").compile(), dict(
        t_final=20.0, solver="rk4", dt=1e-3)
elif case == "chain":
    model, kw = lag_chain(50).compile(), dict(t_final=5.0, solver="rk4", dt=1e-3)
else:
    model, kw = blocksim.load({tree!r} + "/diagrams/hat.yaml").compile(), dict(
        t_final=20.0, solver="radau", rtol=1e-6, atol=1e-8)
blocksim.simulate(model, **kw)
times = []
for _ in range(3):
    t0 = time.perf_counter()
    blocksim.simulate(model, **kw)
    times.append(time.perf_counter() - t0)
print(json.dumps(min(times)))
"""

CASES = {"msd": "mass-spring-damper, rk4 1 ms, 20 s", "chain": "50-lag chain, rk4 1 ms, 5 s",
         "hat": "HAT, radau rtol 1e-6, 20 s"}


def run_case(tree: str, case: str) -> float:
    python = os.path.join(tree, ".venv", "bin", "python")
    env = dict(os.environ, OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1")
    out = subprocess.run([python, "-c", CASE.format(tree=tree, case=case)], cwd=tree,
                         env=env, check=True, capture_output=True, text=True).stdout
    return float(json.loads(out.strip().splitlines()[-1]))


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("other", help="the other checkout (with its .venv)")
    parser.add_argument("--rounds", type=int, default=3)
    args = parser.parse_args(argv)
    other = os.path.abspath(args.other)
    print(f"this tree: {THIS_TREE}\nother:     {other}\n")
    print(f"{'case':<38} {'other s':>9} {'this s':>9} {'this/other':>11}")
    print("-" * 70)
    for case, title in CASES.items():
        best = {THIS_TREE: float("inf"), other: float("inf")}
        for _ in range(args.rounds):
            for tree in (other, THIS_TREE):
                best[tree] = min(best[tree], run_case(tree, case))
        print(f"{title:<38} {best[other]:9.3f} {best[THIS_TREE]:9.3f} "
              f"{best[THIS_TREE] / best[other]:11.3f}")


if __name__ == "__main__":
    main(sys.argv[1:])
