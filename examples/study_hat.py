"""`make study`: the flagship's sea-state study, with the hand moving and held still.

    python examples/study_hat.py [out] [--short]

Runs studies/hat_sea_states.yaml and studies/hat_sea_states_hand_still.yaml (5 headings
x 50 seeds, 120 s each) on a local Dask cluster in batches of members (one Dask task a
batch: blocksim/study/batches.py), the progress bar giving the members per second as it
runs and a last line the study's rate, resuming from out/<study>/ when run again, then draws docs/validation/images/hat_study_spans.png (the tip spans per heading,
with the published 14/9/40 mm marked) and prints the tables of docs/validation/hat_study.md.
--short: 2 headings x 3 seeds of 20 s, to try it out.
"""

from __future__ import annotations

import os
import sys
import time

import numpy as np

import blocksim
from blocksim.study.command import settings

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.join(HERE, "..")
STUDIES = ("hat_sea_states", "hat_sea_states_hand_still")
PUBLISHED_SPAN = {"x_span": 14e-3, "y_span": 9e-3, "z_span": 40e-3}   # m, Figure 21.19
VALIDATION = {"heading": 3 * np.pi / 4, "seed": 1}   # docs/validation/hat.md's run
# measured (docs/accelerated.md): a member takes about a third of the normal mode's time,
# and the members share one compile (their diagrams differ only in values)
WHY_ACCELERATED = ("mode: accelerated. The members share one compile (about 25 s, once per "
                   "machine) and each then runs in about a third of the normal mode's time")


def run(name, out, short):
    class Args:                     # the command line's options, as `blocksim sweep` takes them
        file = os.path.join(ROOT, "studies", f"{name}.yaml")
        grid = ["heading=2.356194490192345,3.141592653589793", "seed=1,2,3"] if short else []
        sample, metric, overrides, n, seed = [], [], [], None, None
        t_final = 20.0 if short else None
        mode = "accelerated"
    spec = settings(Args)
    print(f"study {name}: {WHY_ACCELERATED}")
    options = spec.pop("options")
    folder = os.path.join(out, name + ("_short" if short else ""))
    print(f"study {name}: {folder}")
    start = time.perf_counter()
    study = blocksim.sweep(spec.pop("source"), **spec, out=folder, **options)
    wall = time.perf_counter() - start
    ran = len(study.table) - study.skipped
    print(f"  {len(study.table)} members, {len(study.failed)} failed, "
          f"{study.skipped} already finished; {ran} run in {wall:.1f} s end to end "
          f"({ran / wall:.2f} members/s, the cluster's start included)")
    return study


def figure(studies, path, duration):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 3, figsize=(11, 3.8), layout="constrained", sharex=True)
    for ax, metric in zip(axes, ("x_span", "y_span", "z_span")):
        for k, (label, study) in enumerate(studies.items()):
            t = study.table[study.table["status"] == "ok"]
            headings = sorted(t["heading"].unique())
            data = [1e3 * t.loc[t["heading"] == h, metric] for h in headings]
            pos = np.arange(len(headings)) + (k - 0.5) * 0.35
            box = ax.boxplot(data, positions=pos, widths=0.3, patch_artist=True,
                             medianprops={"color": "black"})
            for patch in box["boxes"]:
                patch.set_facecolor(("tab:blue", "tab:orange")[k])
                patch.set_alpha(0.6)
            box["boxes"][0].set_label(label)
        ax.axhline(1e3 * PUBLISHED_SPAN[metric], color="tab:red", ls="--", label="published")
        ax.set_xticks(range(len(headings)), [f"{np.degrees(h):.0f}" for h in headings])
        ax.set_ylabel(f"tip {metric[0].upper()} span (mm)")
        ax.grid(True, alpha=0.3)
    handles, labels = axes[0].get_legend_handles_labels()
    axes[-1].legend(handles, labels, loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize=8)
    fig.supxlabel("wave heading from the bow, deg (180: head seas)")
    t = next(iter(studies.values())).table
    fig.suptitle(f"HAT tip spans, sea state 5: {t['seed'].nunique()} seeds per heading, "
                 f"{duration} s each")
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def tables(studies):
    for label, study in studies.items():
        t = study.table[study.table["status"] == "ok"]
        print(f"\n{label}: median (5th–95th percentile) over the seeds, mm / N\n")
        print("| heading | X span | Y span | Z span | force range |")
        print("|---|---|---|---|---|")
        for h, g in t.groupby("heading"):
            cells = []
            for m, scale in (("x_span", 1e3), ("y_span", 1e3), ("z_span", 1e3), ("force_range", 1)):
                lo, med, hi = scale * np.percentile(g[m], [5, 50, 95])
                cells.append(f"{med:.1f} ({lo:.1f}–{hi:.1f})")
            print(f"| {np.degrees(h):.0f}° | " + " | ".join(cells) + " |")
        near = t[np.isclose(t["heading"], VALIDATION["heading"]) & (t["seed"] == VALIDATION["seed"])]
        if len(near):
            g = t[np.isclose(t["heading"], VALIDATION["heading"])]
            print(f"\nseed 1 at 135° against the median of its heading:")
            for m in ("x_span", "y_span", "z_span", "force_range"):
                value, median = float(near[m].iloc[0]), float(np.median(g[m]))
                rank = float((g[m] < value).mean() * 100)
                print(f"  {m}: {value:.6g} vs median {median:.6g} "
                      f"({100 * (value / median - 1):+.1f} %, percentile {rank:.0f})")


def main(argv):
    short = "--short" in argv
    args = [a for a in argv if a != "--short"]
    out = args[0] if args else "out"
    labels = {"hat_sea_states": "hand moving", "hat_sea_states_hand_still": "hand still"}
    studies = {labels[name]: run(name, out, short) for name in STUDIES}
    images = os.path.join(ROOT, "docs", "validation", "images")
    path = os.path.join(out if short else images, "hat_study_spans.png")
    print(f"wrote {figure(studies, path, 20 if short else 120)}")
    tables(studies)


if __name__ == "__main__":
    main(sys.argv[1:])
