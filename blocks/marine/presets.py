"""Preset RAOs: ``destroyer`` (DTMB 5415-like hull, 142 m) calibrated to the
ship-motion table of HAT_MODEL.md (significant single amplitudes 2σ at 20 kn
in sea state 5, ITTC spectrum Hs 3.25 m, T0 9.7 s).

Each DOF is a :class:`.rao.ParametricRAO`: wave forcing averaged over an
effective rectangular waterplane, then a second-order response at the
encounter frequency (natural periods and damping below). Its static gain is
calibrated per heading so that 2σ = 2·√(∫|H|²S dω) equals the target at that
heading; gains are interpolated linearly between headings. Outside the
reference condition (other speed, sea state, heading between the table's)
the shapes give the variation. See docs/marine.md for the calibration.
"""
from __future__ import annotations

import functools
import math

import numpy as np

from . import _checks
from .encounter import knots
from .rao import ROTATIONS, ParametricRAO
from .response import significant_amplitude
from .signals import DOFS
from .spectra import WaveSpectrum
from .synthesis import ShipMotion

# DTMB 5415 (the preliminary DDG-51 hull) at full scale: Lpp 142.0 m,
# beam 19.06 m, draft 6.15 m, displacement about 8 400 t.
DESTROYER_HULL = {"length": 142.0, "beam": 19.06, "draft": 6.15}
# Effective rectangle carrying the waterplane (area coefficient ≈ 0.72).
_L_EFF, _B_EFF = 0.8 * 142.0, 0.9 * 19.06

# (natural period s or None, damping ratio). Heave and pitch of a 142 m hull
# ≈ 6 s (2π·√((m + A33)/(ρ·g·A_wp)), A33 ≈ m), heavily damped by wave
# radiation; roll ≈ 11 s (k_xx ≈ 0.4·B, GM ≈ 2 m), ζ = 0.1 with bilge keels
# and lift at 20 kn. Surge, sway, yaw have no restoring force: a 6.3 s,
# ζ = 0.7 low-pass stands for the inertia of the hull.
DESTROYER_DYNAMICS = {
    "heave": (6.0, 0.30), "pitch": (5.8, 0.35), "roll": (11.0, 0.10),
    "surge": (6.3, 0.70), "sway": (6.3, 0.70), "yaw": (6.3, 0.70),
}

# Reference condition of the table.
REFERENCE = {"hs": 3.25, "t0": 9.7, "spectrum": "ITTC", "speed": knots(20.0)}

# Target 2σ per heading (m for heave/surge/sway, degrees for angles).
# HAT_MODEL.md gives heave, pitch, roll at 45°, 135°, 90°, 180° (blank where
# it gives none); the rest are our choices (docs/marine.md): following seas
# (0°) like quartering for heave and pitch; beam-sea pitch small (a hull is not
# symmetric fore and aft); yaw largest in oblique seas; sway largest in beam
# seas; surge largest in head and following seas. Roll, sway and yaw are 0 in
# exact head and following seas: a long-crested sea along a hull that is
# symmetric port to starboard exerts no lateral force or moment on it.
TARGET_HEADINGS_DEG = (0.0, 45.0, 90.0, 135.0, 180.0)
DESTROYER_TARGETS = {
    #         following quartering beam  bow   head
    "heave": (0.50, 0.50, 2.00, 0.80, 0.40),   # HAT_MODEL.md except 0°
    "pitch": (1.00, 1.00, 0.40, 1.50, 1.20),   # HAT_MODEL.md except 0°, 90°
    "roll":  (0.00, 2.80, 4.50, 1.20, 0.00),   # HAT_MODEL.md except 0°, 180°
    "yaw":   (0.00, 0.80, 0.30, 0.60, 0.00),
    "surge": (0.35, 0.30, 0.05, 0.25, 0.30),
    "sway":  (0.00, 0.50, 1.00, 0.40, 0.00),
}


def destroyer_shapes():
    """The destroyer's ParametricRAOs with unit static gain (uncalibrated)."""
    out = {}
    for dof in DOFS:
        period, zeta = DESTROYER_DYNAMICS[dof]
        out[dof] = ParametricRAO(dof, 2.0 * math.pi / period, zeta, 1.0,
                                 length=_L_EFF, beam=_B_EFF)
    return out


def calibrate(shapes, targets, headings, spectrum, speed):
    """Static gains per heading so that each DOF's 2σ hits its target.

    shapes: {dof: ParametricRAO}; targets: {dof: sequence of 2σ (m or rad),
    one per heading}; headings (rad, in [0, π]); spectrum: WaveSpectrum;
    speed (m/s). Returns {dof: ParametricRAO with tabulated gains}.
    """
    out = {}
    for dof, shape in shapes.items():
        unit = shape.with_gain(1.0)
        gains = [target / significant_amplitude(unit, spectrum, speed, h)
                 for target, h in zip(targets[dof], headings)]
        out[dof] = shape.with_gain(gains, headings)
    return out


@functools.lru_cache(maxsize=1)
def _destroyer():
    targets = {dof: [math.radians(v) if dof in ROTATIONS else v for v in vals]
               for dof, vals in DESTROYER_TARGETS.items()}
    spectrum = WaveSpectrum(REFERENCE["hs"], REFERENCE["t0"], REFERENCE["spectrum"])
    return calibrate(destroyer_shapes(), targets, np.radians(TARGET_HEADINGS_DEG),
                     spectrum, REFERENCE["speed"])


def destroyer():
    """{dof: RAO} for the destroyer, valid for any heading (rad)."""
    return dict(_destroyer())


def destroyer_motion(heading, sea_state=5, speed=None, **kwargs):
    """ShipMotion of the destroyer for a heading β (rad, π = head seas) in a
    sea-state code (default 5) at ``speed`` (m/s, default 20 kn); other
    keyword arguments go to :meth:`.synthesis.ShipMotion.from_sea_state`."""
    heading = _checks.number("destroyer_motion", "heading", heading, "rad")
    speed = REFERENCE["speed"] if speed is None else speed
    return ShipMotion.from_sea_state(sea_state, speed=speed, heading=heading,
                                     raos=destroyer(), **kwargs)
