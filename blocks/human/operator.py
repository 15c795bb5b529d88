"""The human operator: the force a hand applies to the tool handle (Kazerooni's extenders)."""
from __future__ import annotations

import numpy as np

from blocksim import Array, Block, Flag, Param
from blocks._jit import jitable
from blocks.control._gains import apply_gain, kernel_gain, vector_gain


def _impedance(k_matrix, k, K, b_matrix, b, B, dx, dv):
    return apply_gain(k_matrix, k, K, dx) + apply_gain(b_matrix, b, B, dv)


def _hand_force_compiled(t, u, x, d, k_matrix, k, K, b_matrix, b, B):
    """hand_force in compiled code: with scalar gains one loop, the same arithmetic per
    element (one array made, not five: a third of a µs a pass on the flagship)."""
    hand, hand_velocity, tip, tip_velocity = u
    if k_matrix or b_matrix:
        return _impedance(k_matrix, k, K, b_matrix, b, B, hand - tip,
                          hand_velocity - tip_velocity)
    out = np.empty(3)
    for i in range(3):
        out[i] = k * (hand[i] - tip[i]) + b * (hand_velocity[i] - tip_velocity[i])
    return out


@jitable(compiled=_hand_force_compiled)
def hand_force(t, u, x, d, k_matrix, k, K, b_matrix, b, B):
    """F = K_h·(x_hand − x_tip) + B_h·(ẋ_hand − ẋ_tip) (N); gains of kernel_gain."""
    hand, hand_velocity, tip, tip_velocity = u
    return _impedance(k_matrix, k, K, b_matrix, b, B, hand - tip, hand_velocity - tip_velocity)


def still_hand_force(t, u, x, d, k_matrix, k, K, b_matrix, b, B):
    """F = K_h·(x_hand − x_tip) − B_h·ẋ_tip (N), the hand still."""
    hand, tip, tip_velocity = u
    return apply_gain(k_matrix, k, K, hand - tip) - apply_gain(b_matrix, b, B, tip_velocity)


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
        force = hand_force if self.hand_velocity_input else still_hand_force
        self.add_kernel("outputs", force, *kernel_gain(self._k), *kernel_gain(self._b))
