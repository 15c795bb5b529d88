"""Sea state and ship motion: wave spectra, encounter frequency, RAOs, and the
18-number sea-state signal, synthesised (ShipMotion) or replayed from a file
(ShipMotionTable), and the blocks SeaState and SeaStateFromTable that put them in a
diagram; see docs/marine.md and docs/human_and_control.md.
"""
from .encounter import GRAVITY, KNOT, encounter_frequency, knots
from .presets import destroyer, destroyer_motion
from .rao import ParametricRAO, TabulatedRAO
from .response import response_std, significant_amplitude
from .sea_state_blocks import SeaState, SeaStateFromTable
from .signals import DOFS, N_SIGNALS, SIGNALS
from .spectra import SPECTRA, SeaStateCode, WaveSpectrum, ittc, jonswap, sea_state
from .synthesis import ShipMotion
from .table import ShipMotionTable, write_csv

__all__ = [
    "DOFS", "GRAVITY", "KNOT", "N_SIGNALS", "SIGNALS", "SPECTRA",
    "ParametricRAO", "SeaState", "SeaStateCode", "SeaStateFromTable", "ShipMotion",
    "ShipMotionTable", "TabulatedRAO",
    "WaveSpectrum", "destroyer", "destroyer_motion", "encounter_frequency", "ittc",
    "jonswap", "knots", "response_std", "sea_state", "significant_amplitude",
    "write_csv",
]
