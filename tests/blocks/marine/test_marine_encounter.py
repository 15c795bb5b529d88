"""Encounter frequency and speed units."""
import numpy as np
import pytest

from blocks.marine import GRAVITY, encounter_frequency, knots


def test_knots():
    # 1 kn = 1852 m per hour (international nautical mile).
    assert knots(1.0) == pytest.approx(0.514444, rel=1e-6)
    assert knots(20) == pytest.approx(20 * 1852 / 3600)
    np.testing.assert_allclose(knots([0, 10]), [0, 10 * 1852 / 3600])


@pytest.mark.parametrize("omega", [0.3, 0.65, 1.5])
def test_encounter_frequency_formula(omega):
    # ω_e = |ω − ω²·U·cos β/g| (HAT_MODEL.md, Fossen 2011 §8.2), U = 20 kn.
    U, g = knots(20), GRAVITY
    k = omega**2 / g
    head = encounter_frequency(omega, U, np.pi)
    beam = encounter_frequency(omega, U, np.pi / 2)
    follow = encounter_frequency(omega, U, 0.0)
    assert head == pytest.approx(omega + k * U)           # meeting the waves
    assert beam == pytest.approx(omega)                   # no Doppler shift
    assert follow == pytest.approx(abs(omega - k * U))    # overtaken by / overtaking
    assert encounter_frequency(omega, U, 0.0, signed=True) == pytest.approx(omega - k * U)


def test_following_seas_stationary_wave():
    # In following seas ω_e = 0 where the wave celerity g/ω equals U.
    U = knots(20)
    assert encounter_frequency(GRAVITY / U, U, 0.0) == pytest.approx(0.0, abs=1e-12)
