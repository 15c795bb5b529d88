"""HydraulicCylinder: an asymmetric (single-rod) double-acting cylinder with compressible oil."""

from __future__ import annotations

import math

from blocksim import Block, Kernel, Number, Param
from blocks._jit import jitable

from .chambers import (PressureBounds, chamber_crossings, chamber_pressures, chamber_rates,
                       pressure_1, pressure_2)


def cylinder_areas(bore: float, rod: float) -> tuple[float, float]:
    """(cap area A1, annulus area A2) in m² of a cylinder of bore and rod diameters in m."""
    a1 = math.pi / 4.0 * bore ** 2
    return a1, a1 - math.pi / 4.0 * rod ** 2


@jitable
def smooth_friction(v, c, fc, inv_vs):
    """Viscous plus tanh-smoothed Coulomb friction c·v + Fc·tanh(v/vs) (opposes v)."""
    f = c * v
    if fc != 0.0:
        f += fc * math.tanh(v * inv_vs)
    return f


# ---- the kernels (block contract point 11); p = HydraulicCylinder._p -------------------
@jitable
def cylinder_volumes(pos, a1, a2, s, v01, v02):
    """(V1, V2) in m³ at piston position pos in m (clipped to the stroke s)."""
    pos = 0.0 if pos < 0.0 else (s if pos > s else pos)
    return v01 + a1 * pos, v02 + a2 * (s - pos)


@jitable
def cylinder_net_inflows(u, x, d, p):
    """(n1, n2, V1, V2): net inflows in m³/s (what raises each pressure), volumes in m³."""
    a1, a2, s, v01, v02, beta, ci, c, fc, inv_vs, pmin, pmax, eps = p
    q1, q2, pos, vel = u
    p1, p2 = chamber_pressures(x, d, pmin, pmax)
    v1, v2 = cylinder_volumes(pos, a1, a2, s, v01, v02)
    leak = ci * (p1 - p2)
    return q1 - a1 * vel - leak, q2 + a2 * vel + leak, v1, v2


def cylinder_force(t, u, x, d, p):
    a1, a2, s, v01, v02, beta, ci, c, fc, inv_vs, pmin, pmax, eps = p
    p1, p2 = chamber_pressures(x, d, pmin, pmax)
    return p1 * a1 - p2 * a2 - smooth_friction(u[3], c, fc, inv_vs)


def cylinder_rates(t, u, x, d, p):
    n1, n2, v1, v2 = cylinder_net_inflows(u, x, d, p)
    return chamber_rates(d, n1, n2, v1, v2, p[3], p[4], p[5])


def cylinder_crossings(t, u, x, d, p):
    n1, n2, _, _ = cylinder_net_inflows(u, x, d, p)
    return chamber_crossings(x, d, n1, n2, p[10], p[11], p[12])


