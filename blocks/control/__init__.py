"""blocksim control library: accommodation (admittance) control, resolved-rate kinematics
and inverse kinematics of the HAT strength amplifier (docs/human_and_control.md).
Joint controllers are the standard library's PID."""

from blocks.robotics.kinematics import InverseKinematicsError, inverse_kinematics

from .accommodation import Accommodation
from .inverse_kinematics_block import InverseKinematics
from .resolved_rate import ResolvedRate, damped_solve

__all__ = ["Accommodation", "InverseKinematics", "InverseKinematicsError", "ResolvedRate",
           "damped_solve", "inverse_kinematics"]
