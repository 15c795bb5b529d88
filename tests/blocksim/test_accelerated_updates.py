"""Blocks that update their work state at every major step (a continuous rate) inside
the accelerated mode's native fixed-step segment (issue 17): the same rows as the
normal mode's loop, which runs the updates in Python (the reference), to 1e-10, and
the physics (a rate limit, a delay) checked on the accelerated run. One diagram, so
one compile."""

import numpy as np
import pytest

import blocks
from blocksim import Diagram
from mode_check import assert_same, both


def updating_blocks(backlash=False):
    """A square wave (period 1 s) through a RateLimiter (±2/s) into a lag y' = r − y;
    beside it a sine through a TransportDelay (0.2 s, its start located by a zero
    crossing) into another lag; with `backlash`, a Backlash (play 0.2, modes and
    crossings) on the first lag and a Memory of it: work states updated at every major
    step."""
    d = Diagram("updating")
    d.add("src", blocks.SignalGenerator(waveform="square", amplitude=1.0,
                                          frequency=2 * np.pi))
    d.add("limit", blocks.RateLimiter(rising=2.0, falling=-2.0))
    d.add("lag", blocks.TransferFunction(num=[1.0], den=[0.1, 1.0]))
    d.connect("src", "limit")
    d.connect("limit", "lag")
    if backlash:
        d.add("play", blocks.Backlash(width=0.2))
        d.add("memory", blocks.Memory())
        d.connect("lag", "play")
        d.connect("play", "memory")
    d.add("sine", blocks.Sine(frequency=3.0))
    d.add("delay", blocks.TransportDelay(delay=0.2, initial_output=0.5, buffer_size=256))
    d.add("lag2", blocks.TransferFunction(num=[1.0], den=[0.1, 1.0]))
    d.connect("sine", "delay")
    d.connect("delay", "lag2")
    return d


@pytest.mark.parametrize("backlash", [False, pytest.param(True, marks=pytest.mark.slow)])
def test_per_step_updates_run_in_the_native_segment(backlash):
    normal, accelerated = both(updating_blocks(backlash), t_final=2.0, solver="rk4", dt=1e-3)
    assert_same(normal, accelerated, counts=True)
    # most steps native: the Python loop takes those at the square wave's edges (time
    # events), the crossings (the delay's start, the backlash's engagements) and the
    # step after each of them
    assert accelerated.stats["native_steps"] > 0.9 * normal.stats["steps"]
    t = accelerated.t
    # the limiter: the square wave is +1 until 0.5 s, then −1; the output falls from +1
    # at 2/s until the wave turns back at 1 s: r = 1 − 2(t − 0.5) on [0.5, 1]
    r = accelerated["limit.out"]
    ramp = (t > 0.5) & (t <= 1.0)
    np.testing.assert_allclose(r[ramp], 1 - 2 * (t[ramp] - 0.5), rtol=0, atol=1e-9)
    # the delay: out(t) = sin(3(t − 0.2)) once t − 0.2 is past the start (the 1-ms
    # history of a sine interpolated linearly: within h²/8·max|y''| = 1.1e-6), and its
    # initial output before
    y = accelerated["delay.out"]
    late = t > 0.3
    np.testing.assert_allclose(y[late], np.sin(3 * (t[late] - 0.2)), rtol=0, atol=1.2e-6)
    np.testing.assert_array_equal(y[t < 0.2], 0.5)
