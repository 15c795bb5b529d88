"""The HumanOperator block: the hand-arm impedance law."""
import numpy as np
import pytest

import blocks
from blocksim import Diagram, ParameterError, simulate
from blocksim.testing import BlockHarness
from blocks.human import HumanOperator

HAND, HAND_V = np.array([1.88, 0.0, 1.2445]), np.array([0.01, -0.02, 0.03])
TIP, TIP_V = np.array([1.87, 0.01, 1.2]), np.array([0.0, 0.05, -0.1])


def test_scalar_gains():
    # F = K_h·(x_hand − x_tip) + B_h·(ẋ_hand − ẋ_tip) (HAT_MODEL.md), by hand:
    # 500·(0.01, −0.01, 0.0445) + 15·(0.01, −0.07, 0.13).
    h = HumanOperator(stiffness=500.0, damping=15.0, hand_velocity_input=True)
    assert h.input_names() == ["hand", "hand_velocity", "tip", "tip_velocity"]
    f = BlockHarness(h, (HAND, HAND_V, TIP, TIP_V)).output("force")
    np.testing.assert_allclose(f, [5.0 + 0.15, -5.0 - 1.05, 22.25 + 1.95], rtol=1e-12)


def test_still_hand_without_the_velocity_port():
    # No hand_velocity port: the same force as with a zero hand velocity.
    still = HumanOperator(500.0, 15.0)
    moving = HumanOperator(500.0, 15.0, hand_velocity_input=True)
    assert still.input_names() == ["hand", "tip", "tip_velocity"]
    zero_hand_velocity = (HAND, np.zeros(3), TIP, TIP_V)
    np.testing.assert_allclose(BlockHarness(still, (HAND, TIP, TIP_V)).output("force"),
                               BlockHarness(moving, zero_hand_velocity).output("force"),
                               rtol=1e-15)


def test_matrix_gains():
    # 3×3 gains act as K @ e; a diagonal matrix equals per-axis scalars.
    K = np.array([[400.0, 50.0, 0.0], [50.0, 600.0, 0.0], [0.0, 0.0, 800.0]])
    B = np.diag([10.0, 20.0, 30.0])
    h = HumanOperator(K, B)
    f = BlockHarness(h, (HAND, TIP, TIP_V)).output("force")
    np.testing.assert_allclose(f, K @ (HAND - TIP) - B @ TIP_V, rtol=1e-12)
    e, v = HAND - TIP, -TIP_V
    np.testing.assert_allclose(f[2], 800.0 * e[2] + 30.0 * v[2], rtol=1e-12)


def test_in_a_diagram_feedthrough_from_every_input():
    d = Diagram("human")
    d.add("hand", blocks.Constant(HAND))
    d.add("tip", blocks.Constant(TIP))
    d.add("v", blocks.Constant(TIP_V))
    d.add("h", HumanOperator())
    d.connect("hand", "h.hand")
    d.connect("tip", "h.tip")
    d.connect("v", "h.tip_velocity")
    r = simulate(d.compile(), t_final=0.1, solver="rk4", dt=0.05)
    # defaults K_h = 500 N/m, B_h = 15 N·s/m (HAT_MODEL.md design point)
    np.testing.assert_allclose(r["h.force"][-1], 500.0 * (HAND - TIP) - 15.0 * TIP_V,
                               rtol=1e-12)
    assert all(p.feedthrough is True for p in HumanOperator().output_ports)


@pytest.mark.parametrize("kwargs, message", [
    (dict(stiffness=-1.0), r"HumanOperator: parameter 'stiffness' must be >= 0, got -1.0"),
    (dict(damping=[1.0, 2.0, 3.0]), r"HumanOperator: parameter 'damping' expected an array of "
                                    r"0 or 2 dimensions, got shape \(3,\)"),
    (dict(stiffness=np.eye(2)), r"HumanOperator: parameter 'stiffness' must be a scalar or a "
                                r"3x3 matrix, got shape \(2, 2\)"),
    (dict(stiffness=-np.eye(3)), r"HumanOperator: parameter 'stiffness' must have a positive "
                                 r"semi-definite symmetric part \(a passive gain\), got smallest "
                                 r"eigenvalue -1"),
    (dict(hand_velocity_input="yes"), r"HumanOperator: parameter 'hand_velocity_input' expected "
                                      r"true or false, got 'yes'"),
])
def test_bad_parameters(kwargs, message):
    with pytest.raises(ParameterError, match=message):
        HumanOperator(**kwargs)
