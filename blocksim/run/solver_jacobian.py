"""The implicit solvers' Jacobian from the blocks' own, where a block asks for it
(`Block.solver_jacobian`, an FMU with directional derivatives); otherwise the solvers
difference the whole model, as scipy does. Joining the blocks' Jacobians is
linearisation's work (`blocksim.linear`, a stage above the run): it registers its
builder here when blocksim is imported, so the run never imports it."""

from __future__ import annotations

from collections.abc import Callable

_BUILDERS: list[Callable] = []


def register_solver_jacobian(build: Callable) -> None:
    """`build(model, ctx)` returns jac(t, x) -> d(dx/dt)/dx for a run's Context, or None."""
    _BUILDERS.append(build)


def solver_jacobian(model, ctx) -> Callable | None:
    """jac(t, x) for the run of `model` in `ctx` if one of its blocks asks for the joined
    Jacobian, else None (finite differences of the whole model)."""
    if not _BUILDERS or not any(cb.block.solver_jacobian() for cb in model.blocks):
        return None
    return _BUILDERS[-1](model, ctx)
