"""Two fluid chambers with bounded pressures, shared by the cylinder and the rotary actuator.

Each chamber is in one of three modes, a work state changed only by `event`:

* FREE: ṗ = β/V·n, n the chamber's net inflow (valve flow − volume growth − leak);
* FLOOR (cavitating, at min_pressure: 0 Pa or the vapour pressure): p = min_pressure
  and a cavity of volume Vc opens and closes with the flow, dVc/dt = −n, so the oil
  balance holds across an episode. The state then holds min_pressure − β·Vc/V0 (V0
  the chamber's dead volume), a pressure-like number;
* RELIEF (an ideal relief valve to tank at max_pressure): p = max_pressure, ṗ = 0,
  the excess inflow n > 0 is relieved.

Zero crossings switch the modes, each signal live only in the mode it leaves:
FREE → FLOOR when p falls to the floor, FLOOR → FREE when the cavity has closed
(the state rises back to the floor), FREE → RELIEF when p rises to the setting,
RELIEF → FREE when n turns negative. The first three sit ε = 1e-9 of the pressure
range beyond their bound: a hysteresis that also catches a chamber starting on it.
At each switch the state is re-expressed so that the oil, (V − Vc)·exp(p/β), is
carried across exactly. In the other modes a signal holds ±1, on the side from
which no switch pushes it across zero in its direction (no spurious events).
Between switches the equations are exactly the smooth ones; in normal operation no
event fires at all. This is a mode in the hybrid-automaton sense, kept in this one
file so that it can move onto an engine modes API unchanged.
"""

from __future__ import annotations

import math

FREE, FLOOR, RELIEF = 0.0, 1.0, 2.0
_DIRECTIONS = ["falling"] * 2 + ["rising"] * 2 + ["rising"] * 2 + ["falling"] * 2


