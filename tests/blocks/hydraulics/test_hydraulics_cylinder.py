"""HydraulicCylinder and RotaryActuator: pressure build-up, volume balance, hydraulic natural
frequency, force and friction, parameter errors."""

import math

import numpy as np
import pytest
from hyd_parts import A1, A2, BETA, STROKE, hat_cylinder, hat_valve, mass, wire_actuator

import blocks
from blocks.hydraulics import HydraulicCylinder, RotaryActuator
from blocksim import Diagram, ParameterError, simulate
from blocksim.testing import BlockHarness

V0 = 1e-4


def _blocked(actuator, q1, q2, position, t_final, solver="rk4", **kw):
    d = Diagram("blocked")
    d.add("act", actuator)
    for name, value in (("q1", q1), ("q2", q2), ("pos", position), ("vel", 0.0)):
        d.add(name, blocks.Constant(value))
    ports = ("x", "v") if isinstance(actuator, HydraulicCylinder) else ("theta", "omega")
    d.connect("q1", "act.Q1")
    d.connect("q2", "act.Q2")
    d.connect("pos", f"act.{ports[0]}")
    d.connect("vel", f"act.{ports[1]}")
    return simulate(d, t_final=t_final, solver=solver, output_times=np.linspace(0, t_final, 11), **kw)


def test_blocked_cylinder_builds_pressure_at_beta_over_v_times_q():
    # ẋ = 0, no leakage: ṗ = β/V·Q with V1 = V01 + A1·x, V2 = V02 + A2·(S − x) fixed,
    # so p(t) = p0 + β·Q·t/V exactly (RK4 integrates a linear function exactly)
    x = 0.1
    r = _blocked(hat_cylinder(p1_0=1e6, p2_0=2e6), 1e-5, -2e-6, x, 0.01, dt=1e-4)
    v1, v2 = V0 + A1 * x, V0 + A2 * (STROKE - x)
    assert r["act.p1"] == pytest.approx(1e6 + BETA * 1e-5 * r.t / v1, rel=1e-12)
    assert r["act.p2"] == pytest.approx(2e6 - BETA * 2e-6 * r.t / v2, rel=1e-12)


def test_cross_port_leakage_equalises_pressures_exponentially():
    # Q = 0, ẋ = 0: d(p1 − p2)/dt = −Ci·β·(1/V1 + 1/V2)·(p1 − p2), and V1·p1 + V2·p2 is constant
    ci, x = 2e-12, 0.2
    r = _blocked(hat_cylinder(leakage=ci, p1_0=12e6, p2_0=4e6), 0.0, 0.0, x, 0.2,
                 solver="radau", rtol=1e-10, atol=1e-6)
    v1, v2 = V0 + A1 * x, V0 + A2 * (STROKE - x)
    rate = ci * BETA * (1 / v1 + 1 / v2)
    assert r["act.p1"] - r["act.p2"] == pytest.approx(8e6 * np.exp(-rate * r.t), rel=1e-6)
    assert v1 * r["act.p1"] + v2 * r["act.p2"] == pytest.approx(v1 * 12e6 + v2 * 4e6, rel=1e-9)


def test_volume_balance_along_a_trajectory():
    # ṗ1 = β/V1·(Q1 − A1·ẋ) gives ∫(Q1 − A1·ẋ)dt = ∫V1/β dp1, and by parts
    # ∫V1 dp1 = [V1·p1] − A1·∫p1·ẋ dt. Both integrals are extra states of the same run.
    d = Diagram("volume_balance")
    d.add("i", blocks.Sine(amplitude=0.006, frequency=2 * math.pi * 3))
    d.add("valve", hat_valve())
    d.add("cyl", hat_cylinder(p1_0=8e6, p2_0=8e6 * A1 / A2))
    d.add("load", mass(200.0, x0=0.15))
    wire_actuator(d)
    d.connect("i", "valve.i")
    d.add("meter", blocks.SFunction(
        derivative=lambda t, u, x, dd: (u[0] - A1 * u[1], u[2] * u[1]),
        inports=["q1", "v", "p1"], outports=0, x0=[0.0, 0.0]))
    d.connect("valve.Q1", "meter.q1")
    d.connect("load.v", "meter.v")
    d.connect("cyl.p1", "meter.p1")
    r = simulate(d, t_final=0.5, solver="radau", rtol=1e-11, atol=1e-9)
    x, p1 = r["load.x"], r["cyl.p1"]
    assert np.ptp(x) > 0.02 and np.ptp(p1) > 1e6     # the piston and the pressure did move
    swept, work = r.final_state.x[-2:]                # ∫(Q1 − A1ẋ)dt, ∫p1·ẋ dt
    v1 = V0 + A1 * x
    rhs = (v1[-1] * p1[-1] - v1[0] * p1[0] - A1 * work) / BETA
    assert swept == pytest.approx(rhs, rel=1e-6)


