"""`make demo`: run the flagship diagram and write its plots (see docs/validation/hat.md).

Until the flagship diagram lands this runs the mass-spring-damper example and plots it.
"""

from __future__ import annotations

import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

from msd_api import build  # noqa: E402

from blocksim import simulate  # noqa: E402


def main(out_dir="out"):
    os.makedirs(out_dir, exist_ok=True)
    r = simulate(build(), t_final=30.0, solver="rk45", rtol=1e-6, progress=True)
    r.save(os.path.join(out_dir, "msd.npz"))
    fig, ax = plt.subplots(figsize=(8, 3.5))
    ax.plot(r.t, r["x.out"], label="position x (m)")
    ax.plot(r.t, r["v.out"], label="velocity v (m/s)")
    ax.set_xlabel("time (s)")
    ax.legend()
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(out_dir, "msd.png"), dpi=120)
    print(f"{r.stats['steps']} steps, {r.stats['rhs_evaluations']} RHS evaluations; "
          f"wrote {out_dir}/msd.npz and {out_dir}/msd.png")


if __name__ == "__main__":
    main()
