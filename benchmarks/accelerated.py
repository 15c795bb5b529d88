"""The accelerated mode's speed table (issue 17): both modes against hand-written numpy,
all in this process, as ratios (lower is faster), and the compile time.

* mass-spring-damper (examples/msd_api.py), rk4 at dt = 1 ms for 100 s, against a numpy
  RK4 loop of the same ODE (goal: accelerated ≤ 0.2×);
* 50-lag chain, rk4 at dt = 1 ms for 10 s, against a vectorised numpy RK4 loop (≤ 1×);
* the flagship (diagrams/hat.yaml, sea and hand on), 120 s under radau at rtol 1e-6 with
  its settings, against benchmarks/hat_reference.py's hand-written model under scipy's
  Radau at the same tolerances from the same rest state (goal, issue 25: ≤ 0.05×), with
  the machine's load average beside it; then against two anchors over
  benchmarks/hat_numba.py's numba transcription of that model: scipy's Radau on the numba
  RHS, and numbalsoda's LSODA (rtol 1e-6) on its cfunc. Each of these four is run once to
  compile (or load) and timed best of 3;
* compile time: the first accelerated run of the MSD in a fresh process with an empty
  cache (cold) and again with the cache filled (warm; goal ≤ 1 s), numba's import
  included, Python's and blocksim's not.

    python benchmarks/accelerated.py [--quick]
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from engine_overhead import chain_diagram, chain_rhs, msd_diagram, msd_rhs, rk4_loop  # noqa: E402

from blocksim import simulate  # noqa: E402

FIRST_RUN = """
import sys, time
sys.path.insert(0, {examples!r})
from msd_api import build
from blocksim import simulate
model = build().compile()
start = time.perf_counter()
r = simulate(model, t_final=0.01, solver="rk4", dt=1e-3, mode="accelerated")
print(time.perf_counter() - start, r.stats["compiled"])
"""


def timed(fn):
    start = time.perf_counter()
    value = fn()
    return time.perf_counter() - start, value


def speed_row(name, diagram, rhs, y0, t_final, signal, index):
    model = diagram.compile()
    simulate(model, t_final=0.01, solver="rk4", dt=1e-3, mode="accelerated")  # compile first
    w_normal, normal = timed(lambda: simulate(model, t_final=t_final, solver="rk4", dt=1e-3))
    w_accel, accel = timed(lambda: simulate(model, t_final=t_final, solver="rk4", dt=1e-3,
                                            mode="accelerated"))
    w_numpy, ref = timed(lambda: rk4_loop(rhs, y0, t_final, 1e-3))
    diff = abs(accel[signal][-1] - normal[signal][-1])
    err = abs(accel[signal][-1] - ref[-1, index])
    return name, w_numpy, w_normal, w_accel, diff, err


def best(fn, runs=3):
    """(least wall time of `runs` calls of fn, s; the last call's value)."""
    walls = []
    for _ in range(runs):
        wall, value = timed(fn)
        walls.append(wall)
    return min(walls), value


def flagship_row(t_final=120.0):
    """The flagship against its anchors, each warm and best of 3: {"accel", "hand",
    "numba", "lsoda": s (lsoda None without numbalsoda)}, the accelerated run's steps and
    native steps, the anchors' RHS evaluations ("*_nfev"), tip differences (m) to the
    accelerated run ("tip") and to the hand-written model's trajectory ("numba_tip",
    "lsoda_tip"), the load averages and the accelerated run's fixed cost "fixed" (s: a run
    of 1 ms, its set-up and rest-state solve)."""
    import warnings

    from scipy.integrate import solve_ivp

    import blocksim
    import hat_numba
    from hat_reference import HatReference
    model = blocksim.load(os.path.join(HERE, "..", "diagrams", "hat.yaml")).compile()
    grid = hat_numba.output_grid(t_final)            # every 0.05 s
    with warnings.catch_warnings():   # the fallbacks' warning; compiled (or loaded) first
        warnings.simplefilter("ignore")
        simulate(model, t_final=0.1, mode="accelerated")
        w_accel, accel = best(lambda: simulate(model, t_final=t_final, mode="accelerated"))
        w_fixed = min(timed(lambda: simulate(model, t_final=1e-3, mode="accelerated"))[0]
                      for _ in range(3))
    x0 = accel.states[0]
    ref = HatReference(seed=1)
    w_hand, sol = best(lambda: solve_ivp(ref, (0.0, t_final), x0, method="Radau", rtol=1e-6,
                                         atol=1e-6, max_step=t_final / 50, t_eval=grid))
    ref_tip = ref.tip(sol.y.T)
    row = {"accel": w_accel, "hand": w_hand, "steps": accel.stats["steps"],
           "native": accel.stats["native_steps"], "hand_nfev": sol.nfev,
           "tip": np.max(np.abs(ref_tip - accel["arm.tip"])), "fixed": w_fixed}
    hat_numba.run_radau(x0, t_final=0.1)              # compiles (the strided x of num_jac too)
    row["numba"], numba = best(lambda: hat_numba.run_radau(x0, t_final=t_final, t_eval=grid))
    row["numba_nfev"] = numba.nfev
    row["numba_tip"] = np.max(np.abs(ref.tip(numba.y.T) - ref_tip))
    try:
        import numbalsoda  # noqa: F401
    except ImportError:
        row["lsoda"] = None
    else:
        hat_numba.run_lsoda(x0, t_final=0.1)          # compiles the cfunc
        row["lsoda"], (states, row["lsoda_nfev"]) = best(
            lambda: hat_numba.run_lsoda(x0, t_final=t_final, grid=grid))
        row["lsoda_tip"] = np.max(np.abs(ref.tip(states) - ref_tip))
    row["load"] = os.getloadavg()
    return row


def first_run_seconds(cache):
    code = FIRST_RUN.format(examples=os.path.join(HERE, "..", "examples"))
    env = dict(os.environ, BLOCKSIM_CACHE=cache)
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                         check=True).stdout.split()
    return float(out[0]), out[1] == "True"


