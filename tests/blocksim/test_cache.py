"""Per-evaluation cache entries (Block.add_cache, issue 12 item 4): one computation shared
by an output and the derivatives, computed once per evaluation, kept nowhere.

The block under test: state x, input u, cache c = u − x, derivative x' = c and output
err = c. Fed u = 1 and err integrated by y: x = 1 − e^(−t) and y' = e^(−t), so
y = 1 − e^(−t) too (the closed forms the run is checked against)."""

import math

import numpy as np
import pytest

import blocks
from blocksim import Block, Diagram, ParameterError, linearize, simulate


class SharedError(Block):
    """x' = u − x and err = u − x, from one cache entry; counts the entry's evaluations."""

    calls = 0

    def setup(self):
        self.add_input("u", shape=())
        self.add_continuous_state(0.0)
        self.add_output("err", shape=(), feedthrough=True, calc=self._err)
        self.add_cache("error", self._error, used_by=("err", "derivatives"))

    def _error(self, t, u, x, d):
        type(self).calls += 1
        return u[0] - x

    def _err(self, t, u, x, d, error):
        return error

    def derivatives(self, t, u, x, d, error):
        return error


def diagram():
    d = Diagram("shared")
    d.add("one", blocks.Constant(1.0))
    d.add("b", SharedError())
    d.add("y", blocks.Integrator(0.0))
    d.connect("one", "b")
    d.connect("b.err", "y")
    return d


def test_the_entry_is_computed_once_per_evaluation():
    # minor needs err (y's derivative) and b's derivative: one computation serves both
    model = diagram().compile()
    ctx = model.new_context()
    x = np.array([0.25, 0.5])
    hits = model.hits_at(0.0, init=True)
    ctx.major_modes(0.0, x, hits)       # held outputs (the Constant) filled
    for evaluate in (lambda: ctx.minor(0.0, x), lambda: ctx.major(0.0, x, hits),
                     lambda: ctx.major_dx(0.0, x, hits)):
        before = SharedError.calls
        evaluate()
        assert SharedError.calls - before == 1
    dx = ctx.minor(0.0, x)
    b, y = model.block("b"), model.block("y")
    assert dx[b.x_start] == 1.0 - x[b.x_start] and dx[y.x_start] == 1.0 - x[b.x_start]


def test_a_run_with_a_cache_follows_the_closed_form():
    r = simulate(diagram(), t_final=2.0, solver="rk45", rtol=1e-10, atol=1e-12)
    expected = 1.0 - math.exp(-2.0)
    assert abs(r["y.out"][-1] - expected) < 1e-8
    assert abs(r.final_state.x[0] - expected) < 1e-8 or abs(r.final_state.x[1] - expected) < 1e-8


def test_linearize_passes_the_cache_to_the_callbacks():
    # x' = u − x: A = −1, B = 1; err = u − x: C = −1, D = 1 (from b's input to its output)
    d = Diagram("lin")
    d.add("one", blocks.Constant(1.0))
    d.add("b", SharedError())
    d.connect("one", "b")
    lin = linearize(d.compile(), ["one.out"], ["b.err"])
    np.testing.assert_allclose(lin.A, [[-1.0]], atol=1e-9)
    np.testing.assert_allclose(lin.B, [[1.0]], atol=1e-9)
    np.testing.assert_allclose(lin.C, [[-1.0]], atol=1e-9)
    np.testing.assert_allclose(lin.D, [[1.0]], atol=1e-9)


def test_a_cache_used_by_an_unknown_callback_is_refused():
    class Bad(Block):
        def setup(self):
            self.add_output("y", shape=())
            self.add_cache("c", lambda t, u, x, d: 0.0, used_by=("z",))

    with pytest.raises(ParameterError) as err:
        Bad()
    assert str(err.value) == ("Bad: cache 'c' is used by 'z', which is not an output with "
                              "its own calc (declare it first), 'outputs' or 'derivatives'")


def test_a_cache_inside_a_solved_loop():
    # u = 1 − err fed back: err = u − x = (1 − x)/2, so x' = (1 − x)/2, x = 1 − e^(−t/2)
    d = Diagram("loop")
    d.add("one", blocks.Constant(1.0))
    d.add("sum", blocks.Sum("+-"))
    d.add("b", SharedError())
    d.connect("one", "sum.in1")
    d.connect("b.err", "sum.in2")
    d.connect("sum", "b")
    r = simulate(d.compile(algebraic_loops="solve"), t_final=2.0, solver="rk45", rtol=1e-10,
                 atol=1e-12)
    assert abs(r.final_state.x[0] - (1.0 - math.exp(-1.0))) < 1e-8
    assert abs(r["b.err"][-1] - math.exp(-1.0) / 2) < 1e-8
