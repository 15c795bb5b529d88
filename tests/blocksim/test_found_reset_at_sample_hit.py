"""Found by the block-library work: a zero-crossing signal that jumps at a sample hit
(or in another block's event action) is not seen.

After a sample hit the loop recomputes the zero-crossing signals from the new held
values and starts the next step from them, so a trigger driven by a discrete signal
(here a ZeroOrderHold of a Step, jumping 0 → 1 at the hit t = 2 s) never crosses
within a step and its event never runs. Simulink compares such triggers with their
value at the previous major step. A fix: compare the signals before and after a hit
(and before and after an event action) and fire those that crossed, iterating while
events fire. (The standard library's Integrator reset and HitCrossing work around it
by comparing with the value at the last major step themselves.)

Fixed: the loop re-integrates from the step start to just before a located crossing,
and compares zero-crossing signals across sample hits and event actions.
"""

import numpy as np
import pytest

import blocks
from blocksim import Diagram, simulate


def resettable_clock():
    """x' = 1, reset to 0 when the input rises through 0."""
    return blocks.SFunction(output=lambda t, u, x, d: float(x[0]), feedthrough=False,
                            derivative=lambda t, u, x, d: np.array([1.0]), x0=[0.0],
                            n_zero_crossings=1, directions="rising",
                            zero_crossings=lambda t, u, x, d: np.array([u[0] - 0.5]),
                            event=lambda t, u, x, d, fired: (np.array([0.0]), None))


def test_trigger_from_a_discrete_signal_fires():
    d = Diagram("discrete_trigger")
    d.add("s", blocks.Step(1.2))
    d.add("z", blocks.ZeroOrderHold(1.0))
    d.add("c", resettable_clock())
    d.connect("s", "z")
    d.connect("z", "c")
    r = simulate(d, t_final=3.0, solver="rk45")
    # the held step rises through 0.5 at t = 2 s: reset then, so x(3) = 1
    assert r["c.out1"][-1] == pytest.approx(1.0, abs=1e-9)
