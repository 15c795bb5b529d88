"""The HAT flagship's linear analysis: the figures and numbers of docs/validation/hat_linear.md.

    python examples/linearize_hat.py [-o docs/images]

At the rest state (calm sea, still hand) it linearises diagrams/hat.yaml and writes:
hat_linear_step.png (linear step responses against the nonlinear diagram's response to
a 1e-4 rad step of id_command), hat_linear_root_locus.png (the poles as the human's
stiffness K_h goes from 100 to 2000 N/m), hat_linear_bode.png (the joint loops, cut at
the valve currents) and prints the tables of the page.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import time

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from scipy.signal import StateSpace, lsim  # noqa: E402

import blocksim  # noqa: E402
from blocksim.linear.margins import bandwidth  # noqa: E402
from blocksim.linear.text import pole_table  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
HAT = os.path.join(HERE, "..", "diagrams", "hat.yaml")
AT_REST = {"sea_state_on": 0, "hand_motion_on": 0}
STEP, STEP_TIME, SPAN = 1e-4, 0.5, 3.0      # rad, s, s
BLEEDS = {"hydraulics/j1/actuator.leakage": 0.0, "hydraulics/j2/cylinder.leakage": 0.0,
          "hydraulics/j3/cylinder.leakage": 0.0}


def rest_model(**overrides):
    return blocksim.load(HAT, dict(AT_REST, **overrides)).compile()


def small_signal(joint: int, t):
    """arm.q's response to a STEP rad step of joint `joint`'s desired angle, nonlinear
    (the diagram, minus its rest value) and linear, at the times t − STEP_TIME >= 0."""
    amplitude = [STEP if k == joint else 0.0 for k in range(3)]
    diagram = blocksim.load(HAT, dict(AT_REST, id_time=STEP_TIME, id_amplitude=amplitude))
    run = blocksim.simulate(diagram, t_final=STEP_TIME + t[-1], output_times=STEP_TIME + t)
    nonlinear = run["arm.q"] - run["arm.q"][0]
    lin = blocksim.linearize(rest_model(), [f"id_command.out[{joint}]"], ["arm.q"])
    _, linear, _ = lsim(StateSpace(lin.A, lin.B, lin.C, lin.D), np.full(t.size, STEP), t)
    return nonlinear, linear


def closed_port_modes():
    """|λ| of the oscillatory modes with the valves shut (loops cut at the currents) and the
    bleeds off, against the formula: other joints locked, and joints coupled by M(q)."""
    model = rest_model(**BLEEDS)
    lin = blocksim.linearize(model, ["currents.out"], ["arm.q"], open_loops=["currents.out"])
    poles = lin.poles()
    linear = np.sort(np.abs(poles[(poles.imag > 1.0)]))
    q = lin.point.x[[model.block("arm").x_start + k for k in range(3)]]
    stiffness = np.zeros(3)
    for j in range(3):
        stiffness[j] = oil_stiffness(model, j, q[j])
    M = model.block("arm").block.arm.mass_matrix(q)
    locked = np.sqrt(stiffness / np.diag(M))
    coupled = np.sort(np.sqrt(np.linalg.eigvals(np.linalg.solve(M, np.diag(stiffness))).real))
    return linear, locked, coupled


def oil_stiffness(model, j, theta):
    """β·(A1²/V1 + A2²/V2)·r² (N·m/rad) of joint j+1 with its ports closed at angle θ:
    r = dL/dθ of the linkage (joints 2, 3), or the vane displacement D (joint 1)."""
    p = {name: model.block(f"hydraulics/j{j + 1}/{name}").block for name in
         (("actuator",) if j == 0 else ("cylinder", "linkage"))}
    if j == 0:
        act = p["actuator"]
        D = act.displacement
        v1 = act.dead_volume_1 + D * (theta - act.angle_min)
        v2 = act.dead_volume_2 + D * (act.angle_max - theta)
        return act.bulk_modulus * D * D * (1 / v1 + 1 / v2)
    cyl, link = p["cylinder"], p["linkage"]
    a, b, phi = link.pin_radius_a, link.pin_radius_b, theta + link.phi_offset
    length = math.sqrt(a * a + b * b - 2 * a * b * math.cos(phi))      # law of cosines
    r = a * b * math.sin(phi) / length
    x = length - link.retracted_length
    A1, A2 = cyl.cap_area, cyl.rod_side_area
    v1, v2 = cyl.dead_volume_cap + A1 * x, cyl.dead_volume_rod + A2 * (cyl.stroke - x)
    return cyl.bulk_modulus * (A1 * A1 / v1 + A2 * A2 / v2) * r * r


def accommodation_poles(stiffnesses):
    """The poles at rest for each K_h (N/m), and the ideal-servo accommodation pole
    −K_a·α·K_h/(1 + K_a·α·B_h): a perfectly tracking arm under the admittance law."""
    out = []
    for k_h in stiffnesses:
        lin = blocksim.linearize(rest_model(human_stiffness=float(k_h)), ["id_command.out"],
                                 ["arm.q"])
        out.append(lin.poles())
    return out


def accommodation_modes(poles, k_h):
    """The three real poles nearest the ideal-servo one (X, Y, Z of the tip)."""
    real = poles[np.abs(poles.imag) < 1e-9].real
    return np.sort(real[np.argsort(np.abs(real - ideal_accommodation_pole(k_h)))[:3]])


def ideal_accommodation_pole(k_h, K_a=3e-5, alpha=100.0, B_h=15.0):
    return -K_a * alpha * k_h / (1 + K_a * alpha * B_h)


def joint_loops(model):
    """Per joint: the loop transfer at its valve current, its margins, and the closed
    joint loop's −3 dB bandwidth with the accommodation loop cut (planner.q held)."""
    loops = []
    rest = blocksim.linearize(model, ["id_command.out"], ["arm.q"]).point   # solved once
    for j in range(3):
        L = blocksim.loop_transfer(model, f"currents.out[{j}]", at=rest)
        T = blocksim.linearize(model, [f"id_command.out[{j}]"], [f"arm.q[{j}]"], at=rest,
                               open_loops=["planner.q"])
        loops.append((L, L.margins(), bandwidth(T), T))
    return loops


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("-o", "--out", default=os.path.join(HERE, "..", "docs", "images"))
    out = parser.parse_args(argv).out
    os.makedirs(out, exist_ok=True)

    model = rest_model()
    start = time.perf_counter()
    lin = blocksim.linearize(model, ["id_command.out"], ["arm.q"])
    print(f"linear model id_command.out -> arm.q at rest: {len(lin.states)} states "
          f"({time.perf_counter() - start:.2f} s)")
    print("\n".join(pole_table(lin)))
    print("methods:", {m: sum(1 for v in lin.report.values() if v == m)
                       for m in sorted(set(lin.report.values()))})

    t = np.linspace(0.0, SPAN, 601)
    fig, axes = plt.subplots(1, 3, sharex=True, figsize=(12, 4.2))
    print("\nsmall-signal step (1e-4 rad): max |nonlinear - linear| / peak, per joint stepped")
    for j in range(3):
        nonlinear, linear = small_signal(j, t)
        peak = np.max(np.abs(linear[:, j]))
        err = np.max(np.abs(nonlinear - linear), axis=0) / peak
        print(f"  joint {j + 1}: " + ", ".join(f"q{k + 1} {err[k]:.2e}" for k in range(3)))
        ax = axes[j]
        for k, color in enumerate(("tab:blue", "tab:orange", "tab:green")):
            ax.plot(t, 1e3 * nonlinear[:, k], lw=2.4, color=color, alpha=0.6,
                    label=f"q{k + 1}, nonlinear diagram")
            ax.plot(t, 1e3 * linear[:, k], lw=1.0, ls="--", color="k",
                    label="linear model" if k == 2 else None)
        ax.grid(True, alpha=0.3)
        ax.set_title(f"step of q{j + 1},des (1e-4 rad)")
        ax.set_xlabel("t after the step [s]")
    axes[0].set_ylabel("joint angle change [mrad]")
    axes[0].legend(fontsize="small")
    fig.suptitle("HAT at rest: response to a 1e-4 rad step of the desired joint angle")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "hat_linear_step.png"), dpi=110)
    plt.close(fig)

    linear, locked, coupled = closed_port_modes()
    print("\nclosed-port hydraulic modes (bleeds off), rad/s")
    print("  formula, other joints locked:  " + ", ".join(f"{v:.2f}" for v in locked))
    print("  formula, joints coupled by M:  " + ", ".join(f"{v:.2f}" for v in coupled))
    print("  linear model |lambda|:         " + ", ".join(f"{v:.2f}" for v in linear))

    stiffnesses = np.array([100, 200, 300, 500, 750, 1000, 1500, 2000])
    poles = accommodation_poles(stiffnesses)
    fig, (ax_all, ax_slow) = plt.subplots(1, 2, figsize=(11, 4.8))
    cmap = plt.get_cmap("viridis")
    print("\nK_h [N/m], slowest accommodation poles, ideal-servo pole, max Re(pole)")
    for k_h, p in zip(stiffnesses, poles):
        color = cmap((k_h - stiffnesses[0]) / (stiffnesses[-1] - stiffnesses[0]))
        for ax in (ax_all, ax_slow):
            ax.scatter(p.real, p.imag, s=14, color=color)
        ax_slow.scatter([ideal_accommodation_pole(k_h)], [0.25], marker="v", s=40, color=color)
        slow = accommodation_modes(p, k_h)
        print(f"  {k_h:5.0f}  {np.round(slow, 3)}  {ideal_accommodation_pole(k_h):.3f}  "
              f"{p.real.max():.3f}")
    ideal = ideal_accommodation_pole(np.linspace(100, 2000, 50))
    ax_slow.plot(ideal, 0 * ideal, "r-", lw=1, label="ideal servo −K_a α K_h/(1 + K_a α B_h) (▼)")
    ax_slow.set_xlim(-8, 0.2)
    ax_slow.set_ylim(-3, 3)
    ax_slow.legend(fontsize="small", loc="upper left")
    ax_all.set_title("all poles")
    ax_slow.set_title("near the origin: the accommodation loop")
    for ax in (ax_all, ax_slow):
        ax.axvline(0, color="k", lw=0.6)
        ax.set_xlabel("Re [1/s]")
        ax.set_ylabel("Im [rad/s]")
        ax.grid(True, alpha=0.3)
    sm = plt.cm.ScalarMappable(cmap=cmap, norm=plt.Normalize(stiffnesses[0], stiffnesses[-1]))
    fig.colorbar(sm, ax=ax_slow, label="K_h [N/m]")
    fig.suptitle("HAT at rest: poles as the human's stiffness K_h goes from 100 to 2000 N/m")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "hat_linear_root_locus.png"), dpi=110)
    plt.close(fig)

    loops = joint_loops(model)
    w = np.logspace(-1, 3.3, 600)
    fig, (ax_mag, ax_ph) = plt.subplots(2, 1, sharex=True, figsize=(8, 6.5))
    print("\njoint loops cut at the valve current: gain margin, phase margin, bandwidth")
    for j, (L, (gm, pm, w_gm, w_pm), bw, T) in enumerate(loops):
        h = L.frequency_response(w)[0, 0]
        label = f"joint {j + 1}: GM {20 * math.log10(gm):.1f} dB, PM {pm:.0f}°"
        ax_mag.semilogx(w, 20 * np.log10(np.abs(h)), label=label)
        phase = np.degrees(np.unwrap(np.angle(h)))
        ax_ph.semilogx(w, phase - 360 * np.ceil(phase[-1] / 360))   # ends in (−360°, 0°]
        print(f"  joint {j + 1}: GM {gm:.3g} ({20 * math.log10(gm):.1f} dB) at {w_gm:.3g} rad/s, "
              f"PM {pm:.1f} deg at {w_pm:.3g} rad/s, closed-loop bandwidth {bw:.3g} rad/s")
    ax_mag.axhline(0, color="k", lw=0.6)
    ax_ph.axhline(-180, color="k", lw=0.6)
    ax_mag.set_ylabel("|L| [dB]")
    ax_ph.set_ylabel("∠L [deg]")
    ax_ph.set_xlabel("ω [rad/s]")
    ax_mag.legend(fontsize="small")
    for ax in (ax_mag, ax_ph):
        ax.grid(True, which="both", alpha=0.3)
    fig.suptitle("HAT joint loops at rest, cut at the valve currents (other loops closed)")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "hat_linear_bode.png"), dpi=110)
    plt.close(fig)
    return 0


if __name__ == "__main__":
    sys.exit(main())
