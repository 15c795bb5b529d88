"""ShipMotion: statistics, derivatives, seeds, spectrum of the synthesised sea."""
import math

import numpy as np
import pytest
from scipy.signal import welch

from blocks.marine import (SIGNALS, ShipMotion, TabulatedRAO, destroyer,
                           encounter_frequency, knots)

U20 = knots(20)


def _motion(**kw):
    args = dict(hs=3.25, t0=9.7, speed=U20, heading=math.radians(135), raos=destroyer())
    args.update(kw)
    return ShipMotion(**args)


@pytest.mark.parametrize("spectrum", ["ITTC", "JONSWAP"])
def test_significant_wave_height_of_a_3_hour_record(spectrum):
    # Hs = 4σ of the elevation (definition of Hs, m0 = Hs²/16); 3 h is the
    # usual duration of a stationary sea state. Fixed point (speed 0).
    m = ShipMotion(3.25, 9.7, spectrum=spectrum, seed=3)
    eta = m.wave_elevation(np.arange(0.0, 3 * 3600.0, 0.5))
    assert 4 * eta.std() == pytest.approx(3.25, rel=0.05)
    # the moving ship sees the same elevation variance at other frequencies
    eta_ship = _motion(spectrum=spectrum, seed=3).wave_elevation(np.arange(0, 10800, 0.25))
    assert 4 * eta_ship.std() == pytest.approx(3.25, rel=0.05)


def test_components_and_encounter_frequencies():
    m = _motion(heading=math.pi, n_components=60)
    lo, hi = m.omega_range
    edges = np.linspace(lo, hi, 61)
    assert np.all((m.omega >= edges[:-1]) & (m.omega < edges[1:]))   # one per bin
    np.testing.assert_allclose(m.amplitude, np.sqrt(2 * m.spectrum(m.omega) * m.delta_omega
                                                    * m.energy_scale))
    np.testing.assert_allclose(np.abs(m.omega_e), encounter_frequency(m.omega, U20, math.pi))


@pytest.mark.parametrize("spectrum", ["ITTC", "JONSWAP"])
def test_the_default_band_keeps_the_whole_variance(spectrum):
    # The default band (0.01 %–99 % energy quantiles) is rescaled to the whole m0, so
    # the realised variance Σ A_k²/2 is Hs²/16 (definition of Hs) within 0.1 %: ITTC's
    # own m0 is Hs²/16.01 (−0.06 %), and 2000 components make the random in-bin
    # frequencies' quadrature error < 0.03 %. The plain cut lost 1 %.
    for seed in range(3):
        m = ShipMotion(3.25, 9.7, spectrum=spectrum, n_components=2000, seed=seed)
        assert (m.amplitude**2).sum() / 2 == pytest.approx(3.25**2 / 16, rel=1e-3)
    # an explicit band is taken as it is: its own energy, no rescaling
    m = ShipMotion(3.25, 9.7, spectrum=spectrum, omega_range=m.omega_range)
    assert m.energy_scale == 1.0
    np.testing.assert_allclose(m.amplitude, np.sqrt(2 * m.spectrum(m.omega) * m.delta_omega))


def test_rates_and_accelerations_are_derivatives():
    # Central differences with h = 1e-3 s. Taylor remainders per sinusoid of
    # amplitude |c| at ω = |ω_e|: first difference h²/6·|c|ω³, second
    # difference h²/12·|c|ω⁴; rounding adds about ε·max|x|/h (or /h²).
    m = _motion()
    h, eps = 1e-3, 1e-15
    t = np.linspace(0.0, 600.0, 97)
    y, yp, ym = m.evaluate(t), m.evaluate(t + h), m.evaluate(t - h)
    c, w = np.abs(m.coefficients), np.abs(m.omega_e)
    pos, vel, acc = slice(0, 6), slice(6, 12), slice(12, 18)
    amp = np.abs(y).max(0)
    checks = [
        ((yp - ym)[:, pos] / (2 * h), y[:, vel], h**2 / 6 * (c * w**3).sum(1) + eps * amp[pos] / h),
        ((yp - ym)[:, vel] / (2 * h), y[:, acc], h**2 / 6 * (c * w**4).sum(1) + eps * amp[vel] / h),
        ((yp - 2 * y + ym)[:, pos] / h**2, y[:, acc],
         h**2 / 12 * (c * w**4).sum(1) + 4 * eps * amp[pos] / h**2),
    ]
    for numeric, exact, tol in checks:
        assert np.all(np.abs(numeric - exact) <= tol)
        assert np.abs(exact).max(0).min() > 100 * tol.max()   # not a vacuous check