class HydraulicCylinder(PressureBounds, Block):
    """Single-rod cylinder: chamber flows and piston motion in, force and pressures out.

    x = 0 is fully retracted, x = stroke fully extended; chamber 1 is the cap side
    (area A1, pushes the piston out), chamber 2 the rod side (annulus A2).

        V1 = V01 + A1·x                 V2 = V02 + A2·(S − x)
        ṗ1 = β/V1·(Q1 − A1·v − Ci·(p1 − p2))
        ṗ2 = β/V2·(Q2 + A2·v + Ci·(p1 − p2))
        force = p1·A1 − p2·A2 − c·v − Fc·tanh(v/vs)

    Pressures stay in [min_pressure, max_pressure]: a chamber drained to the floor
    opens a cavity (output `cavity`, m³) that the oil refills before the pressure
    rises again, one filled to the relief setting relieves the excess (chambers.py).
    x is clipped to [0, S] inside the volumes (end stops belong to the mechanics).
    `force` reads `v` at the same instant; p1, p2 and cavity come from the states.
    """

    # bore 63.5 mm, rod 35 mm, stroke 0.32 m (HAT_MODEL.md), for the block reference
    example = {"cap_area": 3.167e-3, "rod_side_area": 2.205e-3, "stroke": 0.32}

    cap_area = Param(Number(min=0, min_exclusive=True), doc="piston (cap-side) area A1", unit="m²")
    rod_side_area = Param(Number(min=0, min_exclusive=True),
                          doc="annulus (rod-side) area A2 = A1 − rod area", unit="m²")
    stroke = Param(Number(min=0, min_exclusive=True), doc="stroke S", unit="m")
    dead_volume_cap = Param(Number(min=0, min_exclusive=True), 1e-4,
                            "cap-side volume at x = 0 (hoses included) V01", unit="m³")
    dead_volume_rod = Param(Number(min=0, min_exclusive=True), 1e-4,
                            "rod-side volume at x = S (hoses included) V02", unit="m³")
    bulk_modulus = Param(Number(min=0, min_exclusive=True), 1e9,
                         "effective bulk modulus β of oil, hoses and entrained air", unit="Pa")
    leakage = Param(Number(min=0), 0.0, "cross-port (piston seal) leakage conductance Ci",
                    unit="m³/(s·Pa)")
    viscous_friction = Param(Number(min=0), 0.0, "viscous friction coefficient c", unit="N·s/m")
    coulomb_friction = Param(Number(min=0), 0.0, "Coulomb friction force Fc", unit="N")
    coulomb_velocity = Param(Number(min=0, min_exclusive=True), 0.01,
                             "velocity scale vs of the tanh-smoothed Coulomb friction", unit="m/s")
    min_pressure = Param(Number(), 0.0, "cavitation floor of both chambers", unit="Pa")
    max_pressure = Param(Number(), 25e6, "relief setting (upper bound) of both chambers",
                         unit="Pa")
    p1_0 = Param(Number(), 0.0, "initial cap-side pressure", unit="Pa")
    p2_0 = Param(Number(), 0.0, "initial rod-side pressure", unit="Pa")

    def check(self):
        if self.rod_side_area >= self.cap_area:
            self.fail("rod_side_area", f"must be smaller than cap_area ({self.cap_area:g} m²), "
                                       f"got {self.rod_side_area:g} m²")
        self._check_bounds()

    def setup(self):
        self._a1, self._a2, self._s = self.cap_area, self.rod_side_area, self.stroke
        self._v01, self._v02 = self.dead_volume_cap, self.dead_volume_rod
        self._beta = self.bulk_modulus
        self._ci, self._c = self.leakage, self.viscous_friction
        self._fc, self._inv_vs = self.coulomb_friction, 1.0 / self.coulomb_velocity
        self.add_input("Q1", (), doc="flow into the cap side", unit="m³/s")
        self.add_input("Q2", (), doc="flow into the rod side", unit="m³/s")
        self.add_input("x", (), doc="piston position from fully retracted", unit="m")
        self.add_input("v", (), doc="piston velocity (positive extending)", unit="m/s")
        self.add_output("force", (), feedthrough=["v"], doc="force on the rod, positive extending",
                        unit="N")
        bounds = (self.min_pressure, self.max_pressure)
        self.add_output("p1", (), feedthrough=False, calc=Kernel(pressure_1, *bounds),
                        doc="cap-side pressure", unit="Pa")
        self.add_output("p2", (), feedthrough=False, calc=Kernel(pressure_2, *bounds),
                        doc="rod-side pressure", unit="Pa")
        self.add_continuous_state([self.p1_0, self.p2_0], shape=(2,))
        self._setup_bounds(self._v01, self._v02)
        # every parameter the kernels read, in the order they unpack it
        self._p = (self._a1, self._a2, self._s, self._v01, self._v02, self._beta, self._ci,
                   self._c, self._fc, self._inv_vs, self._pmin, self._pmax, self._eps)
        self.add_kernel("outputs", cylinder_force, self._p)
        self.add_kernel("derivatives", cylinder_rates, self._p)
        self.add_kernel("zero_crossings", cylinder_crossings, self._p)

    def friction(self, v: float) -> float:
        """Friction force in N at velocity v in m/s (opposes v)."""
        return smooth_friction(v, self._c, self._fc, self._inv_vs)

    def volumes(self, x: float) -> tuple[float, float]:
        """(V1, V2) in m³ at piston position x in m (clipped to the stroke)."""
        return cylinder_volumes(x, self._a1, self._a2, self._s, self._v01, self._v02)

    def net_inflows(self, u, x, d):
        """(n1, n2, V1, V2): net inflows in m³/s (what raises each pressure) and volumes in m³."""
        return cylinder_net_inflows(u, x, d, self._p)
