"""The Accommodation block: the admittance law of a strength amplifier, and its equilibrium."""
import numpy as np
import pytest

import blocks
from blocksim import Array, Block, Diagram, Number, Param, ParameterError, simulate
from blocksim.testing import BlockHarness
from blocks.control import Accommodation
from blocks.human import HumanOperator

G = 9.81
HAND = np.array([1.88, 0.0, 1.2445])


def velocity(acc, human_force, load_force):
    """The commanded velocity as the engine computes it from the two forces."""
    return BlockHarness(acc, (human_force, load_force)).output("velocity")


class PointMass(Block):
    """Test plant: a mass m under gravity moved by a velocity-tracking actuator,
    m·a = K_v·(v_cmd − v) + K_i·∫(v_cmd − v) dt − m·g·ẑ + F_h. States x, v, ∫e."""

    mass = Param(Number(min=0, min_exclusive=True), 1.0, "mass", unit="kg")
    kv = Param(Number(min=0), 1e4, "velocity-loop gain", unit="N·s/m")
    ki = Param(Number(min=0), 0.0, "integral gain", unit="N/m")
    x0 = Param(Array(shape=(3,)), [0.0, 0.0, 0.0], "initial position", unit="m")

    def setup(self):
        self.add_input("v_cmd", shape=(3,))
        self.add_input("force", shape=(3,))
        self.add_continuous_state(np.r_[self.x0, np.zeros(6)], shape=(9,))
        self.add_output("x", shape=(3,), feedthrough=False, calc=lambda t, u, x, d: x[:3])
        self.add_output("v", shape=(3,), feedthrough=False, calc=lambda t, u, x, d: x[3:6])

    def derivatives(self, t, u, x, d):
        v_cmd, f_h = u
        v, z = x[3:6], x[6:]
        e = v_cmd - v
        a = (self.kv * e + self.ki * z + f_h) / self.mass - np.array([0.0, 0.0, G])
        return np.concatenate([v, a, e])


