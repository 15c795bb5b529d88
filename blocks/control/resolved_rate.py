"""Resolved-rate control: a commanded tip velocity integrated into desired joint angles.

    q̇_des = J_v(q_des)⁺_λ · ẋ_cmd

J_v: the position rows of the arm's Jacobian (3×n, base axes, tool point). With its
SVD J_v = Σ σ_i·u_i·v_iᵀ, the damped inverse (Chiaverini's singular region, each
small singular value damped on its own) is

    J⁺_λ = Σ σ_i/(σ_i² + λ_i²) · v_i·u_iᵀ,   λ_i² = λ²·(1 − (σ_i/ε)²) for σ_i < ε, else 0,

ε the singular-value threshold (m) and λ the damping (m). Away from singularities
(all σ_i >= ε) it is the exact inverse (pseudo-inverse for n ≠ 3), and it is
continuous in σ. For λ >= ε/√2 the gain σ/(σ² + λ_i²) of a direction increases with
σ up to 1/ε, so |q̇_des| <= |ẋ_cmd|/ε; with λ = ε (the default) it is exactly σ/ε²
below the threshold: the singular direction is slowed to a stop, never reversed.
"""
from __future__ import annotations

import numpy as np

from blocksim import Array, Block, Number, Param, Ref
from blocks.robotics import SerialArm
from blocks.robotics.damped_inverse import damped_solve
from blocks.robotics.kinematics import InverseKinematicsError, inverse_kinematics
from blocks.robotics.numeric_kinematics import dh_frames, dh_jacobian, dh_table


def numeric_rate_outputs(t, u, x, d, dh, tool):
    """A numeric arm's outputs q_des and the tool position fkine(q_des) (m, base frame),
    from its DH table dh (n×6) and tool pose (4×4)."""
    T = dh_frames(dh, tool, x)[x.size + 1]
    return x, np.array((T[0, 3], T[1, 3], T[2, 3]))


def numeric_rate_derivatives(t, u, x, d, dh, tool, threshold, damping):
    """q̇_des = J_v(q_des)⁺_λ·ẋ_cmd for a numeric arm."""
    J = dh_jacobian(dh, dh_frames(dh, tool, x))
    return damped_solve(J[:3], u[0], threshold, damping)


class ResolvedRate(Block):
    """Desired joint angles q_des (rad) from a commanded tip velocity (m/s, base axes).

    States q_des, q̇_des = J_v(q_des)⁺_λ·ẋ_cmd (damped least squares near
    singularities; docs/human_and_control.md). Outputs q_des and the tool position
    fkine(q_des) (m, base frame). Initial angles q0, or solved from tip0 and q_guess.
    """

    @staticmethod
    def example():
        """The HAT arm at home, for the block reference."""
        from blocks.robotics.presets import HAT_HOME, hat_arm
        return {"arm": hat_arm(), "q0": HAT_HOME}

    arm = Param(Ref(SerialArm), doc="the arm (its tool point and kinematics)")
    q0 = Param(Array(ndim=1), [], "initial joint angles (empty: from tip0)", unit="rad")
    tip0 = Param(Array(ndim=1), [], "initial tool position, base frame (used when q0 is empty)",
                 unit="m")
    q_guess = Param(Array(ndim=1), [], "guess for solving tip0, picks the branch "
                                       "(e.g. elbow-up)", unit="rad")
    threshold = Param(Number(min=0, min_exclusive=True), 0.05,
                      "singular value below which damping sets in (epsilon)", unit="m")
    damping = Param(Number(min=0, min_exclusive=True), 0.05,
                    "damping lambda at a singularity", unit="m")

    def check(self):
        n = self.arm.n
        if self.q0.size:
            if self.tip0.size:
                self.fail("tip0", "must be empty when q0 is given (give q0 or tip0, not both)")
            if self.q0.shape != (n,):
                self.fail("q0", f"must have {n} values (the arm's joints), got {self.q0.size}")
            self._q0 = np.array(self.q0)
            return
        if not self.tip0.size:
            self.fail("q0", "or 'tip0' is required (initial joint angles or tool position)")
        if self.tip0.shape != (3,):
            self.fail("tip0", f"must have 3 values (x, y, z in m), got {self.tip0.size}")
        if self.q_guess.shape != (n,):
            self.fail("q_guess", f"must have {n} values (the arm's joints) to solve tip0, "
                                 f"got {self.q_guess.size}")
        try:
            self._q0 = inverse_kinematics(self.arm, self.tip0, self.q_guess)
        except InverseKinematicsError as exc:
            self.fail("tip0", f"has no joint solution: {exc}")

    def setup(self):
        n = self.arm.n
        self._eps, self._lam = float(self.threshold), float(self.damping)
        self.add_input("velocity", shape=(3,), doc="commanded tip velocity, base axes",
                       unit="m/s")
        self.add_continuous_state(self._q0, shape=(n,))
        self.add_output("q", shape=(n,), feedthrough=False, doc="desired joint angles",
                        unit="rad")
        self.add_output("tip", shape=(3,), feedthrough=False,
                        doc="tool position fkine(q_des), base frame", unit="m")
        if self.arm.method == "symbolic":     # kernels of the arm's generated module
            module = self.arm._impl.module
            self.add_kernel("outputs", module.resolved_rate_outputs)
            self.add_kernel("derivatives", module.resolved_rate_derivatives, self._eps,
                            self._lam)
        else:      # the DH table's kinematics (numeric_kinematics.py)
            dh, tool = dh_table(self.arm), np.array(self.arm.tool, dtype=float)
            self.add_kernel("outputs", numeric_rate_outputs, dh, tool)
            self.add_kernel("derivatives", numeric_rate_derivatives, dh, tool, self._eps,
                            self._lam)
