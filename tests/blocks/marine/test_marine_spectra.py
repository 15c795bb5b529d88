"""Wave spectra and the sea-state table."""
import numpy as np
import pytest

from blocks.marine import SPECTRA, WaveSpectrum, ittc, jonswap, sea_state


@pytest.mark.parametrize("kind", SPECTRA)
@pytest.mark.parametrize("hs, t0", [(3.25, 9.7), (1.0, 5.0), (8.0, 15.0)])
def test_zeroth_moment_is_hs_squared_over_16(kind, hs, t0):
    # m0 = Hs²/16 is the definition of Hs = 4√m0 (Fossen 2011 §8.1).
    S = WaveSpectrum(hs, t0, kind)
    assert S.moment(0) == pytest.approx(hs**2 / 16, rel=0.01)
    # independently of quad: a plain trapezoid on a dense grid
    w = np.linspace(1e-3, 60.0, 600001)
    assert np.trapezoid(S(w), w) == pytest.approx(hs**2 / 16, rel=0.01)


def test_ittc_closed_form_moment_and_peak():
    # m0 = A/(4B) = 487/(4·1949)·Hs² and ω_p = (4B/5)^¼ from dS/dω = 0.
    hs, t0 = 3.25, 9.7
    A, B = 487 * hs**2 / t0**4, 1949 / t0**4
    assert WaveSpectrum(hs, t0).moment(0) == pytest.approx(A / (4 * B), rel=1e-8)
    wp = WaveSpectrum(hs, t0).peak_frequency
    assert wp == pytest.approx((4 * B / 5) ** 0.25)
    assert wp == pytest.approx(2 * np.pi / t0, rel=1e-3)       # T0 is the modal period
    w = np.linspace(0.5 * wp, 2 * wp, 100001)
    assert w[np.argmax(ittc(w, hs, t0))] == pytest.approx(wp, rel=1e-4)
    assert ittc(1.0, hs, t0) == pytest.approx(A * np.exp(-B))   # the formula at ω = 1


def test_jonswap_shape():
    # γ = 1 is the Pierson–Moskowitz shape; the peak stays at ω_p and is
    # higher than the ITTC peak by about γ·C(γ) (Goda: C ≈ 1 − 0.287 ln γ).
    w = np.linspace(0.3, 3.0, 1000)
    np.testing.assert_allclose(jonswap(w, 3.25, 9.7, gamma=1.0) / ittc(w, 3.25, 9.7),
                               (4 * 1949) / (16.0 * 487), rtol=1e-6)
    wp = WaveSpectrum(3.25, 9.7).peak_frequency
    ratio = jonswap(wp, 3.25, 9.7) / ittc(wp, 3.25, 9.7)
    assert ratio == pytest.approx(3.3 * (1 - 0.287 * np.log(3.3)), rel=0.01)


@pytest.mark.parametrize("kind", SPECTRA)
def test_quantiles_hold_the_stated_energy(kind):
    S = WaveSpectrum(3.25, 9.7, kind)
    lo, hi = S.quantile(0.1), S.quantile(0.9)
    assert S.moment(0, (lo, hi)) / S.moment(0) == pytest.approx(0.8, abs=2e-3)


def test_sea_state_table():
    # HAT_MODEL.md / Bales (1983): sea state 5 is Hs 2.5–4 m (mean 3.25 m),
    # modal period 8.3–15.5 s, most probable 9.7 s.
    ss5 = sea_state(5)
    assert (ss5.hs_range, ss5.hs, ss5.t0_range, ss5.t0) == ((2.5, 4.0), 3.25,
                                                              (8.3, 15.5), 9.7)
    rows = [sea_state(c) for c in range(10)]
    assert [r.code for r in rows] == list(range(10))
    for a, b in zip(rows, rows[1:]):          # contiguous, increasing Hs bands
        assert a.hs_range[1] == b.hs_range[0] and a.hs <= b.hs
    assert sea_state(0).t0 is None and sea_state(1).t0 is None
