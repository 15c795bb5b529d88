"""The destroyer preset against the HAT_MODEL.md ship-motion table."""
import math

import numpy as np
import pytest

from blocks.marine import WaveSpectrum, destroyer, destroyer_motion, knots, significant_amplitude
from blocks.marine.presets import DESTROYER_TARGETS, TARGET_HEADINGS_DEG
from blocks.marine.signals import DOFS

# HAT_MODEL.md, "Sea state 5 and ship motion": significant single amplitudes
# (2σ) of a destroyer (DTMB 5415, 20 kn, sea state 5); m and degrees.
HAT_TABLE = {
    180.0: {"heave": 0.4, "pitch": 1.2},
    135.0: {"heave": 0.8, "pitch": 1.5, "roll": 1.2},
    90.0: {"heave": 2.0, "roll": 4.5},
    45.0: {"heave": 0.5, "pitch": 1.0, "roll": 2.8},
}


def _measured_2sigma(heading_deg, hours):
    # 2σ from a synthesised record (default 100 components, seed 0), sampled
    # at 0.5 s, the preset's own 20 kn in sea state 5 (Hs 3.25 m, T0 9.7 s).
    m = destroyer_motion(math.radians(heading_deg))
    y = m.evaluate(np.arange(0.0, hours * 3600.0, 0.5))[:, :6]
    return dict(zip(DOFS, 2 * y.std(0)))


@pytest.mark.parametrize("heading_deg, hours", [(180.0, 3), (90.0, 3), (135.0, 3), (45.0, 8)])
def test_destroyer_significant_amplitudes_from_time_series(heading_deg, hours):
    # Within 25 % of the table. Quartering seas get 8 h: there ω_e has a
    # maximum (≈ 0.34 rad/s) right at the spectral peak, so many components
    # meet the ship at nearly the same frequency and beat slowly; a 3-h record
    # of one realisation scatters by ±15 % (seen over seeds).
    got = _measured_2sigma(heading_deg, hours)
    for dof, expected in HAT_TABLE[heading_deg].items():
        value = math.degrees(got[dof]) if dof in ("roll", "pitch") else got[dof]
        assert value == pytest.approx(expected, rel=0.25), dof


def test_calibration_is_exact_at_the_table_headings():
    # The gains are solved from 2σ = 2√∫|H|²S dω, so the integral returns
    # every target (HAT_MODEL.md values and our choices) to rounding.
    raos, S = destroyer(), WaveSpectrum(3.25, 9.7, "ITTC")
    for dof, targets in DESTROYER_TARGETS.items():
        for beta, target in zip(TARGET_HEADINGS_DEG, targets):
            got = significant_amplitude(raos[dof], S, knots(20), math.radians(beta))
            target = math.radians(target) if dof in ("roll", "pitch", "yaw") else target
            assert got == pytest.approx(target, rel=1e-9)


def test_between_headings_and_other_side():
    # Between tabulated headings the amplitudes move between their
    # neighbours' values (gains are interpolated, shapes vary smoothly);
    # waves from port (β → 360° − β) give the same amplitudes.
    raos, S, U = destroyer(), WaveSpectrum(3.25, 9.7), knots(20)
    amp = lambda dof, deg: significant_amplitude(raos[dof], S, U, math.radians(deg))
    for dof in ("heave", "roll", "pitch"):
        lo, hi = sorted([amp(dof, 90.0), amp(dof, 135.0)])
        assert 0.8 * lo <= amp(dof, 112.5) <= 1.2 * hi
        assert amp(dof, 360.0 - 112.5) == pytest.approx(amp(dof, 112.5), rel=1e-9)


def test_calmer_sea_and_lower_speed_respond_physically():
    # Outside the reference condition the parametric shapes take over:
    # sea state 4 moves the ship less than sea state 5.
    beta = math.radians(135)
    s5 = destroyer_motion(beta).significant_amplitudes()[:6]
    s4 = destroyer_motion(beta, sea_state=4).significant_amplitudes()[:6]
    assert np.all(s4 < s5)


@pytest.mark.parametrize("heading_deg", [180.0, 0.0, 360.0])
@pytest.mark.parametrize("knots_", [0.0, 20.0])
def test_no_roll_sway_or_yaw_in_exact_head_and_following_seas(heading_deg, knots_):
    # A long-crested sea travelling along a hull that is symmetric port to starboard
    # exerts no lateral force or moment on it: roll, sway and yaw (and their rates and
    # accelerations) are identically zero, at any speed. Pitch and heave are not.
    m = destroyer_motion(math.radians(heading_deg), speed=knots(knots_))
    lateral = [i + 6 * n for n in range(3) for i in (DOFS.index("roll"), DOFS.index("sway"),
                                                      DOFS.index("yaw"))]
    assert np.all(m.std()[lateral] == 0.0)
    y = m.evaluate(np.arange(0.0, 600.0, 0.5))
    assert np.all(y[:, lateral] == 0.0)
    assert 2 * math.degrees(m.std()[DOFS.index("pitch")]) > 0.5


def test_roll_fades_towards_head_seas():
    # between bow (135°) and head seas the roll gain falls linearly to zero, as the
    # lateral wave component k·sin β does to first order in (180° − β)
    raos, S, U = destroyer(), WaveSpectrum(3.25, 9.7), knots(20)
    roll = [significant_amplitude(raos["roll"], S, U, math.radians(b))
            for b in (135.0, 160.0, 170.0, 175.0)]
    assert roll[0] > roll[1] > roll[2] > roll[3] > 0.0
