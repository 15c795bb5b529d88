"""`make validate`: the flagship's full validation, written to docs/validation/.

    python examples/validate_hat.py [--out docs/validation]

Runs diagrams/hat.yaml and hat_ideal_actuators.yaml for the checks of
docs/validation/hat.md — static equilibrium, return from a displaced tip, the 120-s
sea-state runs (what the sea and the hand each contribute), stability over the human's
stiffness, seeds and headings, a stiff against a fixed-step solver — and writes the
tables to hat_results.md and the figures to images/.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

import blocksim  # noqa: E402
from plot_hat import PUBLISHED_TIP, STATIC_FORCE, plot_hat  # noqa: E402

DIAGRAMS = os.path.join(HERE, "..", "diagrams")
HYDRAULIC = os.path.join(DIAGRAMS, "hat.yaml")
IDEAL = os.path.join(DIAGRAMS, "hat_ideal_actuators.yaml")
PUBLISHED_SPAN_MM = {axis: 1e3 * (hi - lo) for axis, (lo, hi) in PUBLISHED_TIP.items()}


def run(path, t_final=120.0, **overrides):
    start = time.perf_counter()
    r = blocksim.simulate(blocksim.load(path, overrides), t_final=t_final)
    r.stats["wall_time"] = time.perf_counter() - start   # trim and load included
    return r


def excursions(r):
    """Tip span per axis (mm), human Z force range (N) and its largest departure (N)."""
    tip, fz = r["arm.tip"], r["human.force"][:, 2]
    return {"span": {a: 1e3 * float(np.ptp(tip[:, i])) for i, a in enumerate("XYZ")},
            "range": {a: (float(tip[:, i].min()), float(tip[:, i].max()))
                      for i, a in enumerate("XYZ")},
            "fz": (float(fz.min()), float(fz.max())),
            "dfz": float(np.max(np.abs(fz - STATIC_FORCE)))}


def table(head, rows):
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return "\n".join(lines)


def main(out="docs/validation"):
    os.makedirs(os.path.join(out, "images"), exist_ok=True)
    sections = []

    # 1. calm water, hand still: static equilibrium in both diagrams
    rows = []
    calm = {}
    for name, path in (("hydraulic", HYDRAULIC), ("ideal actuators", IDEAL)):
        r = run(path, 60.0, sea_state_on=0, hand_motion_on=0)
        calm[name] = r
        fz = r["human.force"][:, 2]
        q = r["arm.q"]
        rows.append([name, f"{fz[0]:.4f}", f"{100 * np.max(np.abs(fz / STATIC_FORCE - 1)):.2e}",
                     f"{np.max(np.abs(q - q[0])):.1e}",
                     ", ".join(f"{v:.3f}" for v in np.degrees(q[0]))])
    dq = np.max(np.abs(calm["hydraulic"]["arm.q"][-1] - calm["ideal actuators"]["arm.q"][-1]))
    df = abs(calm["hydraulic"]["human.force"][-1, 2] / calm["ideal actuators"]["human.force"][-1, 2] - 1)
    pressures = [calm["hydraulic"][f"hydraulics/j{j}.{p}"][0] / 1e6 for j in (1, 2, 3) for p in ("p1", "p2")]
    sections.append(
        "## Static equilibrium (calm water, hand still, 60 s)\n\n"
        + table(["diagram", "human F_z at t=0 (N)", "max abs(F_z/22.239 − 1) (%)",
                 "joint drift (rad)", "joint angles (deg)"], rows)
        + f"\n\nThe two diagrams agree to {dq:.1e} rad in the joint angles and {100 * df:.1e} % "
          f"in the human force. Chamber pressures at rest (MPa, A/B per joint): "
        + ", ".join(f"{pressures[i]:.2f}/{pressures[i + 1]:.2f}" for i in (0, 2, 4))
        + " (HAT_MODEL.md's independent model: 10.45/10.45, 12.81/8.09, 11.19/9.71).")

    # 2. displaced start
    rows = []
    for k_h in (100.0, 500.0, 2000.0):
        r = run(HYDRAULIC, 30.0, sea_state_on=0, hand_motion_on=0, human_stiffness=k_h,
                tip_offset=[0.005, -0.005, 0.010])
        err = np.linalg.norm(r["human.force"] - [0, 0, STATIC_FORCE], axis=1)
        rows.append([f"{k_h:g}", f"{err[0]:.3f}", f"{err[-1]:.2e}",
                     f"{100 * err[-1] / STATIC_FORCE:.1e}"])
    sections.append(
        "## Return from a displaced tip (tip started 5, −5, 10 mm off, 30 s)\n\n"
        + table(["K_h (N/m)", "‖F − F_static‖ at t=0 (N)", "after 30 s (N)", "after 30 s (%)"],
                rows))

    # 3. sea state 5: the published case and what each cause contributes
    rows, cases = [], {}
    for label, sea, hand in (("sea state 5 and the hand's sines", 1, 1),
                             ("sea state 5 alone", 1, 0), ("the hand's sines alone", 0, 1)):
        r = run(HYDRAULIC, sea_state_on=sea, hand_motion_on=hand)
        cases[label] = r
        e = excursions(r)
        rows.append([label] + [f"{e['span'][a]:.1f}" for a in "XYZ"]
                    + [f"{e['fz'][0]:.2f} … {e['fz'][1]:.2f}", f"{e['dfz']:.2f}",
                       f"{r.stats['steps']}", f"{r.stats['rhs_evaluations']}",
                       f"{r.stats['wall_time']:.1f}"])
    e = excursions(cases["sea state 5 and the hand's sines"])
    ratio = {a: e["span"][a] / PUBLISHED_SPAN_MM[a] for a in "XYZ"}
    rows.append(["published (Figs. 21.18–21.20)"]
                + [f"{PUBLISHED_SPAN_MM[a]:.0f}" for a in "XYZ"] + ["", "", "", "", ""])
    ideal = run(IDEAL)
    ei = excursions(ideal)
    rows.append(["ideal actuators, sea and hand"] + [f"{ei['span'][a]:.1f}" for a in "XYZ"]
                + [f"{ei['fz'][0]:.2f} … {ei['fz'][1]:.2f}", f"{ei['dfz']:.2f}",
                   f"{ideal.stats['steps']}", f"{ideal.stats['rhs_evaluations']}",
                   f"{ideal.stats['wall_time']:.1f}"])
    sections.append(
        "## Sea state 5, 120 s (radau, rtol 1e-6; seed 1, seas 45° off the bow)\n\n"
        + table(["case", "tip X span (mm)", "Y span (mm)", "Z span (mm)", "human F_z (N)",
                 "max abs(F_z − 22.24) (N)", "steps", "RHS evals", "wall (s)"], rows)
        + "\n\nTip ranges with sea and hand (m): "
        + ", ".join(f"{a} {e['range'][a][0]:.4f} … {e['range'][a][1]:.4f}" for a in "XYZ")
        + " (published X 1.876 … 1.890, Y −0.005 … 0.004, Z 1.18 … 1.22). Span ratios to the "
          "published: " + ", ".join(f"{a} {ratio[a]:.2f}" for a in "XYZ") + ".")
    for label, suffix in (("sea state 5 and the hand's sines", ""), ("sea state 5 alone", "_sea"),
                          ("the hand's sines alone", "_hand")):
        plot_hat(cases[label], os.path.join(out, "images"), suffix)

    # 4. stability over the human's stiffness
    rows = []
    for k_h in (100.0, 250.0, 500.0, 1000.0, 2000.0):
        r = run(HYDRAULIC, human_stiffness=k_h)
        e = excursions(r)
        qd = float(np.max(np.abs(r["arm.qd"])))
        late = r.t > 60.0
        rows.append([f"{k_h:g}"] + [f"{e['span'][a]:.1f}" for a in "XYZ"]
                    + [f"{e['dfz']:.2f}", f"{qd:.3f}",
                       f"{1e3 * np.ptp(r['arm.tip'][late, 2]):.1f}"])
    sections.append(
        "## Stability over the human's stiffness (sea and hand, 120 s)\n\n"
        + table(["K_h (N/m)", "X span (mm)", "Y span (mm)", "Z span (mm)",
                 "max abs(F_z − 22.24) (N)", "max abs(q̇) (rad/s)", "Z span after 60 s (mm)"], rows))

    # 5. seeds and headings (sea alone)
    rows = []
    for seed in (1, 2, 3, 4, 5):
        e = excursions(run(HYDRAULIC, hand_motion_on=0, seed=seed))
        rows.append([f"{seed}"] + [f"{e['span'][a]:.1f}" for a in "XYZ"] + [f"{e['dfz']:.2f}"])
    sections.append("## Seeds (sea alone, seas 45° off the bow)\n\n"
                    + table(["seed", "X span (mm)", "Y span (mm)", "Z span (mm)",
                             "max abs(F_z − 22.24) (N)"], rows))
    rows = []
    for label, heading in (("head (180°)", math.pi), ("bow (135°)", 0.75 * math.pi),
                           ("beam (90°)", 0.5 * math.pi), ("quartering (45°)", 0.25 * math.pi)):
        e = excursions(run(HYDRAULIC, hand_motion_on=0, heading=heading))
        rows.append([label] + [f"{e['span'][a]:.1f}" for a in "XYZ"] + [f"{e['dfz']:.2f}"])
    sections.append("## Headings (sea alone, seed 1)\n\n"
                    + table(["seas", "X span (mm)", "Y span (mm)", "Z span (mm)",
                             "max abs(F_z − 22.24) (N)"], rows))

    # 6. a stiff against a fixed-step solver on a common grid
    grid = np.linspace(0.0, 120.0, 1201)
    d = blocksim.load(HYDRAULIC)
    stiff = blocksim.simulate(d, t_final=120.0, solver="radau", rtol=1e-6, atol=1e-6,
                              output_times=grid)
    fixed = blocksim.simulate(d, t_final=120.0, solver="rk4", dt=4e-3, output_times=grid)
    diff = float(np.max(np.abs(stiff["arm.tip"] - fixed["arm.tip"])))
    sections.append(
        "## Stiff and fixed-step solvers (sea and hand, 120 s)\n\n"
        f"radau at rtol 1e-6 ({stiff.stats['steps']} steps, {stiff.stats['wall_time']:.1f} s) "
        f"and rk4 at a fixed 4 ms step ({fixed.stats['steps']} steps, "
        f"{fixed.stats['wall_time']:.1f} s) differ on the tip trace by at most "
        f"{1e3 * diff:.2e} mm on a 0.1-s grid.")

    text = ("# HAT validation results\n\nGenerated by `make validate` (examples/validate_hat.py);"
            " discussed in [hat.md](hat.md).\n\n" + "\n\n".join(sections) + "\n")
    path = os.path.join(out, "hat_results.md")
    with open(path, "w", encoding="utf-8") as f:
        f.write(text)
    print(text)
    print(f"wrote {path} and the figures in {os.path.join(out, 'images')}")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=os.path.normpath(os.path.join(HERE, "..", "docs", "validation")))
    main(parser.parse_args().out)
