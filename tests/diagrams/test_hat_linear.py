"""The flagship's linear model at rest (docs/validation/hat_linear.md; the figures come
from examples/linearize_hat.py, whose functions these tests reuse).

Expected values: the nonlinear diagram's own response to a small step (an independent
path: simulation, not Jacobians); the closed-port hydraulic frequencies
√(β(A1²/V1 + A2²/V2)·r²/J) from the cylinder, linkage and arm parameters (HAT_MODEL.md:
17, 34, 53 rad/s with the other joints locked); the ideal-servo accommodation pole
−K_a·α·K_h/(1 + K_a·α·B_h) from the admittance law and the human's impedance.
"""

import os
import sys

import numpy as np
import pytest

HERE = os.path.dirname(__file__)
sys.path.insert(0, os.path.join(HERE, "..", "..", "examples"))
import linearize_hat as hat  # noqa: E402


def test_small_signal_step_equals_the_nonlinear_response():
    # a 1e-4 rad step of joint 2's desired angle: every joint's response over 3 s, linear
    # against nonlinear, within 2 % of the peak (the bound; measured ~0.1 %)
    t = np.linspace(0.0, 3.0, 151)
    nonlinear, linear = hat.small_signal(1, t)
    peak = np.max(np.abs(linear))
    assert peak > 5e-5                         # the step moved joint 2 (by ~1.1e-4 rad)
    assert np.max(np.abs(nonlinear - linear)) < 0.02 * peak


def test_closed_port_hydraulic_modes():
    # valves shut (loops cut at the currents), bleeds off: the three oil-column modes.
    # Locked joints reproduce HAT_MODEL.md's 17, 34, 53 rad/s; with the joints coupled
    # through the mass matrix (eigenvalues of M⁻¹K_oil) the linear model's |λ| agree to
    # 1 % (what the formula leaves out: gravity's and the hand's stiffness, ~0.5 % of
    # K_oil, and friction)
    linear, locked, coupled = hat.closed_port_modes()
    np.testing.assert_allclose(locked, [17.0, 34.0, 53.0], atol=0.5)
    assert linear.size == 3
    np.testing.assert_allclose(linear, coupled, rtol=0.01)


def test_accommodation_loop_over_the_human_stiffness():
    # K_h = 100 N/m: the loop (0.29 rad/s) is 100 times slower than the joint servos
    # (~30 rad/s), so its three poles (X, Y, Z) sit within 1 % of the ideal-servo pole;
    # K_h = 2000 N/m: still stable (HAT_MODEL.md: stable for K_h from 100 to 2000 N/m)
    soft, stiff = hat.accommodation_poles([100.0, 2000.0])
    np.testing.assert_allclose(hat.accommodation_modes(soft, 100.0),
                               hat.ideal_accommodation_pole(100.0), rtol=0.01)
    assert soft.real.max() < 0 and stiff.real.max() < 0


@pytest.mark.filterwarnings("ignore:overflow encountered:RuntimeWarning")   # python-control's
def test_joint_loops_have_margins():
    # each joint loop, cut at its valve current with the others closed: a gain margin
    # above 2 (6 dB) and a phase margin above 30°, the usual design minima, and a
    # closed-loop bandwidth between the accommodation loop (1.4 rad/s) and the oil
    # columns (17 rad/s and up); python-control's stability_margins (its own polynomial
    # method) gives the same margins
    control = pytest.importorskip("control")
    model = hat.rest_model()
    for L, (gm, pm, w_gm, w_pm), bw, _ in hat.joint_loops(model):
        assert gm > 2 and pm > 30
        assert 5 < bw < 60
        ref = control.stability_margins(L.to_control())
        np.testing.assert_allclose([gm, pm], ref[:2], rtol=1e-6)
