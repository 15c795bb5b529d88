"""cylinder_joint and rotary_joint subsystems: ports, wiring into an arm, HAT joint frequencies."""

import math

import numpy as np
import pytest
from hyd_parts import A1, A2, BETA, LPM

import blocks
from blocks.hydraulics import cylinder_joint, rotary_joint
from blocksim import Diagram, simulate

PORTS_IN, PORTS_OUT = ["current", "theta", "theta_dot"], ["torque", "p1", "p2", "spool"]
HOME = {2: math.radians(61.64), 3: math.radians(-83.97)}
PHI0 = {2: math.radians(28.36), 3: math.radians(173.97)}
TORQUE = {2: 4308.0, 3: 2662.0}
CI = {2: 1.2e-11, 3: 1.8e-11}


def hat_cylinder_joint(j, **cylinder):
    cyl = dict(cap_area=A1, rod_side_area=A2, stroke=0.32, leakage=CI[j])
    cyl.update(cylinder)
    return cylinder_joint(valve=dict(rated_flow=38 * LPM), cylinder=cyl,
                          linkage=dict(pin_radius_a=0.2, pin_radius_b=0.6, phi_offset=PHI0[j],
                                       retracted_length=0.455, stroke=0.32,
                                       theta_min=HOME[j] - 0.5, theta_max=HOME[j] + 0.5),
                          hold_torque=TORQUE[j], theta0=HOME[j])


def inertia_block(inertia, theta0, load_torque, theta_dot0=0.0):
    # J·θ̈ = τ − τ_load; outputs θ and θ̇ from the state (no feedthrough)
    return blocks.SFunction(output=lambda t, u, x, d: (x[0], x[1]),
                            derivative=lambda t, u, x, d: (x[1], (u[0] - load_torque) / inertia),
                            inports=["tau"], outports=["q", "qd"], feedthrough=False,
                            x0=[theta0, theta_dot0])


def run_joint(sub, inertia, theta0, load_torque, t_final):
    d = Diagram("joint_on_inertia")
    d.add("joint", sub)
    d.add("i", blocks.Constant(sub.equilibrium.current if sub.equilibrium else 0.0))
    d.add("arm", inertia_block(inertia, theta0, load_torque, theta_dot0=0.01))
    d.connect("i", "joint.current")
    d.connect("arm.q", "joint.theta")
    d.connect("arm.qd", "joint.theta_dot")
    d.connect("joint.torque", "arm.tau")
    return simulate(d, t_final=t_final, solver="radau", rtol=1e-9, atol=1e-9,
                    output_times=np.linspace(0, t_final, 20001))


def frequency(t, w):
    up = np.nonzero((w[:-1] < 0) & (w[1:] >= 0))[0]
    t_up = t[up] - w[up] * (t[up + 1] - t[up]) / (w[up + 1] - w[up])
    return 2 * math.pi * (len(t_up) - 1) / (t_up[-1] - t_up[0])


def test_both_joints_export_the_same_ports():
    cyl = hat_cylinder_joint(2)
    rot = rotary_joint(actuator=dict(displacement=2.5e-4))
    for sub in (cyl, rot):
        assert sub.input_names() == PORTS_IN and sub.output_names() == PORTS_OUT
    assert rot.equilibrium is None and cyl.equilibrium.current > 0


# HAT_MODEL.md: hydraulic natural frequencies (other joints locked) 34 and 53 rad/s for
# joints 2 and 3. Inertias by hand at the home pose (slender rods, payload 226.7 kg):
# joint 3: link 3 about its end, 40·1.2²/3, plus the payload at 1.2 m;
# joint 2: link 2 about its end, link 3 by parallel axes (COM at distance d3), payload at r.
def _elbow_geometry():
    q2, q23 = HOME[2], HOME[2] + HOME[3]
    tip = np.array([1.2 * math.cos(q2) + 1.2 * math.cos(q23), 1.2 * math.sin(q2) + 1.2 * math.sin(q23)])
    com3 = np.array([1.2 * math.cos(q2) + 0.6 * math.cos(q23), 1.2 * math.sin(q2) + 0.6 * math.sin(q23)])
    return tip @ tip, com3 @ com3


J3 = 40 * 1.2 ** 2 / 3 + 226.7 * 1.2 ** 2
J2 = 60 * 1.2 ** 2 / 3 + 40 * (1.2 ** 2 / 12 + _elbow_geometry()[1]) + 226.7 * _elbow_geometry()[0]


@pytest.mark.parametrize("j, inertia, published", [(2, J2, 34.0), (3, J3, 53.0)])
def test_hat_cylinder_joint_frequency(j, inertia, published):
    # ω_h² = β·(A1²/V1 + A2²/V2)·(dL/dθ)²/J with the home extension x = L − 0.455 m
    length = math.sqrt(0.2 ** 2 + 0.6 ** 2)
    arm = 0.2 * 0.6 / length
    x = length - 0.455
    v1, v2 = 1e-4 + A1 * x, 1e-4 + A2 * (0.32 - x)
    omega_h = math.sqrt(BETA * (A1 ** 2 / v1 + A2 ** 2 / v2) * arm ** 2 / inertia)
    assert omega_h == pytest.approx(published, abs=0.5)     # published to the integer
    # the design's cross-port bleed damps the joint nearly critically (that is its
    # purpose); the undamped frequency shows with the bleed off and the valve shut
    r = run_joint(hat_cylinder_joint(j, leakage=0.0), inertia, HOME[j], TORQUE[j], 0.5)
    assert frequency(r.t, r["arm.qd"]) == pytest.approx(omega_h, rel=0.02)


def test_rotary_joint_holds_and_oscillates_at_its_frequency():
    # ω_h² = β·D²·(1/V1 + 1/V2)/J at mid-range, V = V0 + D·100°; no bleed, so undamped
    inertia = 892.0
    sub = rotary_joint(valve=dict(rated_flow=10 * LPM),
                       actuator=dict(displacement=2.5e-4, angle_min=-math.radians(100),
                                     angle_max=math.radians(100)),
                       hold_torque=500.0)
    r = run_joint(sub, inertia, 0.0, 500.0, 2.0)
    v = 5e-5 + 2.5e-4 * math.radians(100)
    omega_h = math.sqrt(BETA * 2.5e-4 ** 2 * 2 / v / inertia)
    assert frequency(r.t, r["arm.qd"]) == pytest.approx(omega_h, rel=0.02)
    assert np.max(np.abs(r["arm.q"])) < 2e-3     # a 0.01 rad/s nudge, not a drift


def test_blocks_are_registered_by_class_name():
    import blocks.hydraulics as hyd
    from blocksim.registry import get_block_type
    for name in ("ServoValve", "HydraulicCylinder", "RotaryActuator", "CylinderLinkage",
                 "PressureSource"):
        assert get_block_type(name) is getattr(hyd, name)


def test_docs_list_every_parameter():
    # docs/hydraulics.md's tables must not fall behind the declarations
    import pathlib

    import blocks.hydraulics as hyd
    text = (pathlib.Path(__file__).parents[3] / "docs" / "hydraulics.md").read_text()
    for name in ("ServoValve", "HydraulicCylinder", "RotaryActuator", "CylinderLinkage",
                 "PressureSource"):
        for param in getattr(hyd, name).parameter_specs():
            assert f"`{param}`" in text, f"{name}.{param} missing from docs/hydraulics.md"
