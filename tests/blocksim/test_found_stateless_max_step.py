"""Found by the block-library work: a model without continuous states ignores max_step.

With no continuous state the run uses the NoStates stepper, which jumps from one
sample hit (or t_final) to the next in a single step. A continuous-time output
(Sine → Abs) is then recorded only at t_start and t_final, and zero crossings
between them are missed when the signal has the same sign at both ends.
Workaround in the block tests: put an Integrator in the diagram.
Fixed: the NoStates stepper now advances at most max_step (variable-step runs).
"""

import numpy as np

import blocks
from blocksim import Diagram, simulate


def test_stateless_model_steps_at_most_max_step():
    d = Diagram("stateless")
    d.add("s", blocks.Sine(frequency=2.0, phase=0.1))
    d.add("a", blocks.Abs())
    d.connect("s", "a")
    r = simulate(d, t_final=4.0, solver="rk45")
    # max_step defaults to (t_final - t_start)/50 = 0.08 s
    assert np.max(np.diff(r.t)) <= 0.08 + 1e-12
    # sin(2t + 0.1) = 0 at t = (kπ − 0.1)/2: two crossings in (0, 4)
    assert r.stats["events"] == 2
