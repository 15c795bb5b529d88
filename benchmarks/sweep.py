"""Studies on Dask: the speed-up of 2 workers over 1, and the scheduler's cost per member.

    python benchmarks/sweep.py [--quick]

Runs 8 flagship members (diagrams/hat.yaml, 4 headings x 2 seeds, 120 s; --quick: 20 s)
three ways in this script: a plain loop of `simulate` in this process (the baseline), a
study on a local cluster of 1 worker, and of 2 workers. Each cluster is started before
its clock starts, so the figures are the study's own cost. Prints a table of wall time,
time per member, the speed-up over 1 worker (goal ≥ 1.7× on 2 cores) and the overhead
per member against the plain loop.
"""

from __future__ import annotations

import os
import sys
import time

import numpy as np

import blocksim

HERE = os.path.dirname(os.path.abspath(__file__))
DIAGRAM = os.path.join(HERE, "..", "diagrams", "hat.yaml")
GRID = {"heading": list(np.linspace(0, np.pi, 4)), "seed": [1, 2]}
METRICS = {"z_span": "ptp(arm.tip[:, 2])", "force_range": "ptp(human.force[:, 2])"}


def plain_loop(t_final):
    start = time.perf_counter()
    for heading in GRID["heading"]:
        for seed in GRID["seed"]:
            r = blocksim.simulate(blocksim.load(DIAGRAM, {"heading": heading, "seed": seed}),
                                  t_final=t_final)
            np.ptp(r["arm.tip"][:, 2])
    return time.perf_counter() - start


def on_cluster(workers, t_final):
    from distributed import Client, LocalCluster
    with LocalCluster(n_workers=workers, threads_per_worker=1, host="127.0.0.1",
                      dashboard_address=None) as cluster, Client(cluster) as client:
        client.run(lambda: blocksim.load(DIAGRAM))   # warm each worker: imports, arm cache
        start = time.perf_counter()
        study = blocksim.sweep(DIAGRAM, grid=GRID, metrics=METRICS, t_final=t_final,
                               scheduler=client, progress=False)
        wall = time.perf_counter() - start
    assert (study.table["status"] == "ok").all(), list(study.table["error"])
    return wall


def main(quick=False):
    t_final = 20.0 if quick else 120.0
    n = len(GRID["heading"]) * len(GRID["seed"])
    blocksim.load(DIAGRAM)                        # warm this process too
    loop = plain_loop(t_final)
    one, two = on_cluster(1, t_final), on_cluster(2, t_final)
    print(f"\n{n} HAT members of {t_final:g} s, {os.cpu_count()} cores\n")
    print(f"{'run':<22}{'wall s':>9}{'s/member':>10}{'speed-up':>10}{'overhead s/member':>19}")
    for name, wall in (("plain loop", loop), ("study, 1 worker", one), ("study, 2 workers", two)):
        speedup = one / wall if name != "plain loop" else float("nan")
        workers = 2 if "2" in name else 1
        overhead = (wall * workers - loop) / n if name != "plain loop" else 0.0
        print(f"{name:<22}{wall:>9.2f}{wall / n:>10.3f}{speedup:>10.2f}{overhead:>19.3f}")
    print("\nspeed-up: over the 1-worker study; overhead: (wall × workers − plain loop) / members")


if __name__ == "__main__":
    main(quick="--quick" in sys.argv)