def held_mass(mass, kv, ki, admittance=3e-5, alpha=100.0):
    """The mass held by Accommodation and a human spring, hand fixed at HAND."""
    d = Diagram("amplifier")
    d.add("hand", blocks.Constant(HAND))
    d.add("load", blocks.Constant([0.0, 0.0, -mass * G]))     # wrist sensor at rest
    d.add("human", HumanOperator(stiffness=500.0, damping=15.0))
    d.add("acc", Accommodation(amplification=alpha, admittance=admittance))
    d.add("mass", PointMass(mass=mass, kv=kv, ki=ki, x0=HAND))
    d.connect("hand", "human.hand")
    d.connect("mass.x", "human.tip")
    d.connect("mass.v", "human.tip_velocity")
    d.connect("human.force", "acc.human_force")
    d.connect("load", "acc.load_force")
    d.connect("acc.velocity", "mass.v_cmd")
    d.connect("human.force", "mass.force")
    return simulate(d.compile(), t_final=20.0, solver="rk45", rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize("mass", [226.7, 50.0])
def test_human_carries_mg_over_alpha(mass):
    # With integral action in the velocity loop (as the joint PIDs give the
    # arm) the mass stops only where v_cmd = 0, i.e. α·F_h = −F_load = m·g·ẑ:
    # F_h = m·g/α (HAT_MODEL.md: 22.24 N for the 226.7 kg payload), and the tip
    # hangs F_h/K_h below the hand. Starts at the hand (F_h = 0).
    r = held_mass(mass, kv=1e4, ki=1e5)
    f = r["human.force"][-1]
    assert f[2] == pytest.approx(mass * G / 100.0, rel=1e-3)
    assert abs(f[0]) < 1e-9 and abs(f[1]) < 1e-9
    assert r["mass.x"][-1, 2] == pytest.approx(HAND[2] - mass * G / 100.0 / 500.0, abs=1e-5)
    assert abs(r["human.force"][0, 2]) < 1e-12     # it did have to settle


def test_proportional_velocity_loop_equilibrium():
    # Without integral action the actuator holds m·g − F_h with a velocity
    # error: at rest K_v·v_cmd = m·g − F_h and v_cmd = K_a·(α·F_h − m·g), so
    # (hand-derived) F_h = m·g·(1 + K_a·K_v)/(1 + α·K_a·K_v).
    m, kv, ka, alpha = 226.7, 1e4, 3e-5, 100.0
    r = held_mass(m, kv=kv, ki=0.0, admittance=ka, alpha=alpha)
    expected = m * G * (1 + ka * kv) / (1 + alpha * ka * kv)
    assert r["human.force"][-1, 2] == pytest.approx(expected, rel=1e-6)


def test_admittance_law_by_hand():
    # ẋ_cmd = K_a·(α·F_h + F_load): 3e-5·(100·(1, −2, 22.24) + (0, 0, −2224)).
    acc = Accommodation(100.0, 3e-5)
    v = velocity(acc, np.array([1.0, -2.0, 22.24]), np.array([0.0, 0.0, -2224.0]))
    np.testing.assert_allclose(v, [3e-3, -6e-3, 0.0], atol=1e-15)
    K = np.array([[1e-5, 0, 0], [0, 2e-5, 1e-6], [0, 1e-6, 3e-5]])
    acc = Accommodation(50.0, K)
    fh, fl = np.array([1.0, 2.0, 3.0]), np.array([4.0, 5.0, -6.0])
    np.testing.assert_allclose(velocity(acc, fh, fl), K @ (50 * fh + fl),
                               rtol=1e-12)


def test_deadband_on_the_net_force_norm():
    # Net f = α·F_h + F_load; below δ nothing moves, above it the norm shrinks
    # by δ and the direction is kept: f·(1 − δ/|f|).
    acc = Accommodation(100.0, 1e-4, deadband=5.0)
    load = np.array([0.0, 0.0, -2224.0])
    small = np.array([0.03, 0.0, 22.24 + 0.04])          # net (3, 0, 4): |f| = 5
    np.testing.assert_array_equal(velocity(acc, small, load), np.zeros(3))
    big = np.array([0.06, 0.0, 22.24 + 0.08])            # net (6, 0, 8): |f| = 10
    np.testing.assert_allclose(velocity(acc, big, load),
                               1e-4 * np.array([3.0, 0.0, 4.0]), rtol=1e-9)


def test_velocity_limit_on_the_norm():
    # |ẋ_cmd| is capped at 0.1 m/s along the unlimited command's direction.
    acc = Accommodation(100.0, 1e-3, velocity_limit=0.1)
    v = velocity(acc, np.array([3.0, 0.0, 4.0]), np.zeros(3))  # 0.5 m/s unlimited
    np.testing.assert_allclose(v, [0.06, 0.0, 0.08], rtol=1e-12)
    slow = velocity(acc, np.array([0.3, 0.0, 0.4]), np.zeros(3))  # 0.05 m/s
    np.testing.assert_allclose(slow, [0.03, 0.0, 0.04], rtol=1e-12)


@pytest.mark.parametrize("kwargs, message", [
    (dict(amplification=0.0), r"Accommodation: parameter 'amplification' must be > 0, got 0.0"),
    (dict(admittance=-1e-5), r"Accommodation: parameter 'admittance' must be >= 0, got -1e-05"),
    (dict(admittance=np.ones((3, 2))), r"Accommodation: parameter 'admittance' must be a scalar "
                                       r"or a 3x3 matrix, got shape \(3, 2\)"),
    (dict(velocity_limit=0.0), r"Accommodation: parameter 'velocity_limit' must be > 0, got 0.0"),
    (dict(deadband=-1.0), r"Accommodation: parameter 'deadband' must be >= 0, got -1.0"),
])
def test_bad_parameters(kwargs, message):
    with pytest.raises(ParameterError, match=message):
        Accommodation(**kwargs)
