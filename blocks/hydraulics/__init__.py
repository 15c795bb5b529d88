"""blocksim hydraulics library: servo valves, cylinders, rotary actuators, linkages.

Signs: Q1/Q2 flow into actuator chamber 1 (cap side / positive rotation) and 2;
pressures in Pa, flows in m³/s. See docs/hydraulics.md for the equations.
"""

from .cylinder import HydraulicCylinder, cylinder_areas
from .equilibrium import Equilibrium, hydraulic_equilibrium
from .joints import cylinder_joint, rotary_joint
from .linkage import CylinderLinkage
from .orifice import signed_sqrt, signed_sqrt_slope
from .rotary import RotaryActuator
from .servo_valve import ServoValve
from .source import PressureSource

__all__ = ["ServoValve", "HydraulicCylinder", "RotaryActuator", "CylinderLinkage",
           "PressureSource", "cylinder_joint", "rotary_joint", "hydraulic_equilibrium",
           "Equilibrium", "cylinder_areas", "signed_sqrt", "signed_sqrt_slope"]
