"""Wave spectra S(ω) of long-crested seas and the sea-state code table.

Units: ω wave frequency (rad/s), Hs significant wave height (m), T0 modal
(peak) period (s), S(ω) in m²·s/rad, so that the zeroth moment
m0 = ∫ S dω = Hs²/16 (m²) is the variance of the wave elevation.

- ITTC / modified Pierson–Moskowitz (Fossen, *Handbook of Marine Craft
  Hydrodynamics and Motion Control*, 2011, §8.1; the MSS toolbox):
  S(ω) = A·ω⁻⁵·exp(−B/ω⁴), A = 487·Hs²/T0⁴, B = 1949/T0⁴.
  m0 = A/(4B) = Hs²/16.01; the peak is at ω_p = (4B/5)^¼ = 6.284/T0 ≈ 2π/T0.
- JONSWAP: C(γ)·S_ITTC(ω)·γ^r, r = exp(−(ω − ω_p)²/(2σ²ω_p²)),
  σ = 0.07 (ω ≤ ω_p) or 0.09 (ω > ω_p); C(γ) is computed numerically so that
  m0 is exactly Hs²/16 (Goda's approximation 1 − 0.287·ln γ is within 1 %).
"""
from __future__ import annotations

import functools
import math
from typing import NamedTuple

import numpy as np

from . import _checks

SPECTRA = ("ITTC", "JONSWAP")

_A, _B = 487.0, 1949.0          # ITTC constants for Hs = 1 m, T0 = 1 s
_XP = (4.0 * _B / 5.0) ** 0.25  # dimensionless peak ω_p·T0 = 6.284


def _ittc_unit(x):
    """ITTC spectrum for Hs = 1 m, T0 = 1 s at dimensionless x = ω·T0."""
    x = np.asarray(x, dtype=float)
    with np.errstate(divide="ignore", over="ignore", invalid="ignore"):
        s = _A * x**-5.0 * np.exp(-_B / x**4)
    return np.where(x > 0.0, s, 0.0)


def _enhancement(x, gamma):
    sigma = np.where(x <= _XP, 0.07, 0.09)
    return gamma ** np.exp(-((x - _XP) ** 2) / (2.0 * sigma**2 * _XP**2))


def _integrate(f, lo, hi, peak):
    """∫ f over [lo, hi] (hi may be inf), splitting at the spectral peak."""
    from scipy import integrate

    cuts = [lo] + [p for p in (0.8 * peak, 1.25 * peak, 2.0 * peak) if lo < p < hi] + [hi]
    return sum(integrate.quad(f, a, b, limit=200)[0] for a, b in zip(cuts, cuts[1:]))


@functools.lru_cache(maxsize=32)
def _jonswap_scale(gamma):
    """C(γ) making the JONSWAP zeroth moment exactly Hs²/16."""
    m0 = _integrate(lambda x: float(_ittc_unit(x) * _enhancement(x, gamma)),
                    0.0, np.inf, _XP)
    return (1.0 / 16.0) / m0


def ittc(omega, hs, t0):
    """ITTC (modified Pierson–Moskowitz) spectrum S(ω) in m²·s/rad.

    omega: wave frequency (rad/s, array or scalar); hs (m); t0 modal period (s).
    """
    hs = _checks.number("ittc", "hs", hs, "m", minimum=0.0)
    t0 = _checks.number("ittc", "t0", t0, "s", minimum=0.0, strict=True)
    return hs**2 * t0 * _ittc_unit(np.asarray(omega, dtype=float) * t0)


def jonswap(omega, hs, t0, gamma=3.3):
    """JONSWAP spectrum S(ω) in m²·s/rad with peak enhancement ``gamma``,
    normalised to m0 = Hs²/16. Arguments as :func:`ittc`."""
    hs = _checks.number("jonswap", "hs", hs, "m", minimum=0.0)
    t0 = _checks.number("jonswap", "t0", t0, "s", minimum=0.0, strict=True)
    gamma = _checks.number("jonswap", "gamma", gamma, minimum=1.0, maximum=10.0)
    x = np.asarray(omega, dtype=float) * t0
    return hs**2 * t0 * _jonswap_scale(gamma) * _ittc_unit(x) * _enhancement(x, gamma)


@functools.lru_cache(maxsize=32)
def _unit_cdf(kind, gamma):
    """Cumulative energy fraction on a dimensionless grid x = ω·T0."""
    from scipy import integrate

    x = np.geomspace(2.0, 400.0, 40001)   # F_ITTC(2) = e⁻¹²², 1 − F(400) = 8e-8
    s = _ittc_unit(x) * (_enhancement(x, gamma) if kind == "JONSWAP" else 1.0)
    cdf = integrate.cumulative_trapezoid(s, x, initial=0.0)
    return x, cdf / cdf[-1]


