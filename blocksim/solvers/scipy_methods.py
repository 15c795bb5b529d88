"""Variable-step solvers: scipy's OdeSolver classes driven one step at a time.

The loop lands on sample hits by moving the solver's `t_bound` (and, for LSODA, the
critical time the Fortran code reads) instead of rebuilding the solver, so history
and step size survive hits that change nothing continuous — as in Simulink.
"""

from __future__ import annotations

import numpy as np
from scipy.integrate import BDF, DOP853, LSODA, RK23, RK45, Radau

from .base import Stepper
from .plain_lu import use_plain_solves


class ScipyStepper(Stepper):
    """Wrap one scipy OdeSolver class; `reset` builds a fresh one."""

    method = None
    stiff = False
    stages = None          # RHS calls per attempted step of an explicit RK method
    dense_calls = 0        # extra RHS calls of one dense_output()

    def __init__(self, fun, t0, x0, t_bound, options):
        super().__init__(_counted(fun, self), t0, x0, t_bound, options)
        self._done = {"njev": 0}
        self._overhead = 0     # RHS calls not spent on step attempts
        self.solver = None     # built at the first step, once the loop has set the bound

    def _make(self, t, x):
        o = self.options
        kwargs = {"rtol": o.rtol, "atol": o.atol, "max_step": o.max_step}
        if o.first_step is not None:
            kwargs["first_step"] = min(o.first_step, max(self.t_bound - t, 1e-300))
        fun = self.fun
        if self.stiff and o.jac is not None:
            kwargs["jac"] = o.jac
        else:
            if self.stiff and o.jac_sparsity is not None:
                kwargs["jac_sparsity"] = o.jac_sparsity
            if self.stiff and o.fun_columns is not None:
                kwargs["vectorized"] = True
                fun = _by_columns(self.fun, o.fun_columns, self)
        self._overhead += 1 if "first_step" in kwargs else 2   # f(t0), initial-step probe
        solver = self.method(fun, t, x, max(self.t_bound, np.nextafter(t, np.inf)), **kwargs)
        if self.stiff and self.method is not LSODA:
            return use_plain_solves(solver, o.solve_lu)
        return solver

    def _step_impl(self):
        if self.solver is None:
            # built here, not at reset: its first step is chosen within [t, t_bound]
            self.solver = self._make(self.t, self.x)
        s = self.solver
        self.t_old, self.x_old = self.t, self.x
        message = s.step()
        if s.status == "failed":
            return message or "step failed"
        self.t, self.x = s.t, s.y
        return None

    def set_bound(self, t_bound):
        super().set_bound(t_bound)
        s = self.solver
        if s is None:
            return
        s.t_bound = self.t_bound
        s.status = "running"
        if isinstance(s, LSODA):
            s._lsoda_solver._integrator.rwork[0] = self.t_bound

    def reset(self, t, x):
        super().reset(t, x)
        self._done["njev"] += getattr(self.solver, "njev", 0)
        self.solver = None

    def dense(self):
        self._overhead += self.dense_calls
        return self.solver.dense_output()

    def stats(self):
        out = super().stats()   # rhs_evaluations counted at the call, Jacobian columns included
        out["jacobian_evaluations"] = self._done["njev"] + getattr(self.solver, "njev", 0)
        if self.stages:
            # every attempt of an explicit RK step costs `stages` calls: the rest were rejected
            attempts = (self.n_rhs - self._overhead) // self.stages
            out["rejected_steps"] = max(attempts - self.n_steps, 0)
        else:
            out["rejected_steps"] = None   # scipy's implicit methods do not report them
        return out


def _counted(fun, stepper):
    """fun, counting every call into stepper.n_rhs (scipy's nfev omits Jacobian columns)."""
    def counted(t, x):
        stepper.n_rhs += 1
        return fun(t, x)
    return counted


def _by_columns(single, columns, stepper):
    """scipy's vectorised fun: a state (n × 1) through `single` (counted there), the
    Jacobian's columns (n × k) through `columns` in one call, counted as k evaluations."""
    def vectorised(t, X):
        if X.shape[1] == 1:
            return single(t, X[:, 0])[:, None]
        stepper.n_rhs += X.shape[1]
        return columns(t, X)
    return vectorised


class ScipyRK23(ScipyStepper):
    """Bogacki–Shampine 3(2) with error control (Simulink ode23)."""
    name, method, stages = "rk23", RK23, 3


class ScipyRK45(ScipyStepper):
    """Dormand–Prince 5(4) with error control (Simulink ode45)."""
    name, method, stages = "rk45", RK45, 6


class ScipyDOP853(ScipyStepper):
    """Dormand–Prince 8(5,3), for tight tolerances."""
    name, method, stages, dense_calls = "dop853", DOP853, 12, 3


class ScipyRadau(ScipyStepper):
    """Radau IIA order 5, implicit: stiff systems."""
    name, method, stiff = "radau", Radau, True


class ScipyBDF(ScipyStepper):
    """Variable-order BDF (1–5), implicit: stiff systems (Simulink ode15s)."""
    name, method, stiff = "bdf", BDF, True


class ScipyLSODA(ScipyStepper):
    """LSODA: switches between Adams and BDF by detected stiffness."""
    name, method = "lsoda", LSODA
