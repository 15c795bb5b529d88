"""Robot manipulator dynamics for blocksim: serial arms on a moving ship deck.

See docs/robotics.md for the conventions (standard DH, base-frame axes, the
18-number sea state [roll, pitch, yaw, heave, surge, sway] + rates + accelerations,
Euler-angle rates, z up) and the two computation paths.
"""

from .base_motion import (SEA_COORDINATES, SEA_SIZE, base_frame_motion, body_rates, ned_to_zup,
                          ship_motion, ship_pose, ship_rotation)
from .link import Link
from .manipulator_dynamics import ManipulatorDynamics
from .payload import Payload
from .presets import hat_arm, puma560
from .serial_arm import SerialArm

__all__ = ["ManipulatorDynamics", "Link", "SerialArm", "Payload", "SEA_COORDINATES", "SEA_SIZE",
           "ned_to_zup", "ship_pose", "ship_rotation", "ship_motion", "body_rates",
           "base_frame_motion", "hat_arm", "puma560"]

__objects__ = [SerialArm]   # object types a diagram file's `objects:` section may build
