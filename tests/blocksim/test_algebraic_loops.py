"""Algebraic loops: reported with their blocks, or torn and solved."""

import pytest

import blocks
from blocksim import AlgebraicLoopError, Diagram, simulate
from engine_helpers import solved_loop


def feedback(K):
    # y = u - K*y : the Sum feeds the Gain that feeds the Sum back, both direct feedthrough.
    d = Diagram("loop")
    d.add("u", blocks.Constant(3.0))
    d.add("sum", blocks.Sum("+-"))
    d.add("gain", blocks.Gain(K))
    d.connect("u", "sum.in1")
    d.connect("sum", "gain")
    d.connect("gain", "sum.in2")
    return d


def test_loop_is_refused_naming_both_blocks():
    with pytest.raises(AlgebraicLoopError) as err:
        feedback(4.0).compile()
    assert err.value.loops == [["sum", "gain"]]
    assert "algebraic loop through direct-feedthrough ports: ['sum', 'gain']" in str(err.value)
    assert "algebraic_loops='solve'" in str(err.value)


def test_solved_loop_gives_u_over_one_plus_k():
    # y = u - K y  =>  y = u / (1 + K)
    model = feedback(4.0).compile(algebraic_loops="solve")
    r = simulate(model, t_final=1.0, solver="rk4", dt=0.5)
    assert abs(r["sum.out"][-1] - 3.0 / 5.0) < 1e-10
    assert abs(r["gain.out"][-1] - 4.0 * 3.0 / 5.0) < 1e-10


def test_loop_through_an_integrator_is_not_algebraic():
    d = Diagram("ok")
    d.add("u", blocks.Constant(1.0))
    d.add("sum", blocks.Sum("+-"))
    d.add("y", blocks.Integrator())
    d.connect("u", "sum.in1")
    d.connect("sum", "y")
    d.connect("y", "sum.in2")
    d.compile()   # no error


def test_solved_loop_inside_a_dynamic_system():
    # x' = y, y = -x - y (the loop) => y = -x/2, x' = -x/2: x = exp(-t/2)
    import numpy as np
    r = simulate(solved_loop().compile(algebraic_loops="solve"), t_final=2.0, solver="rk45", rtol=1e-10,
                 atol=1e-12)
    assert abs(r["x.out"][-1] - np.exp(-1.0)) < 1e-8
