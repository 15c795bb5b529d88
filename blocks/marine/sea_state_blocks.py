"""Sea-state source blocks: the 18-number ship-motion signal of the HAT model.

`SeaState` synthesises it (a `ShipMotion` built once in setup), `SeaStateFromTable`
replays a recorded one from a CSV file (a `ShipMotionTable`). Output `out`, shape
(18,): [roll, pitch, yaw, heave, surge, sway] (rad, m), then their rates, then their
accelerations, in the convention of `signals.py` (x forward, y to port, z up,
Euler-angle rates). See docs/marine.md.
"""
from __future__ import annotations

import math

import numpy as np

from blocksim import Block, FilePath, Number, Param, Text
from blocks._jit import jitable

from .encounter import knots
from .presets import destroyer
from .rao import TabulatedRAO
from .signals import N_SIGNALS
from .spectra import SPECTRA, sea_state
from .synthesis import ShipMotion, motion_at
from .table import OUT_OF_RANGE, ShipMotionTable, table_value

RAO_PRESETS = ("destroyer", "none")


# ---- the kernels (block contract point 11) ---------------------------------------------
def synthesised_motion(t, u, x, d, omega_e, cos_part, sin_part, ramp_time):
    """The 18 signals Σ Re(c·e^{iω_e·t}) (ShipMotion.evaluate's coefficients, (N, 18)),
    faded in over ramp_time (s) by r(s) = 10s³ − 15s⁴ + 6s⁵, differentiated exactly."""
    eta = motion_at(t, omega_e, cos_part, sin_part)
    T = ramp_time
    if T <= 0.0 or t >= T:
        return eta
    if t <= 0.0:
        return eta * 0.0
    # r rises from 0 to 1 with zero slope and curvature at both ends; the ramped motion
    # r·η is differentiated by the product rule
    s = t / T
    r = s**3 * (10 - 15 * s + 6 * s * s)
    r1 = 30 * s * s * (1 - s) ** 2 / T
    r2 = 60 * s * (1 - s) * (1 - 2 * s) / (T * T)
    p, v, a = eta[:6], eta[6:12], eta[12:]
    return np.concatenate((r * p, r1 * p + r * v, r2 * p + 2 * r1 * v + r * a))


def recorded_motion(t, u, x, d, knots, coef, slack, hold, first, last):
    """The 18 signals from the table's spline (table.table_value)."""
    value, inside = table_value(t, knots, coef, slack, hold, first, last)
    if not inside:
        outside_recorded_time(t, knots[0], knots[-1])
    return value


def _outside_compiled(t, start, end):
    raise ValueError("SeaStateFromTable: t is outside the recorded time")


@jitable(compiled=_outside_compiled)
def outside_recorded_time(t, start, end):
    raise ValueError(f"SeaStateFromTable: t = {t:g} s is outside the recorded time "
                     f"[{start:g}, {end:g}] s (out_of_range 'error')")


def _bare_wave():
    """A unit heave RAO over all frequencies: heave is the wave elevation η."""
    return {"heave": TabulatedRAO([1e-6, 1e6], [1.0, 1.0], [0.0, 0.0])}


class SeaState(Block):
    """Ship motion in irregular long-crested seas (sum of sinusoids): the 18 sea-state signals.

    The sea is given by a sea-state code (mean Hs and most probable modal period of
    the table in spectra.py; SS5: 3.25 m, 9.7 s), by `hs` and `t0`, or both (`hs` or
    `t0` then override the code's value). `rao="none"` gives the bare wave: heave is
    the wave elevation at the ship's origin, the other DOF are zero.
    """

    sea_state = Param(Number(min=0, max=9, integer=True, optional=True), 5,
                      "sea-state code 0-9 setting hs and t0 from the table (None: give both)")
    hs = Param(Number(min=0, optional=True), None,
               "significant wave height (None: the sea-state code's mean)", unit="m")
    t0 = Param(Number(min=0, min_exclusive=True, optional=True), None,
               "peak (modal) period (None: the sea-state code's most probable)", unit="s")
    spectrum = Param(Text(SPECTRA), "ITTC", "wave spectrum: ITTC or JONSWAP")
    gamma = Param(Number(min=1, max=10), 3.3, "JONSWAP peak enhancement factor", unit="-")
    speed = Param(Number(min=0), knots(20.0), "ship speed (default 20 kn)", unit="m/s")
    heading = Param(Number(), 3 * math.pi / 4,
                    "wave direction from the bow towards port: pi head seas, "
                    "3pi/4 seas 45 deg off the bow, pi/2 beam", unit="rad")
    rao = Param(Text(RAO_PRESETS), "destroyer", "ship response: destroyer, or none (bare wave)")
    n_components = Param(Number(min=1, integer=True), 100, "number of wave components")
    seed = Param(Number(min=0, integer=True), 0, "seed of the random frequencies and phases")
    ramp_time = Param(Number(min=0), 0.0, "the sea fades in over this time (smooth ramp; "
                                          "0: from the start at full strength)", unit="s")

    def check(self):
        if self.sea_state is None:
            for name in ("hs", "t0"):
                if getattr(self, name) is None:
                    self.fail(name, "is required when 'sea_state' is None "
                                    "(give a sea-state code, or both hs and t0)")
            self._hs, self._t0 = self.hs, self.t0
            return
        row = sea_state(self.sea_state)
        self._hs = row.hs if self.hs is None else self.hs
        self._t0 = row.t0 if self.t0 is None else self.t0
        if self._t0 is None:
            self.fail("t0", f"is required for sea state {row.code} ({row.description}): "
                            f"the table gives no modal period for it")

    def setup(self):
        raos = destroyer() if self.rao == "destroyer" else _bare_wave()
        self.motion = ShipMotion(self._hs, self._t0, spectrum=self.spectrum, gamma=self.gamma,
                                 speed=self.speed, heading=self.heading, raos=raos,
                                 n_components=self.n_components, seed=self.seed)
        self.add_output("out", shape=(N_SIGNALS,),
                        doc="roll, pitch, yaw, heave, surge, sway; rates; accelerations",
                        unit="rad, m; /s; /s²")
        self.add_kernel("outputs", synthesised_motion, *self.motion.kernel_params(),
                        float(self.ramp_time))


class SeaStateFromTable(Block):
    """Recorded ship motion replayed from a CSV file: the 18 sea-state signals.

    File format (table.py): `time` plus the 6 displacements (rates and accelerations
    from a cubic spline) or all 18 signals; optional header, `#` comments.
    """

    @staticmethod
    def example():
        """A short recorded series shipped with the library, for the block reference."""
        import os
        return {"file": os.path.join(os.path.dirname(__file__), "sample_motion.csv")}

    file = Param(FilePath(), doc="CSV file of time and 6 or 18 signals (relative to the "
                                 "diagram file when loaded from one)")
    out_of_range = Param(Text(OUT_OF_RANGE), "error",
                         "outside the recorded time: error, or hold the end displacements")

    def check(self):
        try:
            self.table = ShipMotionTable.from_csv(self.file, out_of_range=self.out_of_range)
        except OSError as exc:
            self.fail("file", f"could not be read: {exc.strerror or exc}: {self.file!r}")
        except ValueError as exc:
            self.fail("file", f"is not a valid ship-motion table: {exc}")

    def setup(self):
        self.add_output("out", shape=(N_SIGNALS,),
                        doc="roll, pitch, yaw, heave, surge, sway; rates; accelerations",
                        unit="rad, m; /s; /s²")
        self.add_kernel("outputs", recorded_motion, *self.table.kernel_params())
