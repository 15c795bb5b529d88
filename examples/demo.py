"""`make demo`: run the flagship diagram for its 120 s and write its results and figures.

    python examples/demo.py [out]

Runs diagrams/hat.yaml (sea state 5 and the hand's sine waves on) the way
`blocksim run` does, saves out/hat.npz, and draws the chapter's figures with
examples/plot_hat.py (out/hat_human_force.png, out/hat_tip.png).
"""

from __future__ import annotations

import os
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

import blocksim  # noqa: E402
from plot_hat import PUBLISHED_TIP, STATIC_FORCE, plot_hat  # noqa: E402

DIAGRAM = os.path.join(HERE, "..", "diagrams", "hat.yaml")
# measured (benchmarks/compile_time.py, docs/accelerated.md): the accelerated mode runs
# the 120 s in about a third of the normal mode's time, but its first compile takes
# ~25 s, so one run is faster end to end in the normal mode; a study of many members
# pays the compile once (examples/study_hat.py runs accelerated)
WHY_NORMAL = ("mode: normal. One run of this diagram is faster end to end in the normal "
              "mode: the accelerated mode's first compile takes about 25 s, longer than the "
              "whole run (docs/accelerated.md); try --mode accelerated for repeated runs")


def main(out_dir="out"):
    os.makedirs(out_dir, exist_ok=True)
    diagram = blocksim.load(DIAGRAM)
    print(f"running {os.path.relpath(DIAGRAM)}: {diagram.description}")
    print(WHY_NORMAL)
    result = blocksim.simulate(diagram, progress=True)
    result.save(os.path.join(out_dir, "hat.npz"))
    s = result.stats
    print(f"{s['solver']}: {s['steps']} steps, {s['rhs_evaluations']} RHS evaluations, "
          f"{s['wall_time']:.1f} s wall time for {s['t_end']:g} s simulated")
    force, tip = result["human.force"], result["arm.tip"]
    print(f"human force Z: static {STATIC_FORCE:.2f} N, range {force[:, 2].min():.2f} to "
          f"{force[:, 2].max():.2f} N")
    for i, axis in enumerate("XYZ"):
        lo, hi = PUBLISHED_TIP[axis]
        print(f"tip {axis}: {tip[:, i].min():+.4f} to {tip[:, i].max():+.4f} m "
              f"(span {1e3 * np.ptp(tip[:, i]):.1f} mm; published {lo:+.4f} to {hi:+.4f} m)")
    for path in [os.path.join(out_dir, "hat.npz")] + plot_hat(result, out_dir, source="hat.npz"):
        print(f"wrote {path}")


if __name__ == "__main__":
    main(*sys.argv[1:])
