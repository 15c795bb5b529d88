"""Physics every rigid-body model must obey, checked on both paths.

Expected values come from mechanics, not from the code: symmetry and positive
definiteness of M, the power identity of the Coriolis vector, conservation of
energy, and the fixed-axis rotation formula of a single rigid body.
"""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from blocks.robotics import Link, Payload, SerialArm, hat_arm, puma560
from blocks.robotics.base_motion import rot_x, rot_z


def arms():
    return [hat_arm("numeric"), puma560("numeric"), hat_arm("symbolic")]


def test_mass_matrix_symmetric_positive_definite(rng):
    for arm in arms():
        for _ in range(20):
            M = arm.mass_matrix(rng.uniform(-math.pi, math.pi, arm.n))
            assert np.abs(M - M.T).max() <= 1e-12 * np.abs(M).max()
            assert np.linalg.eigvalsh(M).min() > 0


def test_coriolis_power_identity(rng):
    # Which identity holds: only the VECTOR C(q, q̇)q̇ is defined uniquely, and for it
    # q̇ᵀ(½Ṁq̇ - C(q, q̇)q̇) = 0 (the velocity terms do no work: dT/dt = q̇ᵀτ with no
    # gravity). The stronger "Ṁ - 2C skew-symmetric" is a property of one particular
    # matrix factorization (Christoffel) and cannot be checked from C q̇ alone.
    h = 1e-6
    for arm in arms():
        for _ in range(10):
            q, qd = rng.normal(0, 1.0, (2, arm.n))
            Mdot = (arm.mass_matrix(q + h * qd) - arm.mass_matrix(q - h * qd)) / (2 * h)
            power = qd @ (0.5 * Mdot @ qd - arm.coriolis(q, qd))
            scale = abs(qd @ arm.coriolis(q, qd)) + np.abs(qd) @ np.abs(Mdot) @ np.abs(qd)
            assert abs(power) <= 1e-7 * scale


def potential_energy(arm, q):
    """V = -Σ m g·p over link COMs and the payload, ship at rest (own forward kinematics)."""
    g_base = arm.mount[:3, :3].T @ arm.gravity
    T, V = np.eye(4), 0.0
    for link, qi in zip(arm.links, q):
        T = T @ link.transform(qi)
        V -= link.mass * g_base @ (T[:3, :3] @ link.com + T[:3, 3])
    return V - arm.payload.mass * g_base @ (T @ arm.tool)[:3, 3]


@pytest.mark.parametrize("method, seconds", [("symbolic", 10.0), ("numeric", 1.0)])
def test_energy_conserved_without_torque(method, seconds):
    # Still base, tau = 0: E = ½ q̇ᵀMq̇ + V is a constant of motion.
    arm = hat_arm(method)
    zero = np.zeros(3)

    def rhs(t, x):
        return np.concatenate([x[3:], arm.forward_dynamics(x[:3], x[3:], zero)])

    def energy(x):
        return 0.5 * x[3:] @ arm.mass_matrix(x[:3]) @ x[3:] + potential_energy(arm, x[:3])

    x0 = np.array([0.2, 1.0, -1.2, 0.5, -0.3, 0.8])
    sol = solve_ivp(rhs, (0, seconds), x0, method="DOP853", rtol=1e-11, atol=1e-11,
                    t_eval=np.linspace(0, seconds, 50))
    assert sol.success
    E = np.array([energy(x) for x in sol.y.T])
    swing = 0.5 * x0[3:] @ arm.mass_matrix(x0[:3]) @ x0[3:] + np.ptp(
        [potential_energy(arm, x[:3]) for x in sol.y.T])  # energy exchanged
    assert np.abs(E - E[0]).max() < 1e-8 * swing  # observed 1e-10; rtol 1e-6 gives 2e-5


@pytest.mark.parametrize("method", ["numeric", "symbolic"])
def test_single_link_is_a_rigid_body_on_a_fixed_axis(method):
    # Zero gravity, still base: I_axis q̈ = τ with I_axis = ẑᵀ(R I Rᵀ)ẑ + m r⊥² (parallel
    # axis theorem about the joint axis z0) and no velocity terms.
    inertia = np.array([[0.3, 0.02, -0.05], [0.02, 0.5, 0.04], [-0.05, 0.04, 0.7]])
    com = np.array([-0.2, 0.15, 0.1])
    mp = 1.7
    tool = np.eye(4)
    tool[:3, 3] = (0.1, -0.05, 0.3)
    link = Link(a=0.8, alpha=0.7, d=0.25, offset=0.3, mass=4.0, com=com, inertia=inertia)
    arm = SerialArm([link], gravity=(0, 0, 0), tool=tool, payload=Payload(mp), method=method)
    for q in (-2.0, 0.4, 1.9):
        T = link.transform(q)
        c = T[:3, :3] @ com + T[:3, 3]
        p = (T @ tool)[:3, 3]
        I_axis = ((T[:3, :3] @ inertia @ T[:3, :3].T)[2, 2] + 4.0 * (c[0]**2 + c[1]**2)
                  + mp * (p[0]**2 + p[1]**2))
        assert arm.forward_dynamics([q], [1.3], [2.5])[0] == pytest.approx(2.5 / I_axis, rel=1e-12)
        assert arm.coriolis([q], [1.3])[0] == pytest.approx(0.0, abs=1e-12)


@pytest.mark.parametrize("method", ["numeric", "symbolic"])
def test_prismatic_joint_is_a_sliding_mass(method):
    # One prismatic joint along the base z, mount tilted: m q̈ = τ + m g·ẑ_base.
    mount = np.eye(4)
    mount[:3, :3] = rot_z(0.4) @ rot_x(0.3)
    arm = SerialArm([Link(a=0.2, alpha=0.5, d=0.1, joint="prismatic", mass=3.0)],
                    mount=mount, payload=1.0, method=method)
    g_along = (mount[:3, :3].T @ np.array([0, 0, -9.81]))[2]
    assert arm.forward_dynamics([0.3], [0.7], [5.0])[0] == pytest.approx(5.0 / 4.0 + g_along, rel=1e-12)