class PressureBounds:
    """Mixin: `_check_bounds()` in check, `_setup_bounds(v01, v02)` in setup; the block
    implements `net_inflows(u, x, d) -> (n1, n2, V1, V2)` (m³/s, m³) and calls
    `_pressure_rates(u, x, d)` in derivatives and `pressures(x, d)` for its outputs.
    The block declares min_pressure, max_pressure, p1_0 and p2_0."""

    def _check_bounds(self):
        if self.max_pressure <= self.min_pressure:
            self.fail("max_pressure", f"must exceed min_pressure ({self.min_pressure:g} Pa), "
                                      f"got {self.max_pressure:g} Pa")
        for name in ("p1_0", "p2_0"):
            value = getattr(self, name)
            if not self.min_pressure <= value <= self.max_pressure:
                self.fail(name, f"must lie within [min_pressure, max_pressure] = "
                                f"[{self.min_pressure:g}, {self.max_pressure:g}] Pa, "
                                f"got {value:g} Pa")

    def _setup_bounds(self, v01: float, v02: float):
        self._pmin, self._pmax = self.min_pressure, self.max_pressure
        # the switches sit this far beyond the bounds, so that a chamber starting on a
        # bound switches too (the engine ignores a signal leaving 0 in the first step);
        # the cavity (or relieved oil) this implies is ε·V/β, 2.5e-14 m³ at the defaults
        self._eps = 1e-9 * (self._pmax - self._pmin)
        self._v0 = (v01, v02)
        self.add_discrete_state([FREE, FREE], shape=(2,))
        self.add_zero_crossings(8, _DIRECTIONS)
        self.add_output("cavity", (2,), feedthrough=False, calc=self._cavity_output,
                        doc="cavity volume of each chamber (nonzero only at the floor)",
                        unit="m³")

    # ---- what the block reads ---------------------------------------------------------
    def pressures(self, x, d) -> tuple[float, float]:
        """(p1, p2) in Pa from the state and the modes."""
        return self._pressure(0, x, d), self._pressure(1, x, d)

    def cavity_volumes(self, x, d) -> tuple[float, float]:
        """(Vc1, Vc2) in m³: the cavities of chambers at the floor, else 0."""
        return tuple(self._beta_inv_v0(k) * (self._pmin - float(x[k])) if d[k] == FLOOR
                     else 0.0 for k in (0, 1))

    def _pressure(self, k, x, d):
        mode = d[k]
        if mode == FLOOR:
            return self._pmin
        if mode == RELIEF:
            return self._pmax
        return float(x[k])

    def _beta_inv_v0(self, k):
        return self._v0[k] / self.bulk_modulus

    def _cavity_output(self, t, u, x, d):
        return self.cavity_volumes(x, d)

    def _pressure_rates(self, u, x, d):
        n1, n2, v1, v2 = self.net_inflows(u, x, d)
        return self._rate(0, n1, v1, d), self._rate(1, n2, v2, d)

    def _rate(self, k, net, volume, d):
        mode = d[k]
        if mode == FREE:
            return self.bulk_modulus / volume * net
        if mode == FLOOR:          # the state tracks −β·Vc/V0: dVc/dt = −net
            return self.bulk_modulus / self._v0[k] * net
        return 0.0                 # RELIEF: the excess is relieved

    # ---- the mode switches ------------------------------------------------------------
    def zero_crossings(self, t, u, x, d):
        n1, n2, _, _ = self.net_inflows(u, x, d)
        nets = (n1, n2)
        g = [0.0] * 8
        for k in (0, 1):
            xk, mode = float(x[k]), d[k]
            side = -1.0 if mode == FLOOR else 1.0      # where a switched-off signal waits
            lo, hi = self._pmin - self._eps, self._pmax + self._eps
            g[k] = xk - lo if mode == FREE else side                # enter FLOOR (falling)
            g[2 + k] = xk - (self._pmin + self._eps) if mode == FLOOR else 1.0   # leave FLOOR
            g[4 + k] = xk - hi if mode == FREE else side            # enter RELIEF (rising)
            g[6 + k] = nets[k] if mode == RELIEF else -1.0          # leave RELIEF (falling)
        return g

    def event(self, t, u, x, d, fired):
        """Switch the modes whose signals fired, carrying the oil across: the state is
        re-expressed so that (V − Vc)·exp(p/β) is the same on both sides. A free chamber
        within a hair of a bound and heading for it switches at the same instant (else a
        stiff solver restarts a femtosecond before its crossing and cannot step over
        it); that moves at most 1e-7 of the pressure range, far below the solver's
        tolerance."""
        hair = 1e-7 * (self._pmax - self._pmin)
        n1, n2, v1, v2 = self.net_inflows(u, x, d)
        nets, volumes = (n1, n2), (v1, v2)
        x_new, d_new = [float(x[0]), float(x[1])], [d[0], d[1]]
        for k in (0, 1):
            xk, mode = x_new[k], d[k]
            if mode == FREE:
                if fired[k] or (xk < self._pmin + hair and nets[k] < 0.0):
                    d_new[k] = FLOOR
                    x_new[k] = self._pmin if xk > self._pmin else self._to_cavity(k, xk, volumes[k])
                elif fired[4 + k] or (xk > self._pmax - hair and nets[k] > 0.0):
                    d_new[k], x_new[k] = RELIEF, self._pmax
            elif mode == FLOOR and fired[2 + k]:
                d_new[k], x_new[k] = FREE, self._to_pressure(k, xk, volumes[k])
            elif mode == RELIEF and fired[6 + k]:
                d_new[k], x_new[k] = FREE, self._pmax
        return x_new, d_new

    def _to_cavity(self, k, p, volume):
        """The floor state holding the oil of a free chamber at p (just below the floor):
        (V − Vc)·exp(p_min/β) = V·exp(p/β)."""
        beta = self.bulk_modulus
        cavity = -volume * math.expm1((p - self._pmin) / beta)
        return self._pmin - beta * cavity / self._v0[k]

    def _to_pressure(self, k, state, volume):
        """The free pressure holding the oil of a floor state (a cavity just closed)."""
        beta = self.bulk_modulus
        cavity = self._v0[k] * (self._pmin - state) / beta
        return self._pmin + beta * math.log1p(-cavity / volume)
