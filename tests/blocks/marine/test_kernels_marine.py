"""The sea-state blocks' kernels (block contract point 11) compile under numba and give
the values of the same functions in Python (the normal mode, validated against the
spectra and the spline in the other marine tests): SeaState before, during and after
its ramp and without one; SeaStateFromTable inside its time range and held outside it,
and its out-of-range error in both modes."""

import os

import pytest
from kernel_check import assert_compiled_equals_python, compiled, kernels_of

from blocks.marine import SeaState, SeaStateFromTable

SAMPLE = os.path.join(os.path.dirname(SeaStateFromTable.example()["file"]), "sample_motion.csv")


@pytest.mark.parametrize("ramp_time", [0.0, 20.0])
def test_sea_state(ramp_time):
    block = SeaState(n_components=40, ramp_time=ramp_time)
    for t in (-1.0, 0.0, 7.5, 20.0, 63.2):
        assert_compiled_equals_python(block, "outputs", t, (), None, None)


def test_sea_state_from_table():
    held = SeaStateFromTable(SAMPLE, out_of_range="hold")
    start, end = held.table.t_start, held.table.t_end
    for t in (start, 0.37 * start + 0.63 * end, end, start - 1.0, end + 1.0):
        assert_compiled_equals_python(held, "outputs", t, (), None, None)
    strict = SeaStateFromTable(SAMPLE)
    assert_compiled_equals_python(strict, "outputs", 0.5 * (start + end), (), None, None)
    kernel = kernels_of(strict)["outputs"]
    with pytest.raises(ValueError, match=rf"SeaStateFromTable: t = {end + 1:g} s is outside "
                                         rf"the recorded time \[{start:g}, {end:g}\] s"):
        kernel(end + 1.0, (), None, None)
    with pytest.raises(ValueError, match="SeaStateFromTable: t is outside the recorded time"):
        compiled(kernel.function)(end + 1.0, (), None, None, *kernel.params)
