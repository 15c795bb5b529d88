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

from blocksim import Kernel
from blocks._jit import jitable

FREE, FLOOR, RELIEF = 0.0, 1.0, 2.0
_DIRECTIONS = ["falling"] * 2 + ["rising"] * 2 + ["rising"] * 2 + ["falling"] * 2


# ---- the chambers' equations, shared by the blocks' kernels (contract point 11) ----------
@jitable
def chamber_pressures(x, d, pmin, pmax):
    """(p1, p2) in Pa from the state x and the modes d, bounds pmin, pmax in Pa."""
    m1, m2 = d[0], d[1]
    p1 = pmin if m1 == FLOOR else (pmax if m1 == RELIEF else float(x[0]))
    p2 = pmin if m2 == FLOOR else (pmax if m2 == RELIEF else float(x[1]))
    return p1, p2


@jitable
def chamber_rates(d, n1, n2, v1, v2, v01, v02, beta):
    """(ṗ1, ṗ2) in Pa/s (the state's rates) from the net inflows n (m³/s), the volumes V
    and dead volumes V0 (m³) and the bulk modulus β (Pa)."""
    return _rate(d[0], n1, v1, v01, beta), _rate(d[1], n2, v2, v02, beta)


@jitable
def _rate(mode, net, volume, v0, beta):
    if mode == FREE:
        return beta / volume * net
    if mode == FLOOR:          # the state tracks −β·Vc/V0: dVc/dt = −net
        return beta / v0 * net
    return 0.0                 # RELIEF: the excess is relieved


@jitable
def chamber_crossings(x, d, n1, n2, pmin, pmax, eps):
    """The 8 switching signals (module docstring): enter FLOOR, leave FLOOR, enter RELIEF,
    leave RELIEF, each for chamber 1 then 2; hysteresis eps in Pa."""
    a1, b1, c1, e1 = _crossings(float(x[0]), d[0], n1, pmin, pmax, eps)
    a2, b2, c2, e2 = _crossings(float(x[1]), d[1], n2, pmin, pmax, eps)
    return a1, a2, b1, b2, c1, c2, e1, e2


@jitable
def _crossings(xk, mode, net, pmin, pmax, eps):
    side = -1.0 if mode == FLOOR else 1.0      # where a switched-off signal waits
    enter_floor = xk - (pmin - eps) if mode == FREE else side           # falling
    leave_floor = xk - (pmin + eps) if mode == FLOOR else 1.0           # rising
    enter_relief = xk - (pmax + eps) if mode == FREE else side          # rising
    leave_relief = net if mode == RELIEF else -1.0                      # falling
    return enter_floor, leave_floor, enter_relief, leave_relief


@jitable
def chamber_cavities(x, d, pmin, v01, v02, beta):
    """(Vc1, Vc2) in m³: the cavities of chambers at the floor, else 0."""
    c1 = v01 / beta * (pmin - float(x[0])) if d[0] == FLOOR else 0.0
    c2 = v02 / beta * (pmin - float(x[1])) if d[1] == FLOOR else 0.0
    return c1, c2


def cavity_output(t, u, x, d, pmin, v01, v02, beta):
    return chamber_cavities(x, d, pmin, v01, v02, beta)


def pressure_1(t, u, x, d, pmin, pmax):
    return chamber_pressures(x, d, pmin, pmax)[0]


def pressure_2(t, u, x, d, pmin, pmax):
    return chamber_pressures(x, d, pmin, pmax)[1]


class PressureBounds:
    """Mixin: `_check_bounds()` in check, `_setup_bounds(v01, v02)` in setup; the block
    implements `net_inflows(u, x, d) -> (n1, n2, V1, V2)` (m³/s, m³) for its events,
    declares its derivatives and zero crossings as kernels over the functions above, and
    calls `pressures(x, d)`. The block declares min_pressure, max_pressure, p1_0, p2_0."""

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
        self.add_output("cavity", (2,), feedthrough=False,
                        calc=Kernel(cavity_output, self._pmin, v01, v02, self.bulk_modulus),
                        doc="cavity volume of each chamber (nonzero only at the floor)",
                        unit="m³")

    # ---- what the block reads ---------------------------------------------------------
    def pressures(self, x, d) -> tuple[float, float]:
        """(p1, p2) in Pa from the state and the modes."""
        return chamber_pressures(x, d, self._pmin, self._pmax)

    def cavity_volumes(self, x, d) -> tuple[float, float]:
        """(Vc1, Vc2) in m³: the cavities of chambers at the floor, else 0."""
        return chamber_cavities(x, d, self._pmin, self._v0[0], self._v0[1], self.bulk_modulus)

    # ---- the mode switches ------------------------------------------------------------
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
