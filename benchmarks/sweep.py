"""Studies in the accelerated mode: members in batches against member by member (issue 25).

    python benchmarks/sweep.py [--quick] [--seeds=S] [msd] [hat] [thermostat]

Each case runs the same study twice on one local Dask cluster of 2 worker processes
(started, and warmed with a short run of the case so that each worker has the compiled
code loaded, before the clocks start): member by member (`batch=1`: one Dask task a
member, as studies ran before batches) and in batches (the default batch size). Cases:

* msd: diagrams/msd.yaml, a grid of k x c, 10,000 members x 10 s, rk4 at 1 ms (goal:
  batches >= 10x member by member, <= 10 s);
* hat: the flagship sea-state study (studies/hat_sea_states.yaml's grid of headings x
  seeds), 500 members x 120 s under radau (goal <= 60 s end to end);
* thermostat: a Monte Carlo of the relay thermostat (modes and zero crossings), 1,000
  members x 30 s, rk45 (goal: >= 10x member by member).

--quick: msd 1,024 members, hat 10 members x 20 s, thermostat 200 members. --seeds=S:
the flagship's 5 headings x S seeds of 120 s (the full case's members; 500 at S = 100),
whose time then scales with the members.

Anchors, as a knowledgeable user would write the case by hand, run in this process one
member after another on a subset and scaled to the case's members on 2 cores (time per
member x members / 2): on the MSD a numba-compiled RHS under scipy's solve_ivp (Radau,
rtol 1e-6) and numbalsoda's LSODA with a numba cfunc RHS (rtol 1e-6; numbalsoda is in
the `bench` extra); on the flagship benchmarks/hat_reference.py's hand-written RHS under
scipy's Radau (rtol 1e-6, as benchmarks/accelerated.py) and the same two as on the MSD,
over benchmarks/hat_numba.py's numba transcription of it (LSODA's outputs every 0.05 s).
The numba anchors are compiled before their clocks start. Printed as one table, ratios
against the batched study of the same run.
"""

from __future__ import annotations

import math
import os
import sys
import time
import warnings

import numpy as np

import blocksim

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
ROOT = os.path.join(HERE, "..")
MSD = os.path.join(ROOT, "diagrams", "msd.yaml")
HAT = os.path.join(ROOT, "diagrams", "hat.yaml")
THERMOSTAT = os.path.join(ROOT, "diagrams", "thermostat.yaml")
WORKERS = 2
ANCHOR_MEMBERS = {"msd": 200, "hat": 2}




def cases(quick, seeds=None):
    """{name: (source, sweep keyword arguments, members, goal)}."""
    n_msd = 1_000 if quick else 10_000
    side = int(round(math.sqrt(n_msd)))
    msd = {"grid": {"k": list(np.linspace(1.0, 10.0, side)),
                    "c": list(np.linspace(0.1, 1.0, side))},
           "metrics": {"x_max": "max(x.out)"}, "t_final": 10.0, "solver": "rk4", "dt": 1e-3}
    headings, seeds = (2, 5) if quick else (5, seeds or 100)
    hat = {"grid": {"heading": list(np.linspace(0, np.pi, headings)),
                    "seed": list(range(1, seeds + 1))},
           "metrics": {"z_span": "ptp(arm.tip[:, 2])", "force_range": "ptp(human.force[:, 2])"},
           "t_final": 20.0 if quick else 120.0}
    n_th = 200 if quick else 1_000
    therm = {"samples": {"loss.gain": "uniform(-0.6, -0.3)", "heater.gain": "uniform(2.0, 3.0)"},
             "n": n_th, "seed": 7, "metrics": {"T_max": "max(T.out)"}, "t_final": 30.0,
             "solver": "rk45"}
    return {"msd": (MSD, msd, side * side, "batched >= 10x member by member, <= 10 s"),
            "hat": (HAT, hat, headings * seeds, "batched <= 60 s (500 x 120 s)"),
            "thermostat": (THERMOSTAT, therm, n_th, "batched >= 10x member by member")}


def warm(source, kwargs):
    """One short accelerated run of the case (compiles or loads its code where it runs)."""
    options = {k: v for k, v in kwargs.items() if k in ("solver", "dt")}
    diagram = blocksim.load(source) if isinstance(source, str) else source
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        blocksim.simulate(diagram, t_final=0.05, mode="accelerated", **options)


def study_seconds(client, source, kwargs, batch):
    start = time.perf_counter()
    study = blocksim.sweep(source, scheduler=client, progress=False, mode="accelerated",
                           batch=batch, **kwargs)
    wall = time.perf_counter() - start
    assert (study.table["status"] == "ok").all(), list(study.table["error"])[:3]
    return wall, study


