"""RotaryActuator: a vane actuator or hydraulic motor driving a revolute joint."""

from __future__ import annotations

import math

from blocksim import Block, Kernel, Number, Param, Text
from blocks._jit import jitable

from .chambers import (PressureBounds, chamber_crossings, chamber_pressures, chamber_rates,
                       pressure_1, pressure_2)
from .cylinder import smooth_friction


# ---- the kernels (block contract point 11); p = RotaryActuator._p ----------------------
@jitable
def rotary_volumes(theta, vane, dis, lo, hi, v01, v02):
    """(V1, V2) in m³ at shaft angle theta in rad (constant for a motor, vane False)."""
    if not vane:
        return v01, v02
    th = lo if theta < lo else (hi if theta > hi else theta)
    return v01 + dis * (th - lo), v02 + dis * (hi - th)


@jitable
def rotary_net_inflows(u, x, d, p, vane):
    """(n1, n2, V1, V2): net inflows in m³/s (what raises each pressure), volumes in m³."""
    dis, beta, lo, hi, v01, v02, ci, c, tc, inv_ws, pmin, pmax, eps = p
    q1, q2, theta, w = u
    p1, p2 = chamber_pressures(x, d, pmin, pmax)
    v1, v2 = rotary_volumes(theta, vane, dis, lo, hi, v01, v02)
    leak = ci * (p1 - p2)
    return q1 - dis * w - leak, q2 + dis * w + leak, v1, v2


def rotary_torque(t, u, x, d, p, vane):
    dis, beta, lo, hi, v01, v02, ci, c, tc, inv_ws, pmin, pmax, eps = p
    p1, p2 = chamber_pressures(x, d, pmin, pmax)
    return dis * (p1 - p2) - smooth_friction(u[3], c, tc, inv_ws)


def rotary_rates(t, u, x, d, p, vane):
    n1, n2, v1, v2 = rotary_net_inflows(u, x, d, p, vane)
    return chamber_rates(d, n1, n2, v1, v2, p[4], p[5], p[1])


def rotary_crossings(t, u, x, d, p, vane):
    n1, n2, _, _ = rotary_net_inflows(u, x, d, p, vane)
    return chamber_crossings(x, d, n1, n2, p[10], p[11], p[12])


