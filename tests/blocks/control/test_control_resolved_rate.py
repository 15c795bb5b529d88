"""The ResolvedRate block and its damped least-squares law, on the HAT arm."""
import math

import numpy as np
import pytest

import blocks
from blocksim import Diagram, ParameterError, simulate
from blocks.control import ResolvedRate, damped_solve, inverse_kinematics
from blocks.robotics import hat_arm
from blocks.robotics.presets import HAT_HOME

ARM = hat_arm()
CENTRE, RADIUS, OMEGA = np.array([1.88, 0.0, 1.20]), 0.05, math.pi / 2   # 4-s period


def circle(t):
    """Commanded tip: a 5-cm circle in the y-z plane about the HAT home tip."""
    t = np.asarray(t)[:, None]
    return CENTRE + RADIUS * np.hstack([0 * t, np.cos(OMEGA * t), np.sin(OMEGA * t)])


def circle_diagram(kp):
    """ẋ_cmd = the circle's velocity + kp·(x_circle − tip) (kp = 0: open loop)."""
    d = Diagram("circle")
    d.add("ref", blocks.Sine(amplitude=[0, RADIUS, RADIUS], frequency=OMEGA,
                             phase=[0, math.pi / 2, 0], bias=CENTRE))
    d.add("ff", blocks.Sine(amplitude=[0, RADIUS * OMEGA, RADIUS * OMEGA], frequency=OMEGA,
                            phase=[0, math.pi, math.pi / 2]))
    d.add("err", blocks.Sum("+-"))
    d.add("kp", blocks.Gain(kp))
    d.add("cmd", blocks.Sum("++"))
    d.add("rr", ResolvedRate(arm=ARM, tip0=CENTRE + [0, RADIUS, 0], q_guess=HAT_HOME))
    d.connect("ref", "err.in1")
    d.connect("rr.tip", "err.in2")
    d.connect("err", "kp")
    d.connect("ff", "cmd.in1")
    d.connect("kp", "cmd.in2")
    d.connect("cmd", "rr.velocity")
    return d


@pytest.mark.parametrize("kp", [0.0, 10.0])
def test_follows_a_5_cm_circle(kp):
    # Two laps; the expected tip is the commanded circle itself (analytic).
    r = simulate(circle_diagram(kp).compile(), t_final=8.0, solver="rk4", dt=0.01)
    err = np.linalg.norm(r["rr.tip"] - circle(r.t), axis=1)
    assert err.max() < 1e-3
    # the tip output is fkine of the q output
    for k in range(0, r.t.size, 100):
        np.testing.assert_allclose(r["rr.tip"][k], ARM.fkine(r["rr.q"][k])[:3, 3], atol=1e-14)
    # every joint moved (yaw for y, shoulder and elbow for z)
    assert np.all(np.ptp(r["rr.q"], axis=0) > 0.01)


def test_damped_solve_is_the_inverse_away_from_singularities():
    # All σ >= ε: exactly J⁻¹ (3×3) or the minimum-norm pseudo-inverse (3×4).
    J = ARM.jacobian(HAT_HOME)[:3]           # σ_min ≈ 0.7 m
    v = np.array([0.1, -0.2, 0.05])
    np.testing.assert_allclose(damped_solve(J, v, 0.05, 0.05), np.linalg.solve(J, v), rtol=1e-12)
    J4 = np.hstack([J, [[0.3], [0.1], [-0.2]]])
    np.testing.assert_allclose(damped_solve(J4, v, 0.05, 0.05), np.linalg.pinv(J4) @ v,
                               rtol=1e-12)


def test_damped_solve_law_on_a_diagonal_jacobian():
    # J = diag(2, 1, 0.01), ε = 0.05, λ: gains 1/2, 1 and σ/(σ² + λ²(1 − σ²/ε²))
    # by hand: λ = ε gives σ/ε² = 4; λ = 0.02 gives 0.01/(1e-4 + 4e-4·0.96) = 20.66.
    J, v = np.diag([2.0, 1.0, 0.01]), np.array([1.0, 1.0, 1.0])
    np.testing.assert_allclose(damped_solve(J, v, 0.05, 0.05), [0.5, 1.0, 4.0], rtol=1e-12)
    np.testing.assert_allclose(damped_solve(J, v, 0.05, 0.02),
                               [0.5, 1.0, 0.01 / (1e-4 + 4e-4 * 0.96)], rtol=1e-12)
    # exactly singular: the singular direction is not moved at all
    np.testing.assert_allclose(damped_solve(np.diag([2.0, 1.0, 0.0]), v, 0.05, 0.05),
                               [0.5, 1.0, 0.0], atol=1e-15)


