"""Blocks converted to kernels (block contract point 11) run compiled end to end: a small
diagram of them gives the same Result accelerated as in the normal mode (the reference,
whose blocks' values their own tests check against definitions), on rk4 to 1e-10
relative (issue 17), with no fallback warning (every callback compiled). Slow tier (~12 s
of compiling cold): the fast tier checks each kernel compiled against Python
(tests/blocks/test_kernels_*.py) and that no callback of any block falls back
(test_every_block_accelerated.py)."""

import numpy as np
import pytest

import blocks
from blocksim import BlocksimWarning, Diagram
from mode_check import assert_same, both


def library_a():
    """A table-driven reference r(t) (FromTable, its breakpoints scheduled), shaped by a
    Lookup1D, switched against seeded noise (WhiteNoise at 50 ms) by a Sine control;
    a mixed Mux (scalar and vector) feeds a MinMax (its kink located) and a DotProduct;
    a discrete PID with clamping drives an integrator (continuous state: native steps);
    a LookupND reads r and the control, a Concatenate joins it to the vector constant."""
    d = Diagram("library_a")
    d.add("r", blocks.FromTable([0.0, 0.3, 0.6, 1.0], [0.0, 1.0, -0.5, 0.25]))
    d.add("shape", blocks.Lookup1D(breakpoints=[-1.0, 0.0, 0.5, 1.0],
                                   table=[-2.0, 0.0, 0.25, 1.5]))
    d.add("noise", blocks.WhiteNoise(power=1e-3, sample_time=0.05, seed=7))
    d.add("control", blocks.Sine(frequency=9.0))
    d.add("switch", blocks.Switch(threshold=0.2, criterion="u2 > threshold"))
    d.add("c", blocks.Constant([0.5, -0.25]))
    d.add("mux", blocks.Mux(inputs=2))
    d.add("peak", blocks.MinMax(function="max"))
    d.add("w", blocks.Constant([1.0, 2.0, -1.0]))
    d.add("dot", blocks.DotProduct())
    d.add("pid", blocks.DiscretePID(Kp=2.0, Ki=5.0, upper=0.8, lower=-0.8,
                                    anti_windup="clamping", sample_time=0.01))
    d.add("plant", blocks.Integrator())
    d.connect("r", "shape")
    d.connect("shape", "switch.in1")
    d.connect("control", "switch.in2")
    d.connect("noise", "switch.in3")
    d.connect("switch", "mux.in1")
    d.connect("c", "mux.in2")
    d.connect("mux", "peak")
    d.connect("mux", "dot.in1")
    d.connect("w", "dot.in2")
    d.connect("dot", "pid")
    d.connect("pid", "plant")
    d.add("grid", blocks.LookupND(breakpoints=[[0.0, 1.0], [-1.0, 0.0, 1.0]],
                                  table=[[0.0, 1.0, 3.0], [2.0, -1.0, 0.5]]))
    d.add("join", blocks.Concatenate(inputs=2))
    d.connect("r", "grid.in1")
    d.connect("control", "grid.in2")
    d.connect("grid", "join.in1")
    d.connect("c", "join.in2")
    return d


@pytest.mark.slow
def test_library_a_runs_compiled_with_no_fallback(recwarn):
    normal, accelerated = both(library_a(), t_final=1.0, solver="rk4", dt=1e-3)
    assert accelerated.stats["mode"] == "accelerated"
    assert not [str(w.message) for w in recwarn if issubclass(w.category, BlocksimWarning)]
    assert_same(normal, accelerated)
    # the noise is the seeded sequence in both modes: sample n held from n·50 ms on
    noise = blocks.WhiteNoise(power=1e-3, sample_time=0.05, seed=7)
    at = np.searchsorted(accelerated.t, [0.0, 0.5, 0.95])
    np.testing.assert_array_equal(accelerated["noise.out"][at],
                                  [noise.sample(0), noise.sample(10), noise.sample(19)])
