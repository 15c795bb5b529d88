"""Found by the block-library work: with a fixed-step solver, a zero-crossing event at a
sample hit drops that hit.

A Step at t = 0.3 s (an event located at the grid point) and a counter sampled every
0.1 s: after the event the loop continues with no hits, and the next stop is the next
grid point, so the discrete blocks never run at t = 0.3 s — a DiscretePID or a
DiscreteIntegrator then silently loses a sample. Variable-step solvers are not
affected (the next stop is the pending hit itself).
Fixed: after an event the loop takes any sample hit that falls on the event's instant.
"""

import pytest

import blocks
from blocksim import Diagram, simulate


def counter_and_step(step_time):
    d = Diagram("hits")
    d.add("s", blocks.Step(step_time))
    d.add("i", blocks.Integrator())
    d.add("n", blocks.SFunction(output=lambda t, u, x, d: float(d[0]),
                                update=lambda t, u, x, d: d + 1.0, inports=0, outports=1,
                                d0=[0.0], sample_time=0.1, feedthrough=False))
    d.connect("s", "i")
    return d


@pytest.mark.parametrize("solver, options", [("rk45", {}), ("rk4", {"dt": 0.1})])
def test_counter_off_the_event(solver, options):
    r = simulate(counter_and_step(0.35), t_final=1.0, solver=solver, **options)
    assert r["n.out1"][-1] == 10.0        # updates at 0, 0.1, ..., 0.9 before t = 1


def test_counter_with_an_event_at_a_hit_fixed_step():
    r = simulate(counter_and_step(0.3), t_final=1.0, solver="rk4", dt=0.1)
    assert r["n.out1"][-1] == 10.0
