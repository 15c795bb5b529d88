"""The accelerated mode (issue 17) on blocks with work state and generated kernels: a
TransportDelay, a Derivative, a resettable Integrator and an Fcn in one diagram, on rk4.
The expected values are the normal mode's (the reference), to 1e-10 relative as the
issue asks for fixed steps, with no block called back (no fallback warning); and the
physics, to the accuracy of the blocks' own approximations."""

import math

import numpy as np
import pytest

import blocks
from blocksim import BlocksimWarning, Diagram
from mode_check import assert_same, both

DELAY, W_SRC, W_TRIGGER = 0.2, 3.0, 5.0


def delayed_rate_diagram():
    """sin(3t) → delay 0.2 s → d/dt → Fcn → ∫, the integral reset when sin(5t) rises
    through 0 (t = 2πk/5)."""
    d = Diagram("library_b")
    d.add("src", blocks.Sine(frequency=W_SRC))
    d.add("delay", blocks.TransportDelay(delay=DELAY, initial_output=0.0))
    d.add("rate", blocks.Derivative())
    d.add("f", blocks.Fcn(expression="k * u * u + (0.1 if u > 0 else -0.1) + 0 * t",
                          parameters={"k": 0.5}))
    d.add("trigger", blocks.Sine(frequency=W_TRIGGER))
    d.add("sum", blocks.Integrator(reset="rising"))
    d.connect("src", "delay")
    d.connect("delay", "rate")
    d.connect("rate", "f")
    d.connect("f", "sum.in")
    d.connect("trigger", "sum.reset")
    return d


@pytest.mark.slow   # ~12 s of compiling cold; the fast tier: the kernels one by one
def test_delay_derivative_reset_integrator_and_fcn_compiled_equal_normal(recwarn):
    normal, accelerated = both(delayed_rate_diagram(), t_final=1.5, solver="rk4", dt=1e-3)
    assert not [w for w in recwarn if issubclass(w.category, BlocksimWarning)]
    assert accelerated.stats["mode"] == "accelerated"
    assert_same(normal, accelerated)
    assert accelerated.stats["event_times"] == normal.stats["event_times"]

    # the physics: the delayed sine (linear interpolation between 1 ms points: error
    # ≤ dt²·ω²/8 ≈ 1e-6), its derivative 3·cos(3(t − 0.2)) (a backward difference:
    # error ≈ dt·ω²/2 ≈ 5e-3), and the reset at the trigger's rising zero 2π/5
    t = accelerated.t
    late = t > DELAY + 0.01
    np.testing.assert_allclose(accelerated["delay.out"][late],
                               np.sin(W_SRC * (t[late] - DELAY)), atol=2e-6)
    np.testing.assert_allclose(accelerated["rate.out"][late],
                               W_SRC * np.cos(W_SRC * (t[late] - DELAY)), atol=1e-2)
    resets = [2 * math.pi / W_TRIGGER]
    for t_reset in resets:
        assert any(abs(e - t_reset) < 1e-9 for e in accelerated.stats["event_times"]), t_reset


@pytest.mark.slow
@pytest.mark.parametrize("method", ["numeric", "symbolic"])
def test_inverse_kinematics_compiled_equals_normal(method, recwarn):
    """A tip moving around the HAT home point, its joint angles by InverseKinematics
    (warm-started: kernels of the arm's kinematics), integrated: the same Result in both
    modes, no callback; the angles put the tool at the tip (fkine)."""
    from blocks.control import InverseKinematics
    from blocks.robotics import hat_arm
    from blocks.robotics.presets import HAT_HOME
    arm = hat_arm(method=method)
    d = Diagram("ik")
    d.add("tip", blocks.Sine(amplitude=[0.1, 0.2, 0.1], frequency=1.0, bias=[1.88, 0.0, 1.2]))
    d.add("ik", InverseKinematics(arm=arm, q_guess=HAT_HOME))
    d.add("i", blocks.Integrator(x0=[0.0, 0.0, 0.0]))
    d.connect("tip", "ik")
    d.connect("ik", "i")
    options = dict(t_final=0.5, solver="rk4", dt=1e-2)
    normal, accelerated = both(d, **options)
    assert not [w for w in recwarn if issubclass(w.category, BlocksimWarning)]
    for name in normal.names:
        np.testing.assert_allclose(accelerated[name], normal[name], rtol=1e-10, atol=1e-300,
                                   err_msg=name)
    for q, tip in zip(accelerated["ik.q"], accelerated["tip.out"]):
        np.testing.assert_allclose(arm.fkine(q)[:3, 3], tip, atol=1e-9)
