"""ManipulatorDynamics: the chapter's S-function — a serial arm's forward dynamics as a block.

State [q; q̇] (rad or m per joint, then their rates). Inputs: joint forces `tau` (n:
N·m or N), the 18-number sea state `sea` (displacements, rates, accelerations of roll,
pitch, yaw, heave, surge, sway; docs/robotics.md) and the tool wrench `f_ext` (3 forces
N, or 6 with moments N·m, at the tool point in base-frame axes). Outputs `q`, `qd`,
`tip` (tool position in the arm's base frame, m) and `tip_velocity` (m/s, relative to
the base) come from the state alone; `load_force` (N, what a wrist sensor between arm
and payload measures, base axes) feeds through from the inputs, so the arm sits in a
loop through its state outputs without a false algebraic loop.

The callbacks are kernels (block contract point 11), so the accelerated mode compiles
them. With a symbolic arm the outputs and the dynamics cache entry are functions of the
arm's generated module (codegen.py); with a numeric arm they are the functions below
over numeric.py's Newton–Euler, the arm's numbers bound as arrays (`arm_arrays`). The
derivatives, the load force and the joint stops' crossings are the same for both.
"""

from __future__ import annotations

import numpy as np

from blocksim import Array, Block, Kernel, Number, Param, Ref

from .joint_stops import free_accelerations, locked_joints
from .kinematics import InverseKinematicsError, inverse_kinematics
from .numeric import forward_with_load, mass_matrix, rnea, sea_base
from .numeric_kinematics import dh_frames, dh_jacobian
from .products import matvec
from .serial_arm import SerialArm


def manipulator_rates(t, u, x, d, dynamics, n):
    """d[q; q̇]/dt = [q̇; q̈], q̈ from the cache entry (q̈, load force)."""
    return np.concatenate((x[n:], dynamics[0]))    # (a slice assignment compiles slowly)


def load_output(t, u, x, d, dynamics):
    return dynamics[1]


def stop_crossings(t, u, x, d, lo, hi, n):
    """q − q_max (rising: a joint reaches its upper stop), then q − q_min (falling)."""
    q = x[:n]
    return np.concatenate((q - hi, q - lo))


def numeric_outputs(t, u, x, d, arm):
    """A numeric arm's outputs q, q̇, tip (the tool position, m) and tip velocity (m/s),
    base frame; arm: numeric.arm_arrays."""
    n = arm[0].shape[0]
    q, qd = x[:n], x[n:]
    Ts = dh_frames(arm[0], arm[1], q)
    tip = np.array((Ts[n + 1, 0, 3], Ts[n + 1, 1, 3], Ts[n + 1, 2, 3]))
    return q, qd, tip, matvec(dh_jacobian(arm[0], Ts)[:3], qd)


def numeric_dynamics(t, u, x, d, arm):
    """A numeric arm's cache entry (q̈, wrist load force) for τ, the sea state and a tool
    force (3, N) or wrench (6, N and N·m)."""
    n = arm[0].shape[0]
    return forward_with_load(arm, x[:n], x[n:], u[0], sea_base(arm, u[1]), u[2])


def numeric_dynamics_stops(t, u, x, d, arm, lo, hi):
    """numeric_dynamics with joint stops at lo, hi (rad or m)."""
    n = arm[0].shape[0]
    q, qd = x[:n], x[n:]
    base = sea_base(arm, u[1])
    qdd, load = forward_with_load(arm, q, qd, u[0], base, u[2])
    locked = locked_joints(q, qd, qdd, lo, hi)
    if locked.any():
        Ts = dh_frames(arm[0], arm[1], q)
        qdd = free_accelerations(mass_matrix(arm, Ts), qdd, locked)
        load = -arm[5] * rnea(arm, Ts, qd, qdd, base)[1]
    return qdd, load


