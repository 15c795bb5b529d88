"""Encounter frequency of a ship moving through waves, and speed units.

Heading convention: β is the direction the waves travel, measured from the
ship's bow (x, forward) towards port (y): β = 180° head seas (waves coming
from ahead), 135° bow seas, 90° beam seas, 45° quartering, 0° following seas
(as in Fossen 2011, §8.2); here β = 90° are waves from starboard travelling
to port, β = 270° waves from port. Angles are in radians in the code.

A wave of frequency ω (rad/s) and deep-water wave number k = ω²/g seen from a
ship at speed U (m/s) oscillates at ω_e = ω − k·U·cos β = ω − ω²·U·cos β/g.
This signed value is negative for waves the ship overtakes in following or
quartering seas; the encounter frequency is its magnitude |ω_e|.
"""
from __future__ import annotations

import numpy as np

from . import _checks

GRAVITY = 9.81            # m/s², as in Fossen's MSS toolbox
KNOT = 1852.0 / 3600.0    # m/s per knot


def knots(x):
    """Convert a speed in knots to m/s (1 kn = 1852/3600 m/s)."""
    return np.asarray(x, dtype=float) * KNOT if np.ndim(x) else float(x) * KNOT


def encounter_frequency(omega, speed, heading, signed=False):
    """Encounter frequency ω_e = |ω − ω²·U·cos β/g| (rad/s).

    omega: wave frequency (rad/s, scalar or array); speed: U (m/s);
    heading: β (rad), 180° = π head seas. With ``signed=True`` the value
    before the absolute value is returned (negative for overtaken waves).
    """
    speed = _checks.number("encounter_frequency", "speed", speed, "m/s")
    heading = _checks.number("encounter_frequency", "heading", heading, "rad")
    omega = np.asarray(omega, dtype=float)
    we = omega - omega**2 * speed * np.cos(heading) / GRAVITY
    return we if signed else np.abs(we)
