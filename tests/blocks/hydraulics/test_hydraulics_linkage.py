"""CylinderLinkage ("theta to L"): geometry, torque arm, power conservation, range errors."""

import math

import numpy as np
import pytest

import blocks
from blocks.hydraulics import CylinderLinkage
from blocksim import Diagram, ParameterError, simulate
from blocksim.testing import BlockHarness

# HAT joint 2 (HAT_MODEL.md): a = 0.20 m, b = 0.60 m, φ0 = 28.36°, retracted 0.455 m,
# stroke 0.32 m, home θ = 61.64° (φ = 90°)
PHI0 = math.radians(28.36)
HOME = math.radians(61.64)


def joint2(**changes):
    params = dict(pin_radius_a=0.2, pin_radius_b=0.6, phi_offset=PHI0, retracted_length=0.455,
                  stroke=0.32, theta_min=math.radians(10), theta_max=math.radians(115))
    params.update(changes)
    return CylinderLinkage(**params)


def pin_distance(theta):
    # independent geometry: pin A at (a, 0), pin B at b·(cos φ, sin φ), φ = θ + φ0
    phi = theta + PHI0
    return math.hypot(0.6 * math.cos(phi) - 0.2, 0.6 * math.sin(phi))


def test_length_against_geometry_and_hat_home_values():
    link = joint2()
    h = BlockHarness(link, {"theta": 0.0, "theta_dot": 0.7, "force": 0.0})
    for theta in np.linspace(math.radians(10), math.radians(115), 12):
        out = h.outputs(u={"theta": theta})
        length, x = out["length"], out["x"]
        assert length == pytest.approx(pin_distance(theta), rel=1e-14)
        assert x == pytest.approx(pin_distance(theta) - 0.455, rel=1e-13)
    # HAT_MODEL.md: φ = 90° at home gives L ≈ 0.632 m, dL/dθ ≈ 0.190 m
    assert link.length(HOME) == pytest.approx(math.sqrt(0.2 ** 2 + 0.6 ** 2), rel=1e-12)
    assert link.length(HOME) == pytest.approx(0.632, abs=1e-3)
    assert link.arm(HOME) == pytest.approx(0.190, abs=1e-3)


def test_torque_arm_against_a_finite_difference_and_power_conservation():
    link = joint2()
    h = 1e-6
    theta_dot, force = -0.4, 2.3e4
    harness = BlockHarness(link, {"theta": 0.0, "theta_dot": theta_dot, "force": force})
    for theta in np.linspace(math.radians(12), math.radians(113), 9):
        fd = (pin_distance(theta + h) - pin_distance(theta - h)) / (2 * h)
        assert link.arm(theta) == pytest.approx(fd, rel=1e-8)
        out = harness.outputs(u={"theta": theta})
        v, torque = out["v"], out["torque"]
        assert v == pytest.approx(fd * theta_dot, rel=1e-8)
        # virtual work: F·L̇ = τ·θ̇
        assert force * v == pytest.approx(torque * theta_dot, rel=1e-14)


def test_linkage_in_a_diagram_gives_the_same_signals():
    d = Diagram("link")
    d.add("th", blocks.Sine(amplitude=0.3, frequency=2.0, bias=HOME))
    d.add("thd", blocks.Sine(amplitude=0.6, frequency=2.0, phase=math.pi / 2))
    d.add("f", blocks.Constant(1e4))
    d.add("link", joint2())
    d.connect("th", "link.theta")
    d.connect("thd", "link.theta_dot")
    d.connect("f", "link.force")
    r = simulate(d, t_final=1.0, solver="rk4", dt=0.01)
    theta = HOME + 0.3 * np.sin(2 * r.t)
    arm = np.array([(pin_distance(t + 1e-6) - pin_distance(t - 1e-6)) / 2e-6 for t in theta])
    assert r["link.torque"] == pytest.approx(1e4 * arm, rel=1e-8)
    assert r["link.v"] == pytest.approx(arm * 0.6 * np.cos(2 * r.t), rel=1e-6, abs=1e-12)


def test_a_toggle_point_inside_the_range_is_refused():
    # φ = θ + φ0 = 180° at θ = 151.64°: inside [10°, 160°]
    with pytest.raises(ParameterError, match=r"^CylinderLinkage: parameter 'theta_max' puts a toggle "
                                             r"point \(sin φ = 0, φ = θ \+ phi_offset = 180°\) at "
                                             r"θ = 2.64662 rad inside \[theta_min, theta_max\] = "
                                             r"\[0.174533, 2.79253\] rad, where dL/dθ = 0 and the "
                                             r"cylinder cannot drive the joint$"):
        joint2(theta_max=math.radians(160), stroke=1.0)
    # and at φ = 0 below the range (θ = −28.36°)
    with pytest.raises(ParameterError, match=r"^CylinderLinkage: parameter 'theta_min' puts a toggle "
                                             r"point \(sin φ = 0, φ = θ \+ phi_offset = 0°\)"):
        joint2(theta_min=math.radians(-40), retracted_length=0.3, stroke=1.0)


def test_an_extension_outside_the_stroke_is_refused():
    # L(115°) = √(0.4 − 0.24·cos 143.36°) = 0.7623 m: extension 0.3073 m > stroke 0.3 m
    expected_x = math.sqrt(0.4 - 0.24 * math.cos(math.radians(115) + PHI0)) - 0.455
    with pytest.raises(ParameterError, match=r"^CylinderLinkage: parameter 'theta_max' = 2.00713 rad "
                                             rf"needs a cylinder extension of {expected_x:.6g} m, "
                                             r"outside \[0, stroke\] = \[0, 0.3\] m$"):
        joint2(stroke=0.3)
    with pytest.raises(ParameterError, match=r"^CylinderLinkage: parameter 'theta_min'"):
        joint2(retracted_length=0.5)
    with pytest.raises(ParameterError, match=r"^CylinderLinkage: parameter 'theta_max' must exceed "
                                             r"theta_min \(1 rad\), got 0.5 rad$"):
        joint2(theta_min=1.0, theta_max=0.5)