class ManipulatorDynamics(Block):
    """A serial arm on a moving base: q̈ = M⁻¹(τ + Jᵀf − h(q, q̇, sea)), joint stops optional."""

    @staticmethod
    def example():
        """The HAT arm at home, for the block reference."""
        from .presets import HAT_HOME, hat_arm
        return {"arm": hat_arm(), "q0": HAT_HOME}

    arm = Param(Ref(SerialArm), doc="the arm (links, payload, mount, gravity)")
    q0 = Param(Array(ndim=1), [], doc="initial joint positions (empty: from tip0)",
               unit="rad or m")
    tip0 = Param(Array(ndim=1), [], "initial tool position, base frame (when q0 is empty)",
                 unit="m")
    q_guess = Param(Array(ndim=1), [], "guess for solving tip0, picks the branch", unit="rad")
    qd0 = Param(Array(ndim=1), [], doc="initial joint rates (empty: zero)", unit="rad/s or m/s")
    f_ext_size = Param(Number(integer=True, min=3, max=6), 3,
                       "3: tool force only; 6: force and moment")
    q_min = Param(Array(ndim=1, finite=False), [], "lower joint stops (empty: none)",
                  unit="rad or m")
    q_max = Param(Array(ndim=1, finite=False), [], "upper joint stops (empty: none)",
                  unit="rad or m")

    def check(self):
        n = self.arm.n
        self._q0 = self.q0 if self.q0.size else self._solve_tip0(n)
        for name in ("_q0", "qd0", "q_min", "q_max"):
            value = getattr(self, name)
            name = name.lstrip("_")
            if value.size not in ((n,) if name == "q0" else (0, n)):
                self.fail(name, f"must have {n} entries (one per joint), got {value.size}")
        if self.f_ext_size not in (3, 6):
            self.fail("f_ext_size", f"must be 3 or 6, got {self.f_ext_size}")
        self._qd0 = self.qd0 if self.qd0.size else np.zeros(n)
        self._lo = self.q_min if self.q_min.size else np.full(n, -np.inf)
        self._hi = self.q_max if self.q_max.size else np.full(n, np.inf)
        if np.any(self._lo >= self._hi):
            self.fail("q_min", "must be below q_max for every joint")
        if np.any(self._q0 < self._lo) or np.any(self._q0 > self._hi):
            self.fail("q0", f"must lie within the joint stops, got {self._q0.tolist()}")
        self._stops = bool(np.any(np.isfinite(self._lo)) or np.any(np.isfinite(self._hi)))

    def _solve_tip0(self, n):
        if self.tip0.shape != (3,):
            self.fail("q0", "or 'tip0' (3 values, m) is required")
        if self.q_guess.shape != (n,):
            self.fail("q_guess", f"must have {n} values to solve tip0, got {self.q_guess.size}")
        try:
            return inverse_kinematics(self.arm, self.tip0, self.q_guess)
        except InverseKinematicsError as exc:
            self.fail("tip0", f"has no joint solution: {exc}")

    def setup(self):
        n = self.arm.n
        self._n = n
        self.add_input("tau", shape=(n,), unit="N·m or N")
        self.add_input("sea", shape=(18,), doc="sea-state signal",
                       unit="rad, m; /s; /s²")
        self.add_input("f_ext", shape=(self.f_ext_size,), unit="N (N·m)")
        self.add_continuous_state(np.concatenate([self._q0, self._qd0]))
        kinds = {link.revolute for link in self.arm.links}
        q_unit = "rad" if kinds == {True} else "m" if kinds == {False} else "rad or m"
        self.add_output("q", shape=(n,), feedthrough=False, doc="joint values", unit=q_unit)
        self.add_output("qd", shape=(n,), feedthrough=False, doc="joint rates",
                        unit=q_unit.replace("rad", "rad/s").replace("m", "m/s"))
        self.add_output("tip", shape=(3,), feedthrough=False, unit="m")
        self.add_output("tip_velocity", shape=(3,), feedthrough=False, unit="m/s")
        self.add_output("load_force", shape=(3,), feedthrough=["tau", "sea", "f_ext"],
                        calc=Kernel(load_output), unit="N")
        if self.arm.method == "symbolic":
            module = self.arm._impl.module
            self.add_kernel("outputs", module.manipulator_outputs)
            name = f"manipulator_dynamics_{self.f_ext_size}"
            dynamics = (Kernel(getattr(module, name + "_stops"), self._lo, self._hi)
                        if self._stops else Kernel(getattr(module, name)))
        else:
            arm = self.arm._impl.arrays
            self.add_kernel("outputs", numeric_outputs, arm)
            dynamics = (Kernel(numeric_dynamics_stops, arm, self._lo, self._hi)
                        if self._stops else Kernel(numeric_dynamics, arm))
        # q̈ (the derivative) and the load force (an output) come from one evaluation of
        # the dynamics, shared through a per-evaluation cache entry
        self.add_cache("dynamics", dynamics, used_by=("load_force", "derivatives"))
        self.add_kernel("derivatives", manipulator_rates, n)
        if self._stops:
            self.add_zero_crossings(2 * n, ["rising"] * n + ["falling"] * n)
            self.add_kernel("zero_crossings", stop_crossings, self._lo, self._hi, n)

    def event(self, t, u, x, d, fired):
        """A joint reaching a stop stops dead there (a perfectly inelastic stop)."""
        n = self._n
        new = np.array(x, dtype=float)
        hit_hi, hit_lo = fired[:n], fired[n:]
        new[:n] = np.where(hit_hi, self._hi, np.where(hit_lo, self._lo, new[:n]))
        new[n:] = np.where(hit_hi | hit_lo, 0.0, new[n:])
        return new, None
