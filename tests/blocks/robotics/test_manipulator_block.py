"""The ManipulatorDynamics block: wiring, feedthrough, statics, energy, joint stops."""

import math

import numpy as np
import pytest
from scipy.integrate import quad, solve_ivp

import blocks
from blocksim import AlgebraicLoopError, Diagram, ParameterError, simulate
from blocks.robotics import Link, ManipulatorDynamics, SerialArm, hat_arm
from blocks.robotics.presets import HAT_HOME

L, M, G = 1.5, 10.0, 9.81


def vertical_pendulum(method="numeric"):
    """One revolute joint whose axis is horizontal (mount Rx(90°)): q = 0 holds the link
    horizontal, q > 0 lifts the tip. A point mass M at the tip, a massless link."""
    mount = np.eye(4)
    mount[1:3, 1:3] = [[0.0, -1.0], [1.0, 0.0]]   # Rx(+90°)
    return SerialArm([Link(a=L, alpha=0.0, d=0.0, mass=0.0)], mount=mount, payload=M,
                     gravity=(0, 0, -G), method=method)


def wired(arm, q0, tau=None, dynamics=None):
    """The arm block with a still sea and no tool force; `tau` a constant torque, or
    None to leave the torque input for the caller to wire."""
    d = Diagram("arm")
    d.add("sea", blocks.Constant(np.zeros(18)))
    d.add("f", blocks.Constant(np.zeros(3)))
    d.add("arm", dynamics or ManipulatorDynamics(arm=arm, q0=q0))
    d.connect("sea", "arm.sea")
    d.connect("f", "arm.f_ext")
    if tau is not None:
        d.add("tau", blocks.Constant(tau))
        d.connect("tau", "arm.tau")
    return d


def open_loop(arm, q0, tau=None):
    return wired(arm, q0, np.zeros(arm.n) if tau is None else tau)


def test_pendulum_matches_the_hand_written_equation():
    # M L² q̈ = -M g L cos q (Lagrange for a point mass on a massless rod).
    r = simulate(open_loop(vertical_pendulum(), [0.3]), t_final=2.0, solver="rk45",
                 rtol=1e-10, atol=1e-12)
    ref = solve_ivp(lambda t, y: [y[1], -G / L * math.cos(y[0])], (0, 2), [0.3, 0.0],
                    rtol=1e-12, atol=1e-12, method="DOP853")
    assert abs(r["arm.q"][-1, 0] - ref.y[0, -1]) < 1e-8
    # tip in the base frame: (L cos q, L sin q, 0)
    q = r["arm.q"][:, 0]
    assert np.allclose(r["arm.tip"], np.column_stack([L * np.cos(q), L * np.sin(q), 0 * q]),
                       atol=1e-12)


def test_hat_arm_holds_its_payload_with_the_gravity_torques():
    # τ = g(q0) (the arm's own gravity load) and a still sea: the arm stays put, and the
    # wrist sensor reads the payload's weight -m g = -226.7 × 9.81 N.
    arm = hat_arm(method="symbolic")
    r = simulate(open_loop(arm, HAT_HOME, tau=arm.gravity_load(HAT_HOME)), t_final=5.0,
                 solver="rk45", rtol=1e-9, atol=1e-12)
    assert np.max(np.abs(r["arm.q"] - HAT_HOME)) < 1e-9
    assert np.allclose(r["arm.load_force"][-1], [0, 0, -226.7 * 9.81], atol=1e-8)
    assert np.allclose(r["arm.tip"][0], [1.88, 0.0, 1.20], atol=2e-3)   # HAT_MODEL.md home