class WaveSpectrum:
    """A wave spectrum with its parameters: ``S = WaveSpectrum(3.25, 9.7)``,
    ``S(omega)`` in m²·s/rad.

    hs: significant wave height (m, >= 0); t0: modal period (s, > 0);
    kind: "ITTC" or "JONSWAP"; gamma: JONSWAP peak enhancement (1–10).
    """

    def __init__(self, hs, t0, kind="ITTC", gamma=3.3):
        owner = "WaveSpectrum"
        self.hs = _checks.number(owner, "hs", hs, "m", minimum=0.0)
        self.t0 = _checks.number(owner, "t0", t0, "s", minimum=0.0, strict=True)
        self.kind = _checks.choice(owner, "kind", kind, SPECTRA)
        self.gamma = _checks.number(owner, "gamma", gamma, minimum=1.0, maximum=10.0)

    @property
    def peak_frequency(self):
        """Frequency of the spectral peak ω_p (rad/s)."""
        return _XP / self.t0

    def __call__(self, omega):
        if self.kind == "ITTC":
            return ittc(omega, self.hs, self.t0)
        return jonswap(omega, self.hs, self.t0, self.gamma)

    def moment(self, n=0, omega_range=(0.0, np.inf)):
        """Spectral moment m_n = ∫ ωⁿ S(ω) dω (m²·(rad/s)ⁿ) over omega_range.

        The ω⁻⁵ tail makes m_n diverge for n >= 4 over an unbounded range.
        """
        lo, hi = omega_range
        if n >= 4 and not math.isfinite(hi):
            raise ValueError(f"WaveSpectrum.moment: n = {n} needs a finite upper "
                             f"frequency (the ω⁻⁵ tail diverges), got {hi!r}")
        def f(w):
            return float(w**n * self(w))

        return _integrate(f, lo, hi, self.peak_frequency)

    def quantile(self, q):
        """Frequency ω (rad/s) below which the fraction ``q`` of m0 lies."""
        q = _checks.number("WaveSpectrum.quantile", "q", q, minimum=0.0, maximum=1.0,
                           strict=True)
        if q >= 1.0:
            return np.inf
        if self.kind == "ITTC":      # F(ω) = exp(−B/ω⁴) exactly
            return (_B / -math.log(q)) ** 0.25 / self.t0
        x, cdf = _unit_cdf(self.kind, self.gamma)
        return float(np.interp(q, cdf, x)) / self.t0

    def __repr__(self):
        g = f", gamma={self.gamma:g}" if self.kind == "JONSWAP" else ""
        return f"WaveSpectrum(hs={self.hs:g}, t0={self.t0:g}, kind={self.kind!r}{g})"


class SeaStateCode(NamedTuple):
    """One row of the sea-state table: ranges as (low, high)."""
    code: int
    description: str
    hs_range: tuple   # significant wave height range (m)
    hs: float         # mean significant wave height (m)
    t0_range: tuple   # modal period range, 5 %–95 % (s); None if not tabulated
    t0: float         # most probable modal period (s); None if not tabulated


# WMO sea-state code (descriptions and Hs ranges; also Price & Bishop 1974,
# Fossen 2011 Table 8.2) with the mean Hs and modal periods of the open-ocean
# North Atlantic annual table of Bales (1983), "Designing ships to the natural
# environment", Naval Engineers Journal 95(2) — derived from the NATO
# standardised environments of Bales, Lee & Voelker, DTNSRDC/SPD-0919-01
# (1981); reproduced in Journée & Massie, *Offshore Hydromechanics* (2001).
# Bales lumps codes 0–1 and gives no period for them; code 9 is "> 14 m":
# its Hs here is the lower bound.
_TABLE = (
    SeaStateCode(0, "calm (glassy)", (0.0, 0.0), 0.0, None, None),
    SeaStateCode(1, "calm (rippled)", (0.0, 0.1), 0.05, None, None),
    SeaStateCode(2, "smooth (wavelets)", (0.1, 0.5), 0.3, (3.3, 12.8), 7.5),
    SeaStateCode(3, "slight", (0.5, 1.25), 0.88, (5.0, 14.8), 7.5),
    SeaStateCode(4, "moderate", (1.25, 2.5), 1.88, (6.1, 15.2), 8.8),
    SeaStateCode(5, "rough", (2.5, 4.0), 3.25, (8.3, 15.5), 9.7),
    SeaStateCode(6, "very rough", (4.0, 6.0), 5.0, (9.8, 16.2), 12.4),
    SeaStateCode(7, "high", (6.0, 9.0), 7.5, (11.8, 18.5), 15.0),
    SeaStateCode(8, "very high", (9.0, 14.0), 11.5, (14.2, 18.6), 16.4),
    SeaStateCode(9, "phenomenal", (14.0, np.inf), 14.0, (18.0, 23.7), 20.0),
)


def sea_state(code):
    """The :class:`SeaStateCode` row for a sea-state code 0–9.

    ``sea_state(5)`` → Hs 2.5–4 m (mean 3.25 m), T0 8.3–15.5 s (most probable
    9.7 s). Codes 0 and 1 have ``t0 = None``: the table gives no period.
    """
    code = _checks.integer("sea_state", "code", code, minimum=0, maximum=9)
    return _TABLE[code]
