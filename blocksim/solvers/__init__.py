"""Solver registry: names (and Simulink's aliases) to stepper classes."""

from __future__ import annotations

from ..errors import BlocksimError, did_you_mean
from .base import NoStates, SolverOptions, Stepper, StepFailure
from .explicit_rk import RK4, BogackiShampine, DormandPrince, Euler, Heun
from .scipy_methods import (ScipyBDF, ScipyDOP853, ScipyLSODA, ScipyRadau, ScipyRK23,
                            ScipyRK45)

SOLVERS: dict[str, type[Stepper]] = {
    cls.name: cls for cls in (Euler, Heun, BogackiShampine, RK4, DormandPrince, ScipyRK23,
                              ScipyRK45, ScipyDOP853, ScipyRadau, ScipyBDF, ScipyLSODA)
}

ALIASES = {"ode1": "euler", "ode2": "heun", "ode3": "bogacki_shampine", "ode4": "rk4",
           "ode5": "dormand_prince", "ode23": "rk23", "ode45": "rk45", "ode15s": "bdf"}


def get_solver(name: str) -> type[Stepper]:
    """The stepper class registered under `name` (or a Simulink alias such as 'ode45')."""
    key = str(name).lower()
    key = ALIASES.get(key, key)
    if key not in SOLVERS:
        raise BlocksimError(f"unknown solver '{name}'."
                            + did_you_mean(name, list(SOLVERS) + list(ALIASES)))
    return SOLVERS[key]


def register_solver(cls: type[Stepper]):
    """Add a solver class under its `name`."""
    SOLVERS[cls.name] = cls
    return cls


__all__ = ["SOLVERS", "get_solver", "register_solver", "SolverOptions", "Stepper",
           "StepFailure", "NoStates"]
