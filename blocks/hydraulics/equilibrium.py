"""Consistent initial conditions: the pressures and coil current that hold a static load.

At rest (v = 0, ṗ = 0) the actuator's equations leave

    Q1(u, p1, p2) = Ci·(p1 − p2)        (the valve feeds the cross-port leak ...)
    Q2(u, p1, p2) = −Ci·(p1 − p2)       (... and takes it back to tank)
    p1·A1 − p2·A2 = F                   (cylinder; D·(p1 − p2) = τ for a rotary actuator)

three equations in p1, p2 and the spool position u, solved with scipy.optimize.root
on the valve's own orifice equations. With leakage the spool must stay slightly open,
so the holding current u·i_rated is not zero. Without any leakage (Ci = 0, a critically
centred valve without edge leakage) the equations are degenerate at u = 0; the helper
then returns their limit for a vanishing leak, in which the valve's flow balance still
fixes the pressures (for the square-root law, Ps − p1 = p2 − Pr), with zero current.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from blocksim import ParameterError

from .cylinder import HydraulicCylinder
from .linkage import CylinderLinkage
from .rotary import RotaryActuator
from .servo_valve import ServoValve


@dataclass(frozen=True)
class Equilibrium:
    """A static operating point: pressures (Pa), spool (1), current (A), leak flow (m³/s),
    actuator force (N, cylinder) or torque (N·m, rotary)."""
    p1: float
    p2: float
    spool: float
    current: float
    leak_flow: float
    load: float


def hydraulic_equilibrium(valve: ServoValve, actuator, load: float, *,
                          linkage: CylinderLinkage | None = None, theta: float | None = None,
                          supply_pressure: float | None = None,
                          return_pressure: float | None = None) -> Equilibrium:
    """Hold `load` at rest: cylinder force (N), or joint torque (N·m) through `linkage` at
    joint angle `theta` (rad), or rotary-actuator torque (N·m).

    Ps and Pr default to the valve's parameters (give them for a valve with
    pressure_inputs). Raises ParameterError when the load exceeds the stall load.
    """
    if not isinstance(valve, ServoValve):
        raise ParameterError(f"hydraulic_equilibrium: 'valve' must be a ServoValve, "
                             f"got {type(valve).__name__}")
    ps = valve.supply_pressure if supply_pressure is None else float(supply_pressure)
    pr = valve.return_pressure if return_pressure is None else float(return_pressure)
    if isinstance(actuator, HydraulicCylinder):
        a1, a2 = actuator.cap_area, actuator.rod_side_area
        force = float(load)
        if linkage is not None:
            if theta is None:
                raise ParameterError("hydraulic_equilibrium: 'theta' (rad) is needed with a "
                                     "linkage")
            force = float(load) / linkage.arm(float(theta))
    elif isinstance(actuator, RotaryActuator):
        if linkage is not None:
            raise ParameterError("hydraulic_equilibrium: a RotaryActuator takes no linkage")
        a1 = a2 = actuator.displacement
        force = float(load)
    else:
        raise ParameterError(f"hydraulic_equilibrium: 'actuator' must be a HydraulicCylinder or "
                             f"a RotaryActuator, got {type(actuator).__name__}")
    stall = (ps * a1 - pr * a2, pr * a1 - ps * a2)
    if not stall[1] < force < stall[0]:
        raise ParameterError(f"hydraulic_equilibrium: load needs an actuator force of {force:.6g} "
                             f"(N or N·m), outside what Ps = {ps:g} Pa and Pr = {pr:g} Pa can "
                             f"hold: ({stall[1]:.6g}, {stall[0]:.6g})")
    ci = actuator.leakage

    def pressures(s):           # p1 + p2 = s with the force balance
        p1 = (force + a2 * s) / (a1 + a2)
        return p1, s - p1

    from scipy.optimize import brentq, root

    overlap = max(0.0, -valve.underlap)      # spool travel before an edge opens
    leakless = ci == 0.0 and valve.leakage == 0.0 and valve.underlap <= 0.0
    if leakless:
        # limit of a vanishing leak: the flows per unit spool opening balance, Q1 + Q2 = 0
        p1, p2 = pressures(ps + pr)
        sign = 1.0 if p1 >= p2 else -1.0
        eps = (overlap + 1e-9) * sign

        def balance(s):
            q1, q2, _, _ = valve.port_flows(eps, *pressures(s), ps, pr)
            return (q1 + q2) / 1e-9
        s = brentq(balance, 2 * pr, 2 * ps, xtol=1e-9 * ps)
        p1, p2 = pressures(s)
        return Equilibrium(p1, p2, 0.0, 0.0, 0.0, force)

    scale_q = valve.flow_gain * math.sqrt(ps)

    def residual(z):
        p1, p2, u = z[0] * ps, z[1] * ps, z[2]
        q1, q2, _, _ = valve.port_flows(u, p1, p2, ps, pr)
        leak = ci * (p1 - p2)
        return [(q1 - leak) / scale_q, (q2 + leak) / scale_q,
                (p1 * a1 - p2 * a2 - force) / (a1 * ps)]

    p1, p2 = pressures(ps + pr)
    drop = (ps - p1) if p1 >= p2 else (p1 - pr)
    u0 = ci * (p1 - p2) / (valve.flow_gain * math.sqrt(max(drop, 1.0)))
    u0 += math.copysign(overlap, u0)
    sol = root(residual, [p1 / ps, p2 / ps, u0], method="hybr", options={"xtol": 1e-13})
    if not sol.success or np.max(np.abs(residual(sol.x))) > 1e-9:
        raise ParameterError(f"hydraulic_equilibrium: no static equilibrium found for load "
                             f"{load:g} ({sol.message})")
    p1, p2, u = float(sol.x[0] * ps), float(sol.x[1] * ps), float(sol.x[2])
    if abs(u) >= 1.0:
        raise ParameterError(f"hydraulic_equilibrium: holding the load needs the valve "
                             f"{abs(u):.3g} × fully open: the leak exceeds the valve")
    return Equilibrium(p1, p2, u, u * valve.rated_current, ci * (p1 - p2), force)