class RotaryActuator(PressureBounds, Block):
    """Rotary actuator: chamber flows and shaft motion in, torque and pressures out.

    Chamber 1 turns the shaft positive. With displacement D:

        vane:  V1 = V01 + D·(θ − θmin),  V2 = V02 + D·(θmax − θ)   (θ clipped to the range)
        motor: V1 = V01,                 V2 = V02                  (continuous rotation)
        ṗ1 = β/V1·(Q1 − D·ω − Ci·(p1 − p2))
        ṗ2 = β/V2·(Q2 + D·ω + Ci·(p1 − p2))
        torque = D·(p1 − p2) − c·ω − Tc·tanh(ω/ωs)

    Pressures stay in [min_pressure, max_pressure]: at the floor a cavity opens
    (output `cavity`, m³), at the relief setting the excess is relieved
    (chambers.py). `torque` reads `omega` at the same instant; `theta` enters the
    volumes only.
    """

    example = {"displacement": 2.5e-4}   # HAT joint 1 (HAT_MODEL.md), for the block reference

    displacement = Param(Number(min=0, min_exclusive=True), doc="displacement D", unit="m³/rad")
    kind = Param(Text(("vane", "motor")), "vane",
                 "'vane': swept volumes depend on the angle; 'motor': constant volumes")
    angle_min = Param(Number(), -math.pi / 2, "angle at which chamber 1 is smallest (vane)",
                      unit="rad")
    angle_max = Param(Number(), math.pi / 2, "angle at which chamber 2 is smallest (vane)",
                      unit="rad")
    dead_volume_1 = Param(Number(min=0, min_exclusive=True), 5e-5,
                          "chamber-1 volume at angle_min (hoses included) V01", unit="m³")
    dead_volume_2 = Param(Number(min=0, min_exclusive=True), 5e-5,
                          "chamber-2 volume at angle_max (hoses included) V02", unit="m³")
    bulk_modulus = Param(Number(min=0, min_exclusive=True), 1e9,
                         "effective bulk modulus β of oil, hoses and entrained air", unit="Pa")
    leakage = Param(Number(min=0), 0.0, "cross-port leakage conductance Ci", unit="m³/(s·Pa)")
    viscous_friction = Param(Number(min=0), 0.0, "viscous friction coefficient c",
                             unit="N·m·s/rad")
    coulomb_friction = Param(Number(min=0), 0.0, "Coulomb friction torque Tc", unit="N·m")
    coulomb_velocity = Param(Number(min=0, min_exclusive=True), 0.01,
                             "speed scale ωs of the tanh-smoothed Coulomb friction", unit="rad/s")
    min_pressure = Param(Number(), 0.0, "cavitation floor of both chambers", unit="Pa")
    max_pressure = Param(Number(), 25e6, "relief setting (upper bound) of both chambers",
                         unit="Pa")
    p1_0 = Param(Number(), 0.0, "initial chamber-1 pressure", unit="Pa")
    p2_0 = Param(Number(), 0.0, "initial chamber-2 pressure", unit="Pa")

    def check(self):
        if self.kind == "vane" and self.angle_max <= self.angle_min:
            self.fail("angle_max", f"must exceed angle_min ({self.angle_min:g} rad), "
                                   f"got {self.angle_max:g} rad")
        self._check_bounds()

    def setup(self):
        self._d, self._beta = self.displacement, self.bulk_modulus
        self._vane = self.kind == "vane"
        self._lo, self._hi = self.angle_min, self.angle_max
        self._v01, self._v02 = self.dead_volume_1, self.dead_volume_2
        self._ci, self._c = self.leakage, self.viscous_friction
        self._tc, self._inv_ws = self.coulomb_friction, 1.0 / self.coulomb_velocity
        self.add_input("Q1", (), doc="flow into chamber 1", unit="m³/s")
        self.add_input("Q2", (), doc="flow into chamber 2", unit="m³/s")
        self.add_input("theta", (), doc="shaft angle", unit="rad")
        self.add_input("omega", (), doc="shaft speed", unit="rad/s")
        self.add_output("torque", (), feedthrough=["omega"], doc="torque on the shaft", unit="N·m")
        bounds = (self.min_pressure, self.max_pressure)
        self.add_output("p1", (), feedthrough=False, calc=Kernel(pressure_1, *bounds),
                        doc="chamber-1 pressure", unit="Pa")
        self.add_output("p2", (), feedthrough=False, calc=Kernel(pressure_2, *bounds),
                        doc="chamber-2 pressure", unit="Pa")
        self.add_continuous_state([self.p1_0, self.p2_0], shape=(2,))
        self._setup_bounds(self._v01, self._v02)
        # every parameter the kernels read, in the order they unpack it
        self._p = (self._d, self._beta, self._lo, self._hi, self._v01, self._v02, self._ci,
                   self._c, self._tc, self._inv_ws, self._pmin, self._pmax, self._eps)
        self.add_kernel("outputs", rotary_torque, self._p, self._vane)
        self.add_kernel("derivatives", rotary_rates, self._p, self._vane)
        self.add_kernel("zero_crossings", rotary_crossings, self._p, self._vane)

    def friction(self, w: float) -> float:
        """Friction torque in N·m at speed w in rad/s (opposes w)."""
        return smooth_friction(w, self._c, self._tc, self._inv_ws)

    def volumes(self, theta: float) -> tuple[float, float]:
        """(V1, V2) in m³ at shaft angle theta in rad."""
        return rotary_volumes(theta, self._vane, self._d, self._lo, self._hi, self._v01,
                              self._v02)

    def net_inflows(self, u, x, d):
        """(n1, n2, V1, V2): net inflows in m³/s (what raises each pressure) and volumes in m³."""
        return rotary_net_inflows(u, x, d, self._p, self._vane)