def test_scalar_and_array_evaluation_agree_and_layout():
    raos = {"heave": TabulatedRAO([0.01, 10.0], [1.0, 1.0], [0.0, 0.0])}
    m = ShipMotion(3.25, 9.7, speed=U20, heading=2.5, raos=raos)
    t = np.array([0.0, 1.7, 123.4])
    table = m.evaluate(t)
    assert table.shape == (3, 18) and m.evaluate(1.7).shape == (18,)
    np.testing.assert_allclose(table[1], m.evaluate(1.7), rtol=1e-12, atol=1e-14)
    # a unit heave RAO makes heave (index 3) the wave elevation; the rest stays 0
    heave = SIGNALS.index("heave")
    np.testing.assert_allclose(table[:, heave], m.wave_elevation(t), atol=1e-12)
    assert np.all(np.delete(table, [3, 9, 15], axis=1) == 0.0)


def test_seeds():
    t = np.arange(0.0, 100.0, 0.5)
    a, b, c = _motion(seed=7).evaluate(t), _motion(seed=7).evaluate(t), _motion(seed=8).evaluate(t)
    assert np.array_equal(a, b)
    assert np.abs(a - c).max() > 0.1 * np.abs(a).max()


def test_no_repetition_within_hours():
    # Random in-bin frequencies: no common period, so the record one hour
    # later does not line up with the first one.
    m = _motion()
    t = np.arange(0.0, 600.0, 0.5)
    a, b = m.evaluate(t)[:, 3], m.evaluate(t + 3600.0)[:, 3]
    assert np.corrcoef(a, b)[0, 1] < 0.5


@pytest.mark.parametrize("spectrum", ["ITTC", "JONSWAP"])
def test_welch_spectrum_matches_target(spectrum):
    # Welch (Hann, 256-s segments, 50 % overlap) of a 24-h elevation record
    # at a fixed point, compared with S(ω) over the band from the 10 % to the
    # 90 % energy quantile. Why these numbers: 256-s segments resolve
    # 2π/256 = 0.025 rad/s, fine against the peak (half-power width
    # ≈ 0.12 rad/s for JONSWAP γ = 3.3; 128-s segments already bias the JONSWAP
    # peak by > 10 %); 400 components over 0.39–2.16 rad/s put about 5.5 lines
    # in each Welch bin, so the line spectrum looks continuous (100 components
    # give 30 % ripples); 24 h gives ≈ 670 segments, a random error ≈ 2–3 % per
    # bin. A wrong amplitude law (e.g. A_k = √(S·Δω)) fails by 50 %.
    m = ShipMotion(3.25, 9.7, spectrum=spectrum, n_components=400, seed=11)
    dt = 1.0
    eta = m.wave_elevation(np.arange(0.0, 24 * 3600.0, dt))
    f, p = welch(eta, fs=1 / dt, nperseg=256)
    w, s_est = 2 * np.pi * f, p / (2 * np.pi)          # per Hz → per rad/s
    band = (w >= m.spectrum.quantile(0.1)) & (w <= m.spectrum.quantile(0.9))
    assert band.sum() >= 15
    np.testing.assert_allclose(s_est[band], m.spectrum(w[band]), rtol=0.10)


def test_std_matches_long_record():
    # std() is the exact σ of the sum of sinusoids over infinite time; a 3-h
    # record of bow-sea motion agrees within a few per cent.
    m = _motion()
    y = m.evaluate(np.arange(0.0, 3 * 3600.0, 0.25))
    np.testing.assert_allclose(y.std(0), m.std(), rtol=0.05)


def test_from_sea_state():
    m = ShipMotion.from_sea_state(5, speed=U20)
    assert (m.spectrum.hs, m.spectrum.t0) == (3.25, 9.7)
    assert ShipMotion.from_sea_state(5, t0=12.0).spectrum.t0 == 12.0
