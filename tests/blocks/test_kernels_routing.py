"""The routing blocks' kernels (block contract point 11) compiled by numba give the values
of the same functions run as plain Python (the normal mode). The spot values are the
blocks' definitions (row-major flattening, 0-based indices; Simulink's Signal Routing
library). A Mux, a Concatenate and a Demux split by a count choose their kernels by the
input shapes (`shape_kernels`)."""

import numpy as np

import pytest

from blocks import Concatenate, Demux, Mux, RateTransition, Selector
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
    assert "outputs" not in kernels_of(Demux(split=3))     # a count: by the input's shape


def test_demux_by_a_count_takes_its_kernels_from_the_input_shape():
    v = M.ravel()
    for i in range(6):     # six scalars, as split=[1]*6 would give
        assert check(Demux(split=6), f"out{i + 1}", 0.0, (v,), None, None) == v[i]
    np.testing.assert_array_equal(check(Demux(split=2), "out2", 0.0, (v,), None, None),
                                  [4.0, 5.0, 6.0])
    assert Demux(split=2).outputs(0.0, (v,), None, None)[0].tolist() == [1.0, 2.0, 3.0]
    assert Demux(split=[1, 2]).shape_kernels(((3,),)) == {}     # sizes: kernels at setup


def test_mux_of_scalars_of_vectors_or_of_a_mix_is_a_kernel():
    np.testing.assert_array_equal(check(Mux(inputs=3), "outputs", 0.0, (1.0, 2.0, 3.0),
                                        None, None), [1.0, 2.0, 3.0])
    np.testing.assert_array_equal(check(Mux(inputs=2), "outputs", 0.0, (A([1.0, 2.0]),
                                                                        A([3.0])), None, None),
                                  [1.0, 2.0, 3.0])
    # a mix of scalars, vectors and matrices, flattened row-major in port order
    np.testing.assert_array_equal(check(Mux(inputs=3), "outputs", 0.0, (1.0, A([2.0, 3.0]), M),
                                        None, None), [1.0, 2.0, 3.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0])
    np.testing.assert_array_equal(Mux(inputs=2).outputs(0.0, (1.0, A([2.0, 3.0])), None, None),
                                  [1.0, 2.0, 3.0])
    # more than six of mixed dimensions: Python (numba indexes such a tuple by constants only)
    seven = ((),) * 6 + ((2,),)
    assert Mux(inputs=7).shape_kernels(seven) == {}
    np.testing.assert_array_equal(
        Mux(inputs=7).outputs(0.0, (0.0,) * 6 + (A([1.0, 2.0]),), None, None),
        [0.0] * 6 + [1.0, 2.0])


def test_rate_transition_hold_and_delay():
    hold = RateTransition(mode="hold", sample_time=0.1)
    assert check(hold, "outputs", 0.0, (2.0,), None, None) == 2.0
    assert "update" not in kernels_of(hold) and not hold.has_update()
    delay = RateTransition(mode="delay", x0=1.0, sample_time=0.1)
    assert check(delay, "outputs", 0.0, (2.0,), None, 1.0) == 1.0      # the held sample
    assert check(delay, "update", 0.0, (2.0,), None, 1.0) == 2.0
    assert delay.has_update()


def test_concatenate_joins_vectors_and_scalars_or_matrices_along_an_axis():
    """numpy's concatenate (scalars as 1-element vectors): the definitions' values."""
    np.testing.assert_array_equal(
        check(Concatenate(inputs=3), "outputs", 0.0, (A([1.0, 2.0]), 3.0, A([4.0])), None,
              None), [1.0, 2.0, 3.0, 4.0])
    np.testing.assert_array_equal(
        check(Concatenate(inputs=2, axis=1), "outputs", 0.0, (M, M), None, None),
        [[1.0, 2.0, 3.0, 1.0, 2.0, 3.0], [4.0, 5.0, 6.0, 4.0, 5.0, 6.0]])


@pytest.mark.slow
def test_concatenate_other_shapes():
    check(Concatenate(inputs=2), "outputs", 0.0, (M, M), None, None)          # axis 0
    check(Concatenate(inputs=1), "outputs", 0.0, (2.0,), None, None)
    check(Concatenate(inputs=2), "outputs", 0.0, (A([1.0]), A([2.0, 3.0])), None, None)
    many = tuple(float(i) for i in range(7)) + (A([7.0, 8.0]),)
    assert Concatenate(inputs=8).shape_kernels(tuple(np.shape(v) for v in many)) == {}
    np.testing.assert_array_equal(Concatenate(inputs=8).outputs(0.0, many, None, None),
                                  np.arange(9.0))
    for n in (4, 5, 6):
        check(Mux(inputs=n), "outputs", 0.0, (1.0,) * (n - 1) + (A([2.0, 3.0]),), None, None)
    check(Mux(inputs=7), "outputs", 0.0, (M,) * 7, None, None)     # one type: a loop