def test_free_oscillation_at_the_hydraulic_natural_frequency():
    # blocked ports, mass m: ω_h² = β·(A1²/V1 + A2²/V2)/m (HAT_MODEL.md); start balanced
    # (p1·A1 = p2·A2) with a small velocity and measure the period from upward zero
    # crossings of v
    m, x0 = 100.0, 0.16
    d = Diagram("oscillator")
    d.add("zero", blocks.Constant(0.0))
    d.add("cyl", hat_cylinder(p1_0=10e6, p2_0=10e6 * A1 / A2))
    d.add("load", mass(m, x0=x0, v0=0.01))
    d.connect("zero", "cyl.Q1", "cyl.Q2")
    d.connect("load.x", "cyl.x")
    d.connect("load.v", "cyl.v")
    d.connect("cyl.force", "load.f")
    r = simulate(d, t_final=0.15, solver="radau", rtol=1e-10, atol=1e-10,
                 output_times=np.linspace(0, 0.15, 30001))
    v = r["load.v"]
    up = np.nonzero((v[:-1] < 0) & (v[1:] >= 0))[0]
    t_up = r.t[up] - v[up] * (r.t[up + 1] - r.t[up]) / (v[up + 1] - v[up])
    omega = 2 * math.pi * (len(t_up) - 1) / (t_up[-1] - t_up[0])
    v1, v2 = V0 + A1 * x0, V0 + A2 * (STROKE - x0)
    omega_h = math.sqrt(BETA * (A1 ** 2 / v1 + A2 ** 2 / v2) / m)
    assert len(t_up) >= 5
    assert omega == pytest.approx(omega_h, rel=0.02)


def test_force_and_friction():
    # F = p1·A1 − p2·A2 − c·v − Fc·tanh(v/vs)
    cyl = hat_cylinder(viscous_friction=2000.0, coulomb_friction=300.0, coulomb_velocity=0.01,
                       p1_0=12e6, p2_0=8e6)
    h = BlockHarness(cyl, {"v": 0.0})    # the force reads only v; both chambers free
    for v in (-0.2, -0.003, 0.0, 0.004, 0.3):
        f = h.output("force", u={"v": v}, x=[12e6, 8e6])
        assert f == pytest.approx(12e6 * A1 - 8e6 * A2 - 2000 * v - 300 * math.tanh(v / 0.01),
                                  rel=1e-14)
    # friction dissipates: F_friction·v ≥ 0
    assert all(cyl.friction(v) * v >= 0 for v in np.linspace(-1, 1, 41))


def test_rotary_actuator_builds_pressure_with_angle_dependent_volumes():
    # vane: V1 = V01 + D·(θ − θmin), V2 = V02 + D·(θmax − θ); blocked shaft, p(t) = p0 + β·Q·t/V
    d_, lo, hi, th = 2.5e-4, -math.radians(100), math.radians(100), 0.3
    act = RotaryActuator(displacement=d_, angle_min=lo, angle_max=hi, dead_volume_1=5e-5,
                         dead_volume_2=5e-5, p1_0=3e6, p2_0=3e6)
    r = _blocked(act, 2e-5, 1e-5, th, 0.01, dt=1e-4)
    v1, v2 = 5e-5 + d_ * (th - lo), 5e-5 + d_ * (hi - th)
    assert r["act.p1"] == pytest.approx(3e6 + BETA * 2e-5 * r.t / v1, rel=1e-12)
    assert r["act.p2"] == pytest.approx(3e6 + BETA * 1e-5 * r.t / v2, rel=1e-12)
    # torque = D·(p1 − p2) − c·ω − Tc·tanh(ω/ωs); a motor has constant volumes
    act = RotaryActuator(displacement=d_, viscous_friction=200.0, coulomb_friction=30.0,
                         kind="motor")
    tq = BlockHarness(act, {"omega": 0.05}).output("torque", x=[12e6, 9e6])
    assert tq == pytest.approx(d_ * 3e6 - 200 * 0.05 - 30 * math.tanh(5.0), rel=1e-14)
    assert act.volumes(1.0) == act.volumes(-3.0) == (5e-5, 5e-5)


