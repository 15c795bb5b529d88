"""Spectral statistics of a ship response: σ² = ∫ |H(ω)|²·S(ω) dω.

The variance of a linear response does not depend on the frequency variable,
so it is integrated over the wave frequency ω even when the ship meets the
waves at ω_e. Rates and accelerations weight the integrand by ω_e² and ω_e⁴.
The significant single amplitude is 2σ (for a narrow-band response, the mean
of the highest third of the amplitudes).
"""
from __future__ import annotations

import numpy as np

from . import _checks
from .encounter import encounter_frequency


def default_grid(spectrum, n=40001):
    """Frequency grid (rad/s) from the 1e-7 to the 1 − 1e-6 energy quantile."""
    return np.linspace(spectrum.quantile(1e-7), spectrum.quantile(1.0 - 1e-6), n)


def response_std(rao, spectrum, speed, heading, omega=None, derivative=0):
    """σ of a response (m or rad; per s for derivative=1, per s² for 2).

    rao: object with ``response(omega, omega_e, heading)``; spectrum: a
    :class:`.spectra.WaveSpectrum`; speed (m/s); heading (rad); omega: the
    integration grid (rad/s), :func:`default_grid` if None.
    """
    _checks.integer("response_std", "derivative", derivative, minimum=0, maximum=2)
    omega = default_grid(spectrum) if omega is None else np.asarray(omega, dtype=float)
    we = encounter_frequency(omega, speed, heading, signed=True)
    h2 = np.abs(rao.response(omega, we, heading)) ** 2 * we ** (2 * derivative)
    return float(np.sqrt(np.trapezoid(h2 * spectrum(omega), omega)))


def significant_amplitude(rao, spectrum, speed, heading, omega=None, derivative=0):
    """Significant single amplitude 2σ; arguments as :func:`response_std`."""
    return 2.0 * response_std(rao, spectrum, speed, heading, omega, derivative)