def test_stretching_the_arm_stays_finite_and_bounded():
    # Push the tip outward along the arm at 0.2 m/s for 10 s (2 m, far beyond
    # the 2.4 m reach): the elbow straightens towards q3 = 0 but, damped, never
    # reaches or crosses it; joint rates stay within |ẋ|/ε = 0.2/0.05 = 4 rad/s
    # (the law's bound for λ = ε) and the tip within the reach.
    tip0 = ARM.fkine(HAT_HOME)[:3, 3]
    shoulder = np.array([0.2, 0.0, 0.6])
    direction = (tip0 - shoulder) / np.linalg.norm(tip0 - shoulder)
    d = Diagram("stretch")
    d.add("v", blocks.Constant(0.2 * direction))
    d.add("rr", ResolvedRate(arm=ARM, q0=HAT_HOME))
    d.connect("v", "rr.velocity")
    r = simulate(d.compile(), t_final=10.0, solver="rk4", dt=1e-3)
    q = r["rr.q"]
    assert np.all(np.isfinite(q))
    assert np.all(q[:, 2] < 0.0) and q[-1, 2] > -0.05     # straightened, elbow still up
    rates = np.linalg.norm(np.diff(q, axis=0), axis=1) / np.diff(r.t)
    assert rates.max() <= 0.2 / 0.05 * (1 + 1e-6)
    reach = np.linalg.norm(r["rr.tip"] - shoulder, axis=1)
    assert reach.max() <= 2.4 + 1e-12 and reach[-1] > 2.4 - 1e-3


def test_initial_angles_from_tip0():
    # tip0 is solved by inverse_kinematics from q_guess; HAT_MODEL.md home.
    block = ResolvedRate(arm=ARM, tip0=[1.88, 0.0, 1.20], q_guess=[0.0, 1.0, -1.0])
    q0 = block.continuous_state.initial
    np.testing.assert_allclose(np.degrees(q0), [0.0, 61.64, -83.97], atol=0.01)
    np.testing.assert_allclose(q0, inverse_kinematics(ARM, [1.88, 0, 1.2], [0.0, 1.0, -1.0]))
    np.testing.assert_array_equal(ResolvedRate(arm=ARM, q0=HAT_HOME).continuous_state.initial,
                                  HAT_HOME)


@pytest.mark.parametrize("kwargs, message", [
    (dict(), r"ResolvedRate: parameter 'q0' or 'tip0' is required"),
    (dict(q0=HAT_HOME, tip0=[1.88, 0, 1.2]), r"ResolvedRate: parameter 'tip0' must be empty when "
                                             r"q0 is given \(give q0 or tip0, not both\)"),
    (dict(q0=[0.0, 1.0]), r"ResolvedRate: parameter 'q0' must have 3 values \(the arm's joints\), "
                          r"got 2"),
    (dict(tip0=[1.88, 0.0]), r"ResolvedRate: parameter 'tip0' must have 3 values"),
    (dict(tip0=[1.88, 0, 1.2]), r"ResolvedRate: parameter 'q_guess' must have 3 values \(the "
                                r"arm's joints\) to solve tip0, got 0"),
    (dict(tip0=[4.0, 0, 1.2], q_guess=HAT_HOME), r"ResolvedRate: parameter 'tip0' has no joint "
                                                 r"solution: inverse_kinematics: tip \(4, 0, 1.2\) "
                                                 r"m is out of reach"),
    (dict(q0=HAT_HOME, threshold=0.0), r"ResolvedRate: parameter 'threshold' must be > 0"),
])
def test_bad_parameters(kwargs, message):
    with pytest.raises(ParameterError, match=message):
        ResolvedRate(arm=ARM, **kwargs)
