"""The accelerated mode's compile and load time (issue 17): the flagship and the MSD.

    python benchmarks/compile_time.py [--msd-only]

Each row is a fresh Python process with its own cache folder (BLOCKSIM_CACHE; numba's
machine code goes in its `accelerated/__pycache__`): "cold" starts from an empty
folder, "warm" is a second process on the folder the cold one filled. The timed span is
the first accelerated run (0.2 s of simulated time: past output-grid times inside steps,
so a variable-step run's grid rows compile too) after the imports and the model's
compile: what the accelerated mode adds to a run in a new process. "same process" is a
second run in the cold process (it must compile nothing). The normal mode's run of the
same span is printed beside for scale. Wall and CPU seconds (CPU: the process's user +
system time; on a loaded machine wall exceeds it). Goals: the flagship's cold compile
≤ 30 s on 2 cores, a warm second process ≤ 1 s.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, ".."))

PROBE = """
import json, sys, time
sys.path.insert(0, {examples!r})
wall0, cpu0 = time.perf_counter(), time.process_time()
from blocksim import load, simulate
import numba, scipy.integrate  # noqa: F401 (imports are not the accelerated mode's cost)
if {diagram!r} == "msd":
    from msd_api import build
    model = build().compile()
    options = dict(solver="rk4", dt=1e-3)
else:
    model = load({diagram!r}).compile()
    options = dict(solver="radau")
prepared = time.perf_counter() - wall0


def timed(**extra):
    wall, cpu = time.perf_counter(), time.process_time()
    result = simulate(model, t_final=0.2, **options, **extra)
    return (time.perf_counter() - wall, time.process_time() - cpu,
            result.stats.get("compiled"))


first = timed(mode="accelerated")
again = timed(mode="accelerated")
normal = timed()
print(json.dumps(dict(prepared=prepared, first=first, again=again, normal=normal)))
"""


def probe(diagram, cache):
    code = PROBE.format(examples=os.path.join(ROOT, "examples"), diagram=diagram)
    env = dict(os.environ, BLOCKSIM_CACHE=cache)
    # (NUMBA_CACHE_DIR does not matter: numba's machine code goes to cache/accelerated/numba)
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                         text=True, check=True, cwd=ROOT).stdout
    return json.loads(out.strip().splitlines()[-1])


def main(msd_only=False):
    cases = [("mass-spring-damper, rk4", "msd")]
    if not msd_only:
        cases.append(("HAT flagship, radau", os.path.join(ROOT, "diagrams", "hat.yaml")))
    head = (f"{'case':26s} {'process':14s} {'wall s':>8s} {'CPU s':>8s} {'compiled':>9s} "
            f"{'normal run s':>13s}")
    print(head)
    print("-" * len(head))
    for name, diagram in cases:
        with tempfile.TemporaryDirectory() as cache:
            os.chmod(cache, 0o700)
            cold, warm = probe(diagram, cache), probe(diagram, cache)
        for label, run, at in (("cold", cold, "first"), ("same process", cold, "again"),
                               ("warm", warm, "first")):
            wall, cpu, compiled = run[at]
            print(f"{name:26s} {label:14s} {wall:8.2f} {cpu:8.2f} {str(compiled):>9s} "
                  f"{run['normal'][0]:13.2f}")
    print("cold: empty cache folders; warm: a second process on the cold one's cache; "
          "same process: a second run after the cold one (nothing compiled).")


if __name__ == "__main__":
    main(msd_only="--msd-only" in sys.argv)
