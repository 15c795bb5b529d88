"""Two fluid chambers with bounded pressures, shared by the cylinder and the rotary actuator.

Each chamber's pressure obeys ṗ = β/V·(net inflow). Pressures are held inside
[min_pressure, max_pressure] the way Simulink's limited Integrator holds its state:

* at min_pressure (cavitation floor: 0 Pa, or the vapour pressure) a chamber that
  is still being emptied stays at the floor (ṗ = 0) — the cavity's volume is not
  tracked, so refilling raises the pressure at once;
* at max_pressure (an ideal relief valve to tank) a chamber that is still being
  filled stays at the setting (ṗ = 0): the excess flow is relieved.

A zero crossing locates each hit and the event clamps the state onto the bound, so
the bounds hold in any operating condition and with any solver; between hits the
equations are exactly the smooth ones (no events at all in normal operation).
"""

from __future__ import annotations


class PressureBounds:
    """Mixin: `_check_bounds()` in check, `_setup_bounds()` in setup, `_bounded(p, rate)`
    in derivatives. The block declares min_pressure, max_pressure, p1_0 and p2_0."""

    def _check_bounds(self):
        if self.max_pressure <= self.min_pressure:
            self.fail("max_pressure", f"must exceed min_pressure ({self.min_pressure:g} Pa), "
                                      f"got {self.max_pressure:g} Pa")
        for name in ("p1_0", "p2_0"):
            value = getattr(self, name)
            if not self.min_pressure <= value <= self.max_pressure:
                self.fail(name, f"must lie within [min_pressure, max_pressure] = "
                                f"[{self.min_pressure:g}, {self.max_pressure:g}] Pa, got {value:g} Pa")

    def _setup_bounds(self):
        self._pmin, self._pmax = self.min_pressure, self.max_pressure
        self.add_zero_crossings(4, ["rising", "rising", "falling", "falling"])

    def _bounded(self, p, rate):
        if rate > 0.0:
            return 0.0 if p >= self._pmax else rate
        return 0.0 if p <= self._pmin else rate

    def zero_crossings(self, t, u, x, d):
        p1, p2 = float(x[0]), float(x[1])
        return (p1 - self._pmax, p2 - self._pmax, p1 - self._pmin, p2 - self._pmin)

    def event(self, t, u, x, d, fired):
        """Clamp the chamber that hit a bound; a chamber within a hair of a bound at the
        same instant is clamped too (else a stiff solver restarts a femtosecond before
        its crossing and cannot step over it)."""
        hair = 1e-7 * (self._pmax - self._pmin)
        p = [float(x[0]), float(x[1])]
        for k in (0, 1):
            if fired[k] or p[k] > self._pmax - hair:
                p[k] = self._pmax
            elif fired[k + 2] or p[k] < self._pmin + hair:
                p[k] = self._pmin
        return p, None
