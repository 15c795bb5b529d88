"""Found by the block-library work: the state at a located event comes from a step that
was integrated across the discontinuity.

A block whose output jumps as a function of t (here an S-function step) feeds an
Integrator, under rk45 with default tolerances: the solver step that passes t = 1 s
is accepted, the crossing is located by bisection on that step's dense output and the
state at the event is read from it — but that step's stages already saw the jumped
input. The integral is then off by far more than the tolerance (≈ 3e-4 here). Simulink
integrates only up to the located crossing. A fix: after locating t_e, redo the step
from t to the last bisection point before the crossing (all its stages see the old
value), then apply the event. (The standard library's time sources avoid this by
keeping their current segment as a mode.)

Fixed: the loop re-integrates from the step start to just before a located crossing,
and compares zero-crossing signals across sample hits and event actions.
"""

import numpy as np
import pytest

import blocks
from blocksim import Diagram, simulate


def pure_step(t, u, x, d):
    return 1.0 if t >= 1.0 else 0.0


def test_integral_of_a_jump_is_exact_at_default_tolerances():
    d = Diagram("step_integral")
    d.add("s", blocks.SFunction(output=pure_step, inports=0, outports=1,
                                n_zero_crossings=1, directions="rising",
                                zero_crossings=lambda t, u, x, d: np.array([t - 1.0])))
    d.add("i", blocks.Integrator())
    d.connect("s", "i")
    r = simulate(d, t_final=3.0, solver="rk45")
    # ∫ step = t − 1 after the step: piecewise linear, which every RK method integrates
    # exactly when its steps do not straddle the jump
    assert r["i.out"][-1] == pytest.approx(2.0, abs=1e-9)
