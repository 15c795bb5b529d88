"""Response amplitude operators."""
import math

import numpy as np
import pytest

from blocks.marine import GRAVITY, ParametricRAO, TabulatedRAO


def test_parametric_long_wave_limits():
    # Static gain semantics (rao.py docstring): in long waves heave → G m/m,
    # roll/pitch/yaw → G·k (rad per metre of wave amplitude, k = ω²/g).
    w = np.array([1e-3])
    for dof in ("heave", "surge", "sway"):
        h = ParametricRAO(dof, 1.0, 0.3, gain=0.7, length=120, beam=18)
        assert abs(h.response(w, w, 3 * np.pi / 4)[0]) == pytest.approx(0.7, rel=1e-5)
    for dof in ("roll", "pitch", "yaw"):
        h = ParametricRAO(dof, 1.0, 0.3, gain=0.7, length=120, beam=18)
        assert abs(h.response(w, w, 3 * np.pi / 4)[0]) == pytest.approx(
            0.7 * w[0] ** 2 / GRAVITY, rel=1e-5)


def test_parametric_long_wave_phase_follows_the_surface():
    # A raft following η = a·cos(ωt − k·x·cos β − k·y·sin β): pitch (bow down
    # positive) = −∂η/∂x, roll (port up) = +∂η/∂y; signs from the frame of
    # signals.py. Complex amplitudes relative to η at the origin.
    w = np.array([1e-2]); k = w[0] ** 2 / GRAVITY; beta = 2.0
    pitch = ParametricRAO("pitch", gain=1.0).response(w, w, beta)[0]
    roll = ParametricRAO("roll", gain=1.0).response(w, w, beta)[0]
    assert pitch == pytest.approx(1j * k * np.sign(np.cos(beta)), rel=1e-6)
    assert roll == pytest.approx(-1j * k * np.sign(np.sin(beta)), rel=1e-6)
    # waves from the other side mirror roll, keep pitch
    assert ParametricRAO("roll").response(w, w, 2 * np.pi - beta)[0] == pytest.approx(-roll)
    assert ParametricRAO("pitch").response(w, w, 2 * np.pi - beta)[0] == pytest.approx(pitch)


def test_parametric_resonance_and_conjugate_symmetry():
    # |1/(1 − r² + 2iζr)| = 1/(2ζ) at r = 1; H(−ω_e) = conj H(ω_e) (real system).
    h = ParametricRAO("heave", natural_frequency=1.1, damping=0.25)
    assert abs(h.dynamics(1.1)) == pytest.approx(1 / 0.5)
    assert h.dynamics(-0.7) == pytest.approx(np.conj(h.dynamics(0.7)))


def test_parametric_gain_interpolated_in_heading():
    h = ParametricRAO("heave", gain=[1.0, 3.0], headings=[0.0, math.pi])
    assert h.static_gain(math.pi / 2) == pytest.approx(2.0)
    assert h.static_gain(3 * math.pi / 2) == pytest.approx(2.0)    # mirrored side
    assert h.static_gain(-math.pi / 4) == pytest.approx(1.5)


def test_tabulated_interpolation():
    w = [0.2, 0.6, 1.0]
    amp = [[1.0, 0.5, 0.0], [2.0, 1.0, 0.0]]
    ph = [[0.0, 0.4, 0.8], [0.0, 0.8, 1.6]]
    r = TabulatedRAO(w, amp, ph, headings=[0.0, math.pi])
    # halfway in frequency and heading: amplitude (0.75 + 1.5)/2, phase (0.2 + 0.4)/2
    h = r.response(np.array([0.4]), None, math.pi / 2)[0]
    assert abs(h) == pytest.approx(1.125) and np.angle(h) == pytest.approx(0.3)
    # 1-D table, ends held
    r1 = TabulatedRAO(w, amp[0], ph[0])
    np.testing.assert_allclose(np.abs(r1.response(np.array([0.1, 2.0]), None, 0.0)), [1.0, 0.0])
