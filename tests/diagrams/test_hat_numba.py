"""The numba anchors of the flagship (benchmarks/hat_numba.py) compute HatReference's RHS.

The expected values come from benchmarks/hat_reference.py's HatReference.__call__, the
independent hand-written numpy transcription of the diagram (itself checked against the
diagram in test_hat_reference.py). The numba RHS, and numbalsoda's cfunc over the same
core, must equal it to rounding at the rest state and at realistic perturbations of it,
at t = 0, inside the sea's 10-s ramp (5 s) and after it (50 s).
"""

import ctypes
import os
import sys
import warnings

import numpy as np
import pytest

import blocksim

HERE = os.path.dirname(__file__)
sys.path.insert(0, os.path.join(HERE, "..", "..", "benchmarks"))
import hat_numba  # noqa: E402
from hat_reference import HatReference  # noqa: E402

DIAGRAM = os.path.join(HERE, "..", "..", "diagrams", "hat.yaml")
TIMES = (0.0, 5.0, 50.0)
# perturbation sizes by state: q_des (rad), controller integral and filter, spools,
# pressures (Pa), q (rad), q̇ (rad/s)
SIZES = np.r_[[1e-2] * 3, [1e-4, 1e-3] * 3, [2e-2, 1e5, 1e5] * 3, [1e-2] * 3, [5e-2] * 3]


def points():
    """(t, x): the rest state and three random perturbations of it, at each of TIMES."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        x0 = blocksim.simulate(blocksim.load(DIAGRAM), t_final=0.01).states[0]
    rng = np.random.default_rng(25)
    states = [x0] + [x0 + SIZES * rng.standard_normal(24) for _ in range(3)]
    return [(t, x) for t in TIMES for x in states]


def assert_same(got, expected):
    """Each component within 1e-10 of that component's largest magnitude over the points."""
    got, expected = np.array(got), np.array(expected)
    scale = np.max(np.abs(expected), axis=0)
    assert np.all(scale > 0)
    assert np.all(np.abs(got - expected) <= 1e-10 * scale), \
        np.max(np.abs(got - expected) / scale, axis=0)


@pytest.mark.slow   # numba compiles the anchor's RHS: ~10 s of a test worker
def test_numba_rhs_equals_the_hand_written_numpy_rhs():
    ref, rhs = HatReference(seed=1), hat_numba.make_rhs(seed=1)
    pts = points()
    assert_same([rhs(t, x) for t, x in pts], [ref(t, x) for t, x in pts])
    # a strided x, as scipy's numerical Jacobian passes it
    t, x = pts[-1]
    strided = np.stack([x, x], axis=1)[:, 0]
    assert np.array_equal(rhs(t, strided), rhs(t, x))


@pytest.mark.slow   # numba compiles the cfunc with the core linked in: about 10 s alone
def test_numbalsoda_cfunc_equals_the_hand_written_numpy_rhs():
    pytest.importorskip("numbalsoda", reason="numbalsoda not installed (the bench extra)")
    ref, cfunc = HatReference(seed=2, heading=1.0), hat_numba.lsoda_rhs()
    data = hat_numba.lsoda_data(seed=2, heading=1.0)
    pts = points()
    got = []
    for t, x in pts:
        u, du = np.ascontiguousarray(x), np.empty(24)
        cfunc.ctypes(t, *(a.ctypes.data_as(ctypes.POINTER(ctypes.c_double))
                          for a in (u, du, data)))
        got.append(du)
    assert_same(got, [ref(t, x) for t, x in pts])
    assert data[0] == len(pts)        # the cfunc counts its evaluations
