"""Sea state and ship motion: wave spectra, encounter frequency, RAOs, the
18-number sea-state signal synthesised or replayed from a file.

Standalone math (no simulator blocks); see docs/marine.md.
"""
from .encounter import GRAVITY, KNOT, encounter_frequency, knots
from .rao import ParametricRAO, TabulatedRAO
from .signals import DOFS, N_SIGNALS, SIGNALS
from .spectra import SPECTRA, SeaStateCode, WaveSpectrum, ittc, jonswap, sea_state
from .synthesis import ShipMotion

__all__ = [
    "DOFS", "GRAVITY", "KNOT", "N_SIGNALS", "SIGNALS", "SPECTRA",
    "ParametricRAO", "SeaStateCode", "ShipMotion", "TabulatedRAO", "WaveSpectrum",
    "encounter_frequency", "ittc", "jonswap", "knots", "sea_state",
]
