"""Inverse kinematics along a trajectory: joint angles from a tip position (the solver is
`blocks.robotics.kinematics.inverse_kinematics`)."""
from __future__ import annotations

import numpy as np

from blocksim import Array, Block, Flag, Number, Param, Ref
from blocks.robotics import SerialArm
from blocks.robotics.kinematics import generated_kernels, reach_bound
from blocks.robotics.numeric_kinematics import numeric_kernels


class InverseKinematics(Block):
    """Joint angles q (rad) that put the arm's tool point at the input tip (m, base frame).

    Newton / damped least squares from the last solution (warm start, kept as work
    state and so on the branch of q_guess along a trajectory) or from q_guess. The
    solver is a kernel (block contract point 11): compiled, over a symbolic arm's
    generated kinematics or a numeric arm's DH table.
    """

    @staticmethod
    def example():
        """The HAT arm, for the block reference."""
        from blocks.robotics.presets import HAT_HOME, hat_arm
        return {"arm": hat_arm(), "q_guess": HAT_HOME}

    arm = Param(Ref(SerialArm), doc="the arm (its tool point and kinematics)")
    q_guess = Param(Array(ndim=1), doc="initial guess, picks the branch (e.g. elbow-up)",
                    unit="rad")
    tol = Param(Number(min=0, min_exclusive=True), 1e-10, "tolerance on the tip error", unit="m")
    max_iter = Param(Number(min=1, integer=True), 200, "Newton iterations at most")
    warm_start = Param(Flag(), True, "start from the previous solution (false: from q_guess)")

    def check(self):
        if self.q_guess.shape != (self.arm.n,):
            self.fail("q_guess", f"must have {self.arm.n} values (the arm's joints), "
                                 f"got {self.q_guess.size}")

    def setup(self):
        self.add_input("tip", shape=(3,), doc="tool-point position, base frame", unit="m")
        self.add_output("q", shape=(self.arm.n,), doc="joint angles", unit="rad")
        if self.warm_start:
            self.add_discrete_state(self.q_guess, shape=(self.arm.n,))
        self._add_kernels()

    def _add_kernels(self):
        if self.arm.method == "symbolic":
            from_state, from_guess = generated_kernels(self.arm._impl.module)
        else:
            from_state, from_guess = numeric_kernels(self.arm)
        limits = (reach_bound(self.arm), float(self.tol), int(self.max_iter))
        if self.warm_start:
            self.add_kernel("outputs", from_state, *limits)
            self.add_kernel("update", from_state, *limits)
        else:
            self.add_kernel("outputs", from_guess, np.array(self.q_guess, dtype=float), *limits)

    def has_update(self):
        return self.warm_start

    # The kernels' functions belong to a module made at run time (one per arm): a pickle
    # (a study's worker) leaves them out and the loaded block makes them again.
    def __getstate__(self):
        return {**self.__dict__, "kernels": {}}

    def __setstate__(self, state):
        self.__dict__.update(state)
        self._add_kernels()
