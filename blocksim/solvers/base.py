"""The stepper interface every solver implements.

Contract for whoever writes a solver (the simulation loop relies on each point):

1. The constructor takes `(fun, t0, x0, t_bound, options)`, where `fun(t, x)` returns
   dx/dt as a new array and `options` is a `SolverOptions`. It sets `t`, `x`.
2. `step()` (public, do not override) advances from `t` by one step that never passes
   `t_bound`, setting `t_old`, `x_old`, `t`, `x`; it counts steps and calls
   `_step_impl()`, which returns None on success or a message on failure (then
   `step()` raises `StepFailure`). The loop moves `t_bound` with `set_bound` to land
   exactly on sample hits and the final time. A step that leaves `t` where it was, or
   moves it by an ulp or two (a collapsed step size that the method does not report),
   is no progress: `MAX_STALLED_STEPS` of them in a row raise `StepFailure`, so no
   run can hang.
3. `dense()` returns a callable interpolating x over `[t_old, t]` (for zero-crossing
   location and output times).
4. `reset(t, x)` restarts after a discontinuity (an event, a discrete change to a
   continuous input): forget history, keep the counters.
5. `stats()` returns steps, rejected steps, RHS and Jacobian evaluations.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np


# fun(t, x) -> dx/dt, and a dense output x(t) over the last step
RHS = Callable[[float, np.ndarray], np.ndarray]
Dense = Callable[[float], np.ndarray]

MAX_STALLED_STEPS = 100   # successive steps without progress in t before giving up


class StepFailure(Exception):
    """A solver could not take a step (e.g. step size underflow)."""


@dataclass
class SolverOptions:
    """Options shared by the solvers, filled by simulate() from its RunOptions; the
    tolerances default to a run's (Simulink's; RunOptions, a stage above, holds the same
    defaults: tests/blocksim/test_run_options.py compares them)."""
    rtol: float = 1e-3
    atol: float = 1e-6
    max_step: float = np.inf     # s
    first_step: float | None = None  # s
    dt: float | None = None      # s, fixed-step size
    jac_sparsity: object = None
    jac: object = None           # a callable (t, x) -> d(dx/dt)/dx for the implicit methods
    # a callable (t, X) -> dx/dt at each column of X (n × k): the implicit methods' finite-
    # difference Jacobian in one call (scipy's `vectorized`)
    fun_columns: object = None
    # a callable (lu_factor's factors, b) -> x for dense implicit methods' plain solves
    solve_lu: object = None


class Stepper:
    """Base class; see the module docstring for the contract."""

    name: str = "stepper"
    fixed_step: bool = False

    def __init__(self, fun: RHS, t0: float, x0: np.ndarray, t_bound: float,
                 options: SolverOptions) -> None:
        self.fun = fun
        self.options = options
        self.t = float(t0)
        self.x = np.array(x0, dtype=float)
        self.t_old, self.x_old = self.t, self.x
        self.t_bound = float(t_bound)
        self.n_steps = 0
        self.n_rejected = 0
        self.n_rhs = 0
        self.n_jac = 0
        self.n_stalled = 0    # successive steps that left t where it was
        # dx/dt at (t, x), for steppers that can take their first stage from the loop
        self.f_start: np.ndarray | None = None

    def step(self) -> None:
        t_before = self.t
        message = self._step_impl()
        if message is not None:
            raise StepFailure(message)
        self.n_steps += 1
        if self.t - t_before > 2 * math.ulp(t_before):   # no method steps by a few ulps
            self.n_stalled = 0
            return
        self.n_stalled += 1
        if self.n_stalled >= MAX_STALLED_STEPS:
            raise StepFailure(f"t stopped advancing at t = {self.t:.17g} s: "
                              f"{self.n_stalled} steps in a row made no progress (the step "
                              f"size collapsed)")

    def set_bound(self, t_bound: float) -> None:
        self.t_bound = float(t_bound)

    def reset(self, t: float, x: np.ndarray) -> None:
        self.t, self.x = float(t), np.array(x, dtype=float)
        self.t_old, self.x_old = self.t, self.x

    def dense(self) -> Dense:
        raise NotImplementedError

    def stats(self) -> dict[str, int]:
        return {"steps": self.n_steps, "rejected_steps": self.n_rejected,
                "rhs_evaluations": self.n_rhs, "jacobian_evaluations": self.n_jac}

    def _step_impl(self) -> str | None:
        raise NotImplementedError


class Hermite:
    """Cubic Hermite interpolant on [t0, t1] from states and derivatives at both ends."""

    def __init__(self, t0: float, x0: np.ndarray, f0: np.ndarray, t1: float, x1: np.ndarray,
                 f1: np.ndarray) -> None:
        self.t0, self.h = t0, t1 - t0
        self.x0, self.x1, self.f0, self.f1 = x0, x1, f0, f1

    def __call__(self, t: float) -> np.ndarray:
        if self.h == 0.0:
            return self.x1.copy()
        s = (t - self.t0) / self.h
        h00 = (1 + 2 * s) * (1 - s) ** 2
        h10 = s * (1 - s) ** 2
        h01 = s * s * (3 - 2 * s)
        h11 = s * s * (s - 1)
        return h00 * self.x0 + h10 * self.h * self.f0 + h01 * self.x1 + h11 * self.h * self.f1


class NoStates(Stepper):
    """For models without continuous states: jump to the next stop, at most max_step on."""

    name = "discrete"

    def _step_impl(self) -> str | None:
        self.t_old, self.x_old = self.t, self.x
        self.t = min(self.t_bound, self.t + self.options.max_step)
        return None

    def dense(self) -> Dense:
        x = self.x
        return lambda t: x.copy()
