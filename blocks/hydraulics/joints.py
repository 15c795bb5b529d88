"""Assembled hydraulic joints for reuse: factory functions returning a `Subsystem`.

Both joints export the same ports, so a manipulator diagram can treat them alike:
inputs `current` (A), `theta` (rad), `theta_dot` (rad/s); outputs `torque` (N·m) and,
for logging, `p1`, `p2` (Pa) and `spool` (normalised).
"""

from __future__ import annotations

from blocksim import ParameterError, Subsystem

from .cylinder import HydraulicCylinder
from .equilibrium import hydraulic_equilibrium
from .linkage import CylinderLinkage
from .rotary import RotaryActuator
from .servo_valve import ServoValve


def cylinder_joint(valve: dict | None = None, cylinder: dict | None = None,
                   linkage: dict | None = None, hold_torque: float | None = None,
                   theta0: float | None = None, name: str = "cylinder_joint") -> Subsystem:
    """CylinderJoint: ServoValve 'valve' → HydraulicCylinder 'cylinder' → CylinderLinkage
    'linkage' ("theta to L"), as a Subsystem.

    valve, cylinder, linkage: the blocks' parameters by name (listed below with units).
    hold_torque (N·m) with theta0 (rad): start at rest holding this joint torque — the
    valve's spool_0 and the cylinder's p1_0, p2_0 are set from hydraulic_equilibrium();
    the result is kept as the subsystem's `equilibrium` (its `current` is the coil current
    a controller must supply to hold the load).
    """
    valve_block = ServoValve(**(valve or {}))
    cyl_block = HydraulicCylinder(**(cylinder or {}))
    link_block = CylinderLinkage(**(linkage or {}))
    eq = None
    if hold_torque is not None:
        if theta0 is None:
            raise ParameterError("cylinder_joint: 'theta0' (rad) is needed with 'hold_torque'")
        eq = hydraulic_equilibrium(valve_block, cyl_block, hold_torque, linkage=link_block,
                                   theta=theta0)
        valve_block = valve_block.with_params(spool_0=eq.spool)
        cyl_block = cyl_block.with_params(p1_0=eq.p1, p2_0=eq.p2)
    sub = Subsystem(name, "servo valve, asymmetric cylinder and theta-to-L linkage")
    sub.add("valve", valve_block)
    sub.add("cylinder", cyl_block)
    sub.add("linkage", link_block)
    _valve_to_chambers(sub, "cylinder")
    sub.connect("linkage.x", "cylinder.x")
    sub.connect("linkage.v", "cylinder.v")
    sub.connect("cylinder.force", "linkage.force")
    _export(sub, "linkage.theta", "linkage.theta_dot", "linkage.torque", "cylinder")
    sub.equilibrium = eq
    return sub


def rotary_joint(valve: dict | None = None, actuator: dict | None = None,
                 hold_torque: float | None = None, name: str = "rotary_joint") -> Subsystem:
    """RotaryJoint: ServoValve 'valve' → RotaryActuator 'actuator', as a Subsystem.

    valve, actuator: the blocks' parameters by name (listed below with units).
    hold_torque (N·m): start at rest holding this torque (see cylinder_joint); the
    result is kept as the subsystem's `equilibrium`.
    """
    valve_block = ServoValve(**(valve or {}))
    act_block = RotaryActuator(**(actuator or {}))
    eq = None
    if hold_torque is not None:
        eq = hydraulic_equilibrium(valve_block, act_block, hold_torque)
        valve_block = valve_block.with_params(spool_0=eq.spool)
        act_block = act_block.with_params(p1_0=eq.p1, p2_0=eq.p2)
    sub = Subsystem(name, "servo valve and rotary actuator")
    sub.add("valve", valve_block)
    sub.add("actuator", act_block)
    _valve_to_chambers(sub, "actuator")
    _export(sub, "actuator.theta", "actuator.omega", "actuator.torque", "actuator")
    sub.equilibrium = eq
    return sub


def _valve_to_chambers(sub, chambers):
    """The valve feeds the chambers' flows and reads their pressures."""
    for k in ("1", "2"):
        sub.connect(f"valve.Q{k}", f"{chambers}.Q{k}")
        sub.connect(f"{chambers}.p{k}", f"valve.p{k}")


def _export(sub, theta, theta_dot, torque, chambers):
    sub.add_input("current", "valve.i")
    sub.add_input("theta", theta)
    sub.add_input("theta_dot", theta_dot)
    sub.add_output("torque", torque)
    sub.add_output("p1", f"{chambers}.p1")
    sub.add_output("p2", f"{chambers}.p2")
    sub.add_output("spool", "valve.spool")


def _parameter_list(*classes) -> str:
    lines = []
    for label, cls in classes:
        lines.append(f"\n    {label} ({cls.__name__}):")
        lines += [f"        {p.describe()}" for p in cls.parameter_specs().values()]
    return "\n".join(lines) + "\n"


cylinder_joint.__doc__ += _parameter_list(("valve", ServoValve), ("cylinder", HydraulicCylinder),
                                          ("linkage", CylinderLinkage))
rotary_joint.__doc__ += _parameter_list(("valve", ServoValve), ("actuator", RotaryActuator))
