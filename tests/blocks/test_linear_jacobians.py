"""The library's exact Jacobians (Block.jacobian) against central differences of the same
blocks' own callbacks (exact to rounding for a linear map), at random points."""

import numpy as np
import pytest

import blocks
from blocksim import Diagram
from blocksim.linear.block_jacobian import _STEP, BlockFunction
from blocksim.linear.operating_point import evaluate_at, operating_point

RNG = np.random.default_rng(7)


def _function(block, inputs, state="x"):
    """BlockFunction of `block` fed by Constants of the given values."""
    d = Diagram("one")
    d.add("b", block)
    names = block.input_names()
    for name, value in zip(names, inputs):
        d.add(f"src_{name}", blocks.Constant(value))
        d.connect(f"src_{name}", f"b.{name}")
    model = d.compile()
    cb = model.block("b")
    point = operating_point(model, None)
    point.x[:] = RNG.normal(size=point.x.size)
    ctx, S = evaluate_at(model, point)
    xb, db, *modes = ctx.block_states(cb, point.x)
    if state == "d":
        db = RNG.normal(size=np.shape(db)) if np.ndim(db) else float(RNG.normal())
    u = tuple(S[sid] for sid in cb.inputs)
    return BlockFunction(model, cb, 0.0, u, xb, db, state if (cb.x_size or cb.d_size) else None,
                         modes)


CASES = [
    ("scalar gain on a vector", blocks.Gain(2.5), [[1.0, -2.0, 3.0]]),
    ("array gain broadcast", blocks.Gain([[1.0], [2.0]]), [[1.0, -2.0, 0.5]]),
    ("matrix gain", blocks.Gain([[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]], multiplication="matrix"),
     [[0.3, -0.2, 0.1]]),
    ("sum broadcast", blocks.Sum(signs="+-+"), [2.0, [1.0, 2.0], [[3.0, 4.0], [5.0, 6.0]]]),
    ("sum of elements", blocks.Sum(signs="-"), [[1.0, 2.0, 3.0, 4.0]]),
    ("integrator", blocks.Integrator(x0=[0.0, 1.0]), [[0.5, -0.5]]),
    ("integrator with reset", blocks.Integrator(x0=0.0, reset="rising"), [1.5, 0.0]),
    ("transfer function per element",
     blocks.TransferFunction(num=[1.0, 2.0], den=[1.0, 3.0, 5.0]), [[0.2, -0.7]]),
    ("proper transfer function", blocks.TransferFunction(num=[2.0, 1.0], den=[1.0, 4.0]), [0.3]),
    ("MIMO state space", blocks.StateSpace(A=[[-1.0, 2.0], [0.0, -3.0]],
                                           B=[[1.0, 0.0], [1.0, 1.0]],
                                           C=[[1.0, 1.0], [0.0, 2.0], [1.0, 0.0]],
                                           D=[[0.0, 1.0], [0.5, 0.0], [0.0, 0.0]]),
     [[0.1, 0.2]]),
    ("zero-pole", blocks.ZeroPole(zeros=[-1.0], poles=[-2.0, -3.0], gain=4.0), [0.5]),
]


@pytest.mark.parametrize("name, block, inputs", CASES, ids=[c[0] for c in CASES])
def test_exact_jacobian_equals_central_differences(name, block, inputs):
    fn = _function(block, inputs)
    exact = fn.exact()
    v0 = fn.point()
    numeric = fn.central(v0, _STEP * np.maximum(np.abs(v0), 1.0))
    assert exact.shape == numeric.shape
    np.testing.assert_allclose(exact, numeric, rtol=1e-8, atol=1e-8)


def test_discrete_transfer_function_jacobian_is_its_update_map():
    # the state map of a discrete block is its update: compare with its own update()
    block = blocks.DiscreteTransferFunction(num=[0.5, 0.1], den=[1.0, -0.9, 0.2], sample_time=0.1)
    fn = _function(block, [[0.4, -0.3]], state="d")
    v0 = fn.point()
    numeric = fn.central(v0, _STEP * np.maximum(np.abs(v0), 1.0))
    np.testing.assert_allclose(fn.exact(), numeric, rtol=1e-8, atol=1e-8)


def test_limited_integrator_leaves_it_to_the_engine():
    # at a limit the derivative depends on the input's sign: no exact Jacobian is claimed
    fn = _function(blocks.Integrator(x0=0.0, upper=1.0), [1.0])
    assert fn.exact() is None


def test_transport_delay_declares_its_delay():
    assert blocks.TransportDelay(delay=0.25).linear_delay() == 0.25
    assert blocks.Gain(2.0).linear_delay() is None