def msd_anchors(kwargs, members):
    """{anchor: s per member} on the first ANCHOR_MEMBERS members of the MSD grid."""
    import numba
    from scipy.integrate import solve_ivp
    points = [(k, c) for k in kwargs["grid"]["k"] for c in kwargs["grid"]["c"]][:members]
    t_final = kwargs["t_final"]

    @numba.njit
    def rhs(t, y, m, c, k):
        return np.array([y[1], (math.sin(t) - c * y[1] - k * y[0]) / m])
    solve_ivp(rhs, (0.0, 0.1), np.zeros(2), method="Radau", rtol=1e-6, atol=1e-6,
              args=(1.0, 0.5, 4.0))   # compiles, the strided y of num_jac's columns too
    out = {}
    start = time.perf_counter()
    for k, c in points:
        solve_ivp(rhs, (0.0, t_final), np.zeros(2), method="Radau", rtol=1e-6, atol=1e-6,
                  args=(1.0, c, k))
    out["numba RHS, scipy Radau"] = (time.perf_counter() - start) / len(points)
    try:
        from numbalsoda import lsoda, lsoda_sig
    except ImportError:
        out["numbalsoda LSODA"] = "not installed (pip install -e '.[bench]')"
        return out

    @numba.cfunc(lsoda_sig)
    def cfunc(t, u, du, p):
        du[0] = u[1]
        du[1] = (math.sin(t) - p[1] * u[1] - p[2] * u[0]) / p[0]
    grid = np.linspace(0.0, t_final, int(round(t_final / 1e-3)) + 1)   # rk4's rows
    start = time.perf_counter()
    for k, c in points:
        _, ok = lsoda(cfunc.address, np.zeros(2), grid, data=np.array([1.0, c, k]),
                      rtol=1e-6, atol=1e-6)
        assert ok
    out["numbalsoda LSODA"] = (time.perf_counter() - start) / len(points)
    return out


def hat_anchors(kwargs, members):
    """{anchor: s per member} on the first ANCHOR_MEMBERS seeds of the flagship grid (at
    HatReference's heading), each from the diagram's rest state."""
    from scipy.integrate import solve_ivp

    import hat_numba
    from hat_reference import HatReference
    t_final = kwargs["t_final"]
    seeds = kwargs["grid"]["seed"][:members]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        x0 = blocksim.simulate(blocksim.load(HAT), t_final=0.05).states[0]   # the rest state
    out = {}
    start = time.perf_counter()
    for seed in seeds:
        solve_ivp(HatReference(seed=seed), (0.0, t_final), x0, method="Radau", rtol=1e-6,
                  atol=1e-6, max_step=t_final / 50)
    out["hand-written numpy RHS, scipy Radau"] = (time.perf_counter() - start) / members
    hat_numba.run_radau(x0, t_final=0.1)           # compiles (the strided x of num_jac too)
    start = time.perf_counter()
    for seed in seeds:
        hat_numba.run_radau(x0, seed=seed, t_final=t_final)
    out["numba RHS, scipy Radau"] = (time.perf_counter() - start) / members
    try:
        import numbalsoda  # noqa: F401
    except ImportError:
        out["numbalsoda LSODA"] = "not installed (pip install -e '.[bench]')"
        return out
    hat_numba.run_lsoda(x0, t_final=0.1)           # compiles the cfunc
    start = time.perf_counter()
    for seed in seeds:
        hat_numba.run_lsoda(x0, seed=seed, t_final=t_final)   # outputs every 0.05 s
    out["numbalsoda LSODA"] = (time.perf_counter() - start) / members
    return out


def main(argv):
    quick = "--quick" in argv
    chosen = [a for a in argv if not a.startswith("--")] or ["msd", "hat", "thermostat"]
    from distributed import Client, LocalCluster
    seeds = next((int(a.split('=')[1]) for a in argv if a.startswith('--seeds=')), None)
    table = cases(quick, seeds)
    lines = []
    print(f"\n{WORKERS} workers, {os.cpu_count()} cores{' (--quick)' if quick else ''}\n")
    print("| case | members | member by member s | batched s | speed-up | members/s | goal "
          "| load average |")
    print("|---|---|---|---|---|---|---|---|", flush=True)
    with LocalCluster(n_workers=WORKERS, threads_per_worker=1, host="127.0.0.1",
                      dashboard_address=None) as cluster, Client(cluster) as client:
        for name in chosen:
            source, kwargs, members, goal = table[name]
            # in each worker's task thread, where the members run (client.run's thread
            # is another, and a first run there still loads the code)
            client.gather([client.submit(warm, source, kwargs, workers=[w], pure=False)
                           for w in client.scheduler_info()["workers"]])
            warm(source, kwargs)
            one, _ = study_seconds(client, source, kwargs, batch=1)
            batched, _ = study_seconds(client, source, kwargs, batch=None)
            print(f"| {name}, {kwargs['t_final']:g} s | {members} | {one:.2f} | "
                  f"{batched:.2f} | {one / batched:.1f}x | {members / batched:.0f} | {goal} "
                  f"| {os.getloadavg()[0]:.1f} |", flush=True)
            if name in ANCHOR_MEMBERS:
                n = min(ANCHOR_MEMBERS[name], members)
                anchors = (msd_anchors if name == "msd" else hat_anchors)(kwargs, n)
                lines.append((name, members, batched, anchors))
    print("\nanchors (s per member in this process, scaled to the case on 2 cores; ratio: "
          "batched study / anchor, lower is faster)\n")
    print("| case | anchor | s per member | scaled s | batched / anchor |")
    print("|---|---|---|---|---|")
    for name, members, batched, anchors in lines:
        for anchor, per in anchors.items():
            if isinstance(per, str):
                print(f"| {name} | {anchor} | {per} | | |")
                continue
            scaled = per * members / WORKERS
            print(f"| {name} | {anchor} | {per * 1e3:.2f} ms | {scaled:.2f} | "
                  f"{batched / scaled:.2f} |")


if __name__ == "__main__":
    main(sys.argv[1:])