def test_hat_joint_1_hydraulic_frequency_is_17_rad_per_s():
    # HAT_MODEL.md design point: joint 1 (D = 2.5e-4 m³/rad, ±100°, V0 = 5e-5 m³) has
    # ω_h ≈ 17 rad/s with the other joints locked. By hand, the arm's yaw inertia at
    # the home pose (slender rods; radii from the axis 0–0.2 m link 1, 0.2–0.770 m link 2,
    # 0.770–1.880 m link 3, payload at 1.880 m; J = m(r1² + r1·r2 + r2²)/3 per rod):
    r1, r2 = 0.2 + 1.2 * math.cos(math.radians(61.64)), 1.88
    inertia = (80 * 0.2 ** 2 / 3 + 60 * (0.04 + 0.2 * r1 + r1 ** 2) / 3
               + 40 * (r1 ** 2 + r1 * r2 + r2 ** 2) / 3 + 226.7 * r2 ** 2)
    v = 5e-5 + 2.5e-4 * math.radians(100)
    omega_h = math.sqrt(BETA * 2.5e-4 ** 2 * (2 / v) / inertia)   # ω_h² = β·D²(1/V1 + 1/V2)/J
    assert omega_h == pytest.approx(17, abs=0.5)
    d = Diagram("yaw")
    d.add("zero", blocks.Constant(0.0))
    d.add("act", RotaryActuator(displacement=2.5e-4, angle_min=-math.radians(100),
                                angle_max=math.radians(100), p1_0=10.45e6, p2_0=10.45e6))
    d.add("arm", mass(inertia, x0=0.0, v0=0.01))
    d.connect("zero", "act.Q1", "act.Q2")
    d.connect("arm.x", "act.theta")
    d.connect("arm.v", "act.omega")
    d.connect("act.torque", "arm.f")
    r = simulate(d, t_final=2.0, solver="radau", rtol=1e-10, atol=1e-10,
                 output_times=np.linspace(0, 2.0, 20001))
    w = r["arm.v"]
    up = np.nonzero((w[:-1] < 0) & (w[1:] >= 0))[0]
    t_up = r.t[up] - w[up] * (r.t[up + 1] - r.t[up]) / (w[up + 1] - w[up])
    assert 2 * math.pi * (len(t_up) - 1) / (t_up[-1] - t_up[0]) == pytest.approx(omega_h, rel=0.02)


def test_bad_parameters_name_the_block_and_parameter():
    with pytest.raises(ParameterError, match=r"^HydraulicCylinder: parameter 'rod_side_area' must be "
                                             r"smaller than cap_area \(0.001 m²\), got 0.002 m²$"):
        HydraulicCylinder(cap_area=1e-3, rod_side_area=2e-3, stroke=0.3)
    with pytest.raises(ParameterError, match=r"^HydraulicCylinder: parameter 'p1_0' must lie within "
                                             r"\[min_pressure, max_pressure\] = \[0, 2.5e\+07\] Pa, "
                                             r"got 3e\+07 Pa$"):
        hat_cylinder(p1_0=30e6)
    with pytest.raises(ParameterError, match=r"^RotaryActuator: parameter 'max_pressure' must exceed "
                                             r"min_pressure \(1e\+06 Pa\), got 1e\+06 Pa$"):
        RotaryActuator(displacement=1e-4, min_pressure=1e6, max_pressure=1e6, p1_0=1e6, p2_0=1e6)
    with pytest.raises(ParameterError, match=r"^HydraulicCylinder: missing required parameter "
                                             r"'stroke'"):
        HydraulicCylinder(cap_area=1e-3, rod_side_area=5e-4)
