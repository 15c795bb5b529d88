"""The routing blocks' kernels (block contract point 11) compiled by numba give the values
of the same functions run as plain Python (the normal mode). The spot values are the
blocks' definitions (row-major flattening, 0-based indices; Simulink's Signal Routing
library). Mux, Concatenate and a Demux split by a count have no kernel: their outputs'
types depend on the input shapes, known only when the diagram is compiled."""

import numpy as np

from blocks import Demux, RateTransition, Selector
from tests.kernel_check import assert_compiled_equals_python as check, kernels_of

A = np.array
M = A([[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]])


def test_selector_one_index_gives_a_scalar_and_a_vector_of_indices_a_vector():
    assert check(Selector(indices=4), "outputs", 0.0, (M,), None, None) == 5.0
    assert check(Selector(indices=0), "outputs", 0.0, (7.0,), None, None) == 7.0
    np.testing.assert_array_equal(
        check(Selector(indices=[5, 0, 1]), "outputs", 0.0, (M,), None, None), [6.0, 1.0, 2.0])


def test_demux_by_sizes_gives_each_part_its_kernel():
    demux = Demux(split=[1, 3, 2])
    v = M.ravel()
    assert check(demux, "out1", 0.0, (v,), None, None) == 1.0
    np.testing.assert_array_equal(check(demux, "out2", 0.0, (v,), None, None), [2.0, 3.0, 4.0])
    np.testing.assert_array_equal(check(demux, "out3", 0.0, (v,), None, None), [5.0, 6.0])
    assert "outputs" not in kernels_of(Demux(split=3))     # a count: Python, by shapes


def test_rate_transition_hold_and_delay():
    hold = RateTransition(mode="hold", sample_time=0.1)
    assert check(hold, "outputs", 0.0, (2.0,), None, None) == 2.0
    assert "update" not in kernels_of(hold) and not hold.has_update()
    delay = RateTransition(mode="delay", x0=1.0, sample_time=0.1)
    assert check(delay, "outputs", 0.0, (2.0,), None, 1.0) == 1.0      # the held sample
    assert check(delay, "update", 0.0, (2.0,), None, 1.0) == 2.0
    assert delay.has_update()
