"""hydraulic_equilibrium: the pressures and holding current of a static load; HAT design point."""

import math
import re

import numpy as np
import pytest
from hyd_parts import A1, A2, KV, LPM, PR, PS, hat_cylinder, hat_valve

import blocks
from blocks.hydraulics import (CylinderLinkage, RotaryActuator, cylinder_joint,
                               hydraulic_equilibrium)
from blocksim import Diagram, ParameterError, simulate

# HAT_MODEL.md design point: joints 2 and 3 through a = 0.2 m, b = 0.6 m linkages at
# φ = 90° (home), static torques (0, 4308, 2662) N·m, cross-port bleeds Ci
HOME = {2: math.radians(61.64), 3: math.radians(-83.97)}
PHI0 = {2: math.radians(28.36), 3: math.radians(173.97)}
TORQUE = {1: 0.0, 2: 4308.0, 3: 2662.0}
CI = {1: 6e-12, 2: 1.2e-11, 3: 1.8e-11}
PUBLISHED = {1: (10.45e6, 10.45e6), 2: (12.81e6, 8.09e6), 3: (11.19e6, 9.71e6)}


def hat_linkage(j):
    return CylinderLinkage(pin_radius_a=0.2, pin_radius_b=0.6, phi_offset=PHI0[j],
                           retracted_length=0.455, stroke=0.32, theta_min=HOME[j] - 0.5,
                           theta_max=HOME[j] + 0.5)


def hat_joint_equilibrium(j):
    if j == 1:
        act = RotaryActuator(displacement=2.5e-4, angle_min=-math.radians(100),
                             angle_max=math.radians(100), leakage=CI[1])
        return hydraulic_equilibrium(hat_valve(rated_flow=10 * LPM), act, TORQUE[1])
    return hydraulic_equilibrium(hat_valve(), hat_cylinder(leakage=CI[j]), TORQUE[j],
                                 linkage=hat_linkage(j), theta=HOME[j])


@pytest.mark.parametrize("j", [1, 2, 3])
def test_hat_design_point_equilibrium_pressures(j):
    eq = hat_joint_equilibrium(j)
    # published A/B pressures, printed to 0.01 MPa
    assert eq.p1 == pytest.approx(PUBLISHED[j][0], abs=0.005e6)
    assert eq.p2 == pytest.approx(PUBLISHED[j][1], abs=0.005e6)


@pytest.mark.parametrize("j", [2, 3])
def test_cylinder_equilibrium_in_closed_form(j):
    # at rest the valve feeds the leak: K_v·u·sg(Ps − p1) = Ci·Δp = K_v·u·sg(p2 − Pr), so
    # (sg strictly increasing) p1 + p2 = Ps + Pr; with p1·A1 − p2·A2 = F = τ/(dL/dθ):
    # p1 = (F + A2·(Ps + Pr))/(A1 + A2), and the holding current
    # i = i_rated·Ci·(p1 − p2)/(K_v·sg(Ps − p1))
    eq = hat_joint_equilibrium(j)
    arm = 0.2 * 0.6 / math.sqrt(0.2 ** 2 + 0.6 ** 2)          # ab·sin 90°/L
    force = TORQUE[j] / arm
    p1 = (force + A2 * (PS + PR)) / (A1 + A2)
    p2 = PS + PR - p1
    sg = (PS - p1) / ((PS - p1) ** 2 + 2e4 ** 2) ** 0.25
    current = 0.015 * CI[j] * (p1 - p2) / (KV * sg)
    assert (eq.p1, eq.p2, eq.current, eq.load) == pytest.approx((p1, p2, current, force), rel=1e-9)
    assert eq.current > 0.0              # the leak keeps the valve open: not zero
    assert eq.leak_flow == pytest.approx(CI[j] * (p1 - p2), rel=1e-12)


def test_rotary_and_leakless_equilibria():
    # rotary: D·(p1 − p2) = τ with p1 + p2 = Ps + Pr
    act = RotaryActuator(displacement=2.5e-4, leakage=6e-12)
    eq = hydraulic_equilibrium(hat_valve(rated_flow=10 * LPM), act, 1500.0)
    assert (eq.p1, eq.p2) == pytest.approx(((PS + PR + 1500 / 2.5e-4) / 2,
                                            (PS + PR - 1500 / 2.5e-4) / 2), rel=1e-9)
    # no leak anywhere: the limit of a vanishing leak, same pressures, no current
    eq = hydraulic_equilibrium(hat_valve(), hat_cylinder(), 2e4)
    p1 = (2e4 + A2 * (PS + PR)) / (A1 + A2)
    assert (eq.p1, eq.p2, eq.spool, eq.current) == pytest.approx((p1, PS + PR - p1, 0.0, 0.0),
                                                                 rel=1e-9)