def main(quick=False):
    scale = 0.1 if quick else 1.0
    msd_t, chain_t = 100.0 * scale, 10.0 * scale     # each row is labelled with its own length
    rows = [speed_row(f"mass-spring-damper {msd_t:g} s", msd_diagram(), msd_rhs, [0.0, 0.0],
                      msd_t, "x.out", 0),
            speed_row(f"50-lag chain {chain_t:g} s", chain_diagram(50), chain_rhs, np.zeros(50),
                      chain_t, "x9.out", 9)]
    head = (f"{'case (rk4, dt = 1 ms)':26s} {'numpy s':>8s} {'normal s':>9s} {'accel s':>8s} "
            f"{'normal/np':>9s} {'accel/np':>9s} {'normal/accel':>12s} {'|modes|':>8s} "
            f"{'|np|':>8s}")
    print(head)
    print("-" * len(head))
    for name, wn, wo, wa, diff, err in rows:
        print(f"{name:26s} {wn:8.3f} {wo:9.3f} {wa:8.3f} {wo / wn:9.2f} {wa / wn:9.3f} "
              f"{wo / wa:12.1f} {diff:8.1e} {err:8.1e}")
    f = flagship_row(120.0 * scale)
    accel, load = f["accel"], f["load"]
    print(f"{'HAT ' + format(120 * scale, 'g') + ' s, radau rtol 1e-6':26s} {f['hand']:8.3f} "
          f"{'-':>9s} {accel:8.3f} {'-':>9s} {accel / f['hand']:9.3f}   (numpy: the hand-"
          f"written model under scipy's Radau, {f['hand_nfev']} RHS evaluations; "
          f"{f['native']} of {f['steps']} steps native; fixed cost {f['fixed']:.3f} s (a 1-ms "
          f"run); tip {f['tip']:.1e} m apart; load average {load[0]:.1f}, {load[1]:.1f})")
    print(f"{'  anchor: numba, Radau':26s} {f['numba']:8.3f} {'-':>9s} {accel:8.3f} {'-':>9s} "
          f"{accel / f['numba']:9.3f}   (benchmarks/hat_numba.py's RHS under scipy's Radau, "
          f"{f['numba_nfev']} RHS evaluations; tip {f['numba_tip']:.1e} m from the numpy "
          f"model's)")
    if f["lsoda"] is None:
        print(f"{'  anchor: numbalsoda LSODA':26s} not installed (pip install -e '.[bench]')")
    else:
        print(f"{'  anchor: numbalsoda LSODA':26s} {f['lsoda']:8.3f} {'-':>9s} {accel:8.3f} "
              f"{'-':>9s} {accel / f['lsoda']:9.3f}   (its cfunc over the same RHS, rtol 1e-6, "
              f"{f['lsoda_nfev']} RHS evaluations; tip {f['lsoda_tip']:.1e} m from the numpy "
              f"model's)")
    print(f"{'PathSim, MSD rk4 1 ms':26s} in benchmarks/vs_pathsim.py (the same MSD built in "
          f"PathSim, 100 s; `make bench` installs it)")
    with tempfile.TemporaryDirectory() as cache:
        cold, compiled = first_run_seconds(cache)
        warm, recompiled = first_run_seconds(cache)
    print(f"\ncompile, first accelerated MSD run in a new process: cold cache {cold:.2f} s "
          f"(compiled: {compiled}), warm cache {warm:.2f} s (compiled: {recompiled})")
    print("ratios: wall time over the numpy loop's (lower is faster); |modes|: final-value "
          "difference accelerated vs normal; |np|: accelerated vs the numpy loop.")


if __name__ == "__main__":
    main(quick="--quick" in sys.argv)
