"""The Jacobian's structural sparsity, derived from the wiring, against finite differences."""

import sys
import os

import numpy as np

import blocks
from blocksim import Diagram, simulate

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "benchmarks"))
from engine_overhead import chain_diagram  # noqa: E402


def test_chain_pattern_is_exactly_the_bidiagonal():
    # x_i' = x_{i-1} - x_i: the structural pattern is the lower bidiagonal, and a
    # finite-difference Jacobian of the generated RHS has exactly those nonzeros.
    model = chain_diagram(8).compile()
    pattern = model.jacobian_sparsity().toarray()
    x = np.linspace(0.1, 0.8, 8)
    minor = model.new_context().minor
    f0 = minor(0.5, x)
    fd = np.zeros((8, 8))
    for j in range(8):
        dx = x.copy()
        dx[j] += 1e-6
        fd[:, j] = (minor(0.5, dx) - f0) / 1e-6
    assert np.array_equal(pattern, np.abs(fd) > 1e-9)
    assert np.array_equal(pattern, np.eye(8, dtype=bool) | np.eye(8, k=-1, dtype=bool))


def test_discrete_signals_break_structural_dependence():
    # a ZOH between two integrators: within a step the held value is constant, so the
    # second state's derivative does not depend on the first state.
    d = Diagram("held")
    d.add("a", blocks.Integrator(1.0))
    d.add("one", blocks.Constant(1.0))
    d.add("zoh", blocks.ZeroOrderHold(0.1))
    d.add("b", blocks.Integrator(0.0))
    d.connect("one", "a")
    d.connect("a", "zoh")
    d.connect("zoh", "b")
    pattern = d.compile().jacobian_sparsity().toarray()
    assert np.array_equal(pattern, [[True, False], [False, True]])


def test_stiff_solvers_give_the_same_answer_with_the_sparsity():
    model = chain_diagram(60).compile()
    dense = simulate(model, t_final=20.0, solver="radau", rtol=1e-8, jac_sparsity=False)
    sparse = simulate(model, t_final=20.0, solver="radau", rtol=1e-8, jac_sparsity=True)
    assert abs(dense["x59.out"][-1] - sparse["x59.out"][-1]) < 1e-8
    # column grouping: a bidiagonal Jacobian needs 2 RHS evaluations per finite-difference
    # Jacobian instead of 60
    per_jac = lambda r: r.stats["rhs_evaluations"] / max(r.stats["jacobian_evaluations"], 1)  # noqa: E731
    assert per_jac(sparse) < per_jac(dense)