def test_free_swing_conserves_energy():
    # No torque, still base: kinetic + potential energy is constant.
    arm = hat_arm(method="symbolic")
    q0 = HAT_HOME + np.array([0.3, 0.2, -0.4])
    d = open_loop(arm, q0)
    r = simulate(d, t_final=2.0, solver="dop853", rtol=1e-11, atol=1e-12)

    def energy(q, qd):
        kinetic = 0.5 * qd @ arm.mass_matrix(q) @ qd
        # potential: g(q) = dV/dq, so V(q) - V(q0) is the line integral of g along the
        # straight path from q0 (path-independent since g is a gradient)
        dq = q - q0
        potential, _ = quad(lambda s: arm.gravity_load(q0 + s * dq) @ dq, 0.0, 1.0,
                            epsabs=1e-10, epsrel=1e-12)
        return kinetic + potential
    e = [energy(r["arm.q"][i], r["arm.qd"][i]) for i in range(0, len(r.t), max(1, len(r.t) // 10))]
    # relative to the energy exchanged in the swing (about 1e3 J), to the solver's tolerance
    assert max(abs(v - e[0]) for v in e) < 1e-6


def pd_controlled(extra_from_load_force=False):
    """tau = -K q - D qd (+ the load force's z component fed back, optionally)."""
    d = wired(vertical_pendulum(), [0.2])
    d.add("kp", blocks.Gain(-100.0))
    d.add("kd", blocks.Gain(-20.0))
    d.add("sum", blocks.Sum("+++" if extra_from_load_force else "++"))
    d.connect("arm.q", "kp")
    d.connect("arm.qd", "kd")
    d.connect("kp", "sum.in1")
    d.connect("kd", "sum.in2")
    if extra_from_load_force:
        d.add("fz", blocks.SFunction(output=lambda t, u, x, _: u[0][2:3], outports={"out": 1}))
        d.connect("arm.load_force", "fz")
        d.connect("fz", "sum.in3")
    d.connect("sum", "arm.tau")
    return d


def test_state_outputs_close_a_loop_without_an_algebraic_loop():
    # q and qd have no feedthrough: a PD loop on them is no algebraic loop ...
    pd_controlled().compile()
    # ... but feeding the load force (which depends on tau) back into tau is one.
    with pytest.raises(AlgebraicLoopError) as err:
        pd_controlled(extra_from_load_force=True).compile()
    assert sorted(err.value.loops[0]) == ["arm", "fz", "sum"]


def test_joint_stop_is_reached_at_the_energy_time_and_held():
    # Falling from q = 0 onto a stop at -π/4: (M L²/2) q̇² = -M g L sin q, so the stop is
    # reached at t* = ∫_{-π/4}^{0} dq / sqrt(-2 g sin q / L); then the joint rests there.
    t_star, _ = quad(lambda q: 1 / math.sqrt(-2 * G / L * math.sin(q)), -math.pi / 4, 0)
    arm = vertical_pendulum()
    stopped = ManipulatorDynamics(arm=arm, q0=[0.0], q_min=[-math.pi / 4])
    d = wired(arm, [0.0], tau=[0.0], dynamics=stopped)
    r = simulate(d, t_final=2.0, solver="rk45", rtol=1e-10, atol=1e-12)
    assert len(r.stats["event_times"]) == 1
    assert abs(r.stats["event_times"][0] - t_star) < 1e-6
    after = r.t > t_star + 1e-3
    assert np.all(np.abs(r["arm.q"][after, 0] + math.pi / 4) < 1e-12)
    assert np.all(r["arm.qd"][after, 0] == 0.0)


def test_initial_pose_from_a_tip_position():
    # HAT_MODEL.md: the tip at (1.88, 0, 1.20) m is the home pose (0°, 61.64°, -83.97°).
    blk = ManipulatorDynamics(arm=hat_arm(), tip0=[1.88, 0.0, 1.20], q_guess=HAT_HOME)
    assert np.allclose(np.degrees(blk._q0), [0.0, 61.64, -83.97], atol=0.01)


def test_bad_parameters_name_block_and_parameter():
    with pytest.raises(ParameterError) as err:
        ManipulatorDynamics(arm=vertical_pendulum(), q0=[0.0, 1.0])
    assert "ManipulatorDynamics: parameter 'q0' must have 1 entries (one per joint), got 2" \
        in str(err.value)
    with pytest.raises(ParameterError) as err:
        ManipulatorDynamics(arm="not an arm", q0=[0.0])
    assert "ManipulatorDynamics: parameter 'arm' expected a SerialArm, got str" in str(err.value)


@pytest.mark.parametrize("joint, q_unit, qd_unit", [("revolute", "rad", "rad/s"),
                                                    ("prismatic", "m", "m/s")])
def test_joint_ports_carry_the_joints_si_unit(joint, q_unit, qd_unit):
    """q of a revolute joint is an angle (rad), of a prismatic one a length (m); the axes
    of `blocksim plot` show these units."""
    arm = SerialArm([Link(a=L, alpha=0.0, d=0.0, mass=1.0, joint=joint)], gravity=(0, 0, -G))
    units = {p.name: p.unit for p in ManipulatorDynamics(arm=arm, q0=[0.1]).output_ports}
    assert (units["q"], units["qd"]) == (q_unit, qd_unit)
