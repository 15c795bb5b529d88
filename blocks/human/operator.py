"""The human operator: the force a hand applies to the tool handle (Kazerooni's extenders)."""
from __future__ import annotations

from blocksim import Array, Block, Flag, Param

from blocks.control._gains import apply, vector_gain


class HumanOperator(Block):
    """Hand-arm impedance: F = K_h·(x_hand − x_tip) + B_h·(ẋ_hand − ẋ_tip).

    F (N) is the force the human applies to the tool handle, positive pulling the tip
    towards the hand. Positions (m) and velocities (m/s) in one frame, e.g. the arm's
    base frame (the deck). Without the `hand_velocity` input the hand is still.
    """

    stiffness = Param(Array(ndim=(0, 2)), 500.0,
                      "hand-arm stiffness K_h, a scalar or a 3x3 matrix", unit="N/m")
    damping = Param(Array(ndim=(0, 2)), 15.0,
                    "hand-arm damping B_h, a scalar or a 3x3 matrix", unit="N·s/m")
    hand_velocity_input = Param(Flag(), False,
                                "add the input hand_velocity (false: the hand is still)")

    def check(self):
        self._k = vector_gain(self, "stiffness")
        self._b = vector_gain(self, "damping")

    def setup(self):
        self.add_input("hand", shape=(3,), doc="hand position", unit="m")
        if self.hand_velocity_input:
            self.add_input("hand_velocity", shape=(3,), doc="hand velocity", unit="m/s")
        self.add_input("tip", shape=(3,), doc="tool-handle position", unit="m")
        self.add_input("tip_velocity", shape=(3,), doc="tool-handle velocity", unit="m/s")
        self.add_output("force", shape=(3,), doc="force on the handle", unit="N")

    def outputs(self, t, u, x, d):
        if self.hand_velocity_input:
            hand, hand_velocity, tip, tip_velocity = u
            return apply(self._k, hand - tip) + apply(self._b, hand_velocity - tip_velocity)
        hand, tip, tip_velocity = u
        return apply(self._k, hand - tip) - apply(self._b, tip_velocity)
