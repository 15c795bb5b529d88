"""Fixed-step explicit Runge–Kutta from a Butcher tableau (Simulink's ode1..ode5).

The step is generated once per tableau as straight-line code (no loops over stages),
so its cost is the stage evaluations plus a few vector operations.
"""

from __future__ import annotations

from .base import Hermite, Stepper
from . import tableaux


def _stage_expr(row) -> str:
    terms = [f"{float(a)!r} * k{j}" for j, a in enumerate(row) if a != 0]
    return "x + h * (" + " + ".join(terms) + ")" if terms else "x"


def _make_step(tableau):
    A, b, c, _ = tableau
    lines = ["def rk_step(fun, t, x, h, k0):"]
    for i, row in enumerate(A):
        ti = "t" if c[i] == 0 else f"t + {float(c[i])!r} * h"
        if i == 0:
            lines.append("    if k0 is None:")
            lines.append(f"        k0 = fun({ti}, {_stage_expr(row)})")
        else:
            lines.append(f"    k{i} = fun({ti}, {_stage_expr(row)})")
    lines.append(f"    return {_stage_expr(b)}, k0")
    ns = {}
    exec(compile("\n".join(lines) + "\n", "<blocksim rk step>", "exec"), ns)
    return ns["rk_step"]


class FixedStepRK(Stepper):
    """A fixed-step explicit RK method; each step goes exactly to `t_bound`."""

    fixed_step = True
    tableau = None

    def __init_subclass__(cls, **kwargs):
        super().__init_subclass__(**kwargs)
        cls._rk_step = staticmethod(_make_step(cls.tableau))
        cls.order = cls.tableau[3]
        cls.stages = len(cls.tableau[1])

    def __init__(self, fun, t0, x0, t_bound, options):
        super().__init__(fun, t0, x0, t_bound, options)
        self._f_old = None
        self._f_new = None
        self.f_start = None   # dx/dt at (t, x) if the loop has it already (its first stage)

    def reset(self, t, x):
        super().reset(t, x)
        self.f_start = None

    def _step_impl(self):
        h = self.t_bound - self.t
        k0, self.f_start = self.f_start, None
        x_new, f_old = self._rk_step(self.fun, self.t, self.x, h, k0)
        self.n_rhs += self.stages - (k0 is not None)
        self.t_old, self.x_old, self._f_old = self.t, self.x, f_old
        self.t, self.x, self._f_new = self.t_bound, x_new, None
        return None

    def dense(self):
        """Cubic Hermite over the last step (one extra RHS evaluation at its end)."""
        if self._f_new is None:
            self._f_new = self.fun(self.t, self.x)
            self.n_rhs += 1
        return Hermite(self.t_old, self.x_old, self._f_old, self.t, self.x, self._f_new)


class Euler(FixedStepRK):
    """ode1: forward Euler, order 1."""
    name = "euler"
    tableau = tableaux.EULER


class Heun(FixedStepRK):
    """ode2: Heun's method, order 2."""
    name = "heun"
    tableau = tableaux.HEUN


class BogackiShampine(FixedStepRK):
    """ode3: Bogacki–Shampine, order 3."""
    name = "bogacki_shampine"
    tableau = tableaux.BOGACKI_SHAMPINE


class RK4(FixedStepRK):
    """ode4: the classical Runge–Kutta method, order 4."""
    name = "rk4"
    tableau = tableaux.RK4


class DormandPrince(FixedStepRK):
    """ode5: Dormand–Prince, order 5 (its 5th-order weights, no error control)."""
    name = "dormand_prince"
    tableau = tableaux.DORMAND_PRINCE
