"""The chapter's HAT figures from a results file of diagrams/hat.yaml.

    python examples/plot_hat.py out/hat.npz [-o out]

Writes STEM_human_force.png (Figures 21.16-21.17: the force the human applies, X, Y, Z)
and STEM_tip.png (Figures 21.18-21.20: the tip in the arm's base frame, X, Y, Z), where
STEM is the results file's name (out/hat_sea.npz → hat_sea_tip.png), with the ranges
the chapter's figures show drawn as bands behind our traces. Each figure is titled with
the case it shows (the sea and the hand on or off, from the run's parameters).
"""

from __future__ import annotations

import argparse
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from blocksim import Result  # noqa: E402

# Ranges read off the chapter's Figures 21.18-21.20 (HAT_MODEL.md), m
PUBLISHED_TIP = {"X": (1.876, 1.890), "Y": (-5e-3, 4e-3), "Z": (1.18, 1.22)}
STATIC_FORCE = 226.7 * 9.81 / 100.0   # N: the payload's weight over the amplification


def case_of(result) -> str:
    """The case a HAT run shows, from its parameters: 'sea state 5 and the hand's sines'."""
    p = result.parameters or {}
    sea = f"sea state {p.get('sea_state_code', 5):g}" if p.get("sea_state_on", 1) else ""
    hand = "the hand's sines" if p.get("hand_motion_on", 1) else ""
    if sea and hand:
        return f"{sea} and {hand}"
    return f"{sea or hand} alone" if sea or hand else "calm water, the hand still"


def _figure(result, signal, title, unit, bands=None, reference=None):
    fig, axes = plt.subplots(3, 1, sharex=True, figsize=(8.0, 7.2), layout="constrained")
    values = result[signal]
    for i, (ax, axis) in enumerate(zip(axes, "XYZ")):
        if bands and axis in bands:
            lo, hi = bands[axis]
            ax.axhspan(lo, hi, color="tab:orange", alpha=0.15, lw=0,
                       label="range of the published figure")
        if reference and axis in reference:
            ax.axhline(reference[axis], color="k", lw=0.8, ls="--",
                       label=f"static {reference[axis]:.2f} {unit}")
        ax.plot(result.t, values[:, i], lw=1.1, color="tab:blue", label="blocksim")
        ax.set_ylabel(f"{axis}-direction [{unit}]")
        ax.grid(True, alpha=0.3)
    axes[-1].set_xlabel("time [s]")
    fig.suptitle(title)
    # one legend for the three panels, below them, clear of the data
    entries = {}
    for ax in axes:
        for handle, label in zip(*ax.get_legend_handles_labels()):
            entries.setdefault(label, handle)
    fig.legend(list(entries.values()), list(entries), loc="outside lower center",
               ncols=len(entries), fontsize=8, frameon=False)
    return fig


def plot_hat(result, out_dir="out", suffix="", stem="hat", source=None):
    """Write the two figures for `result` as STEM_human_force{suffix}.png and
    STEM_tip{suffix}.png in `out_dir`, titled with the case (and `source`, the results
    file, when given); returns their paths."""
    os.makedirs(out_dir, exist_ok=True)
    case = case_of(result) + (f" ({source})" if source else "")
    paths = []
    for name, signal, title, unit, bands, ref in (
            ("human_force", "human.force", "force the human applies (cf. Figs. 21.16-21.17)",
             "N", None, {"Z": STATIC_FORCE}),
            ("tip", "arm.tip", "tip position, arm base frame (cf. Figs. 21.18-21.20)",
             "m", PUBLISHED_TIP, None)):
        fig = _figure(result, signal, f"{title}\n{case}", unit, bands, ref)
        path = os.path.join(out_dir, f"{stem}_{name}{suffix}.png")
        fig.savefig(path, dpi=110)
        plt.close(fig)
        paths.append(path)
    return paths


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("results", help="a results file of diagrams/hat.yaml (.npz or .csv)")
    parser.add_argument("-o", "--out", default="out", help="folder for the figures")
    args = parser.parse_args(argv)
    stem = os.path.splitext(os.path.basename(args.results))[0]
    for path in plot_hat(Result.load(args.results), args.out, stem=stem,
                         source=os.path.basename(args.results)):
        print(f"wrote {path}")


if __name__ == "__main__":
    main()