def test_valve_leakage_and_underlap_equilibrium_holds_at_rest():
    # a general valve: solved numerically; checked by simulating the blocked cylinder
    # from it with the holding current — nothing may move
    valve = hat_valve(underlap=0.01, leakage=1e-13)
    cyl = hat_cylinder(leakage=1e-11)
    eq = hydraulic_equilibrium(valve, cyl, 1.5e4)
    d = Diagram("hold")
    d.add("i", blocks.Constant(eq.current))
    d.add("valve", valve.with_params(spool_0=eq.spool))
    d.add("cyl", cyl.with_params(p1_0=eq.p1, p2_0=eq.p2))
    d.add("x", blocks.Constant(0.1))
    d.add("v", blocks.Constant(0.0))
    d.connect("i", "valve.i")
    d.connect("valve.Q1", "cyl.Q1")
    d.connect("valve.Q2", "cyl.Q2")
    d.connect("cyl.p1", "valve.p1")
    d.connect("cyl.p2", "valve.p2")
    d.connect("x", "cyl.x")
    d.connect("v", "cyl.v")
    r = simulate(d, t_final=1.0, solver="radau", rtol=1e-10, atol=1e-6)
    assert r["cyl.force"] == pytest.approx(np.full(len(r.t), 1.5e4), rel=1e-8)
    assert r["cyl.p1"] == pytest.approx(eq.p1, rel=1e-10)


def test_loaded_joint_starts_at_rest():
    # joint 3 on its inertia under gravity: J·θ̈ = τ_joint − τ_static. Built with
    # hold_torque, fed the equilibrium current, it must not move.
    sub = cylinder_joint(valve=dict(), cylinder=dict(cap_area=A1, rod_side_area=A2, stroke=0.32,
                                                     leakage=CI[3], viscous_friction=2000.0,
                                                     coulomb_friction=300.0),
                         linkage=dict(pin_radius_a=0.2, pin_radius_b=0.6, phi_offset=PHI0[3],
                                      retracted_length=0.455, stroke=0.32,
                                      theta_min=HOME[3] - 0.5, theta_max=HOME[3] + 0.5),
                         hold_torque=TORQUE[3], theta0=HOME[3])
    d = Diagram("held")
    d.add("joint", sub)
    d.add("i", blocks.Constant(sub.equilibrium.current))
    d.add("arm", blocks.SFunction(output=lambda t, u, x, dd: (x[0], x[1]),
                                  derivative=lambda t, u, x, dd: (x[1], (u[0] - TORQUE[3]) / 345.65),
                                  inports=["tau"], outports=["q", "qd"], feedthrough=False,
                                  x0=[HOME[3], 0.0]))
    d.connect("i", "joint.current")
    d.connect("arm.q", "joint.theta")
    d.connect("arm.qd", "joint.theta_dot")
    d.connect("joint.torque", "arm.tau")
    r = simulate(d, t_final=2.0, solver="radau", rtol=1e-10, atol=1e-9)
    assert np.max(np.abs(r["arm.q"] - HOME[3])) < 1e-9
    assert r["joint.p1"] == pytest.approx(sub.equilibrium.p1, rel=1e-9)
    assert r["joint.torque"] == pytest.approx(TORQUE[3], rel=1e-9)


def test_equilibrium_errors():
    # stall forces: Pr·A1 − Ps·A2 (retracting) and Ps·A1 − Pr·A2 (extending)
    lo, hi = PR * A1 - PS * A2, PS * A1 - PR * A2
    with pytest.raises(ParameterError, match="^" + re.escape(
            f"hydraulic_equilibrium: load needs an actuator force of 70000 (N or N·m), outside "
            f"what Ps = 2.07e+07 Pa and Pr = 200000 Pa can hold: ({lo:.6g}, {hi:.6g})") + "$"):
        hydraulic_equilibrium(hat_valve(), hat_cylinder(), 7e4)
    with pytest.raises(ParameterError, match=r"^hydraulic_equilibrium: 'theta' \(rad\) is needed"):
        hydraulic_equilibrium(hat_valve(), hat_cylinder(), 1e3, linkage=hat_linkage(2))
    with pytest.raises(ParameterError, match=r"^hydraulic_equilibrium: 'actuator' must be a "
                                             r"HydraulicCylinder or a RotaryActuator, got ServoValve$"):
        hydraulic_equilibrium(hat_valve(), hat_valve(), 1e3)
    with pytest.raises(ParameterError, match=r"^cylinder_joint: 'theta0' \(rad\) is needed"):
        cylinder_joint(cylinder=dict(cap_area=A1, rod_side_area=A2, stroke=0.32),
                       linkage=dict(pin_radius_a=0.2, pin_radius_b=0.6, phi_offset=PHI0[2],
                                    retracted_length=0.455, stroke=0.32, theta_min=0.5,
                                    theta_max=1.5), hold_torque=100.0)
