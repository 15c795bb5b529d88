"""A run continued from result.final_state equals one uninterrupted run."""

import numpy as np
import pytest

import blocks
from blocksim import Diagram, simulate
from engine_helpers import Counter


def plant_with_discrete_controller():
    # A sampled P controller on a lag, plus a unit delay and a counter: continuous,
    # discrete and held state all have to survive the split.
    d = Diagram("split")
    d.add("r", blocks.Sine(amplitude=1.0, frequency=2.0))
    d.add("e", blocks.Sum("+-"))
    d.add("zoh", blocks.ZeroOrderHold(0.1))
    d.add("kp", blocks.Gain(3.0))
    d.add("delay", blocks.UnitDelay(sample_time=0.1))
    d.add("ps", blocks.Sum("+-"))
    d.add("y", blocks.Integrator(0.2))
    d.add("n", Counter(sample_time=0.25))
    d.connect("r", "e.in1")
    d.connect("y", "e.in2")
    d.connect("e", "zoh")
    d.connect("zoh", "kp")
    d.connect("kp", "delay")
    d.connect("delay", "ps.in1")
    d.connect("y", "ps.in2")
    d.connect("ps", "y")
    return d


@pytest.mark.parametrize("solver,opts", [("rk4", {"dt": 0.05}), ("rk45", {"rtol": 1e-9, "atol": 1e-12})])
@pytest.mark.parametrize("t_split", [1.0, 1.03])   # on a sample hit, and between hits
def test_continued_run_equals_uninterrupted(solver, opts, t_split):
    if solver == "rk4" and t_split == 1.03:
        t_split = 1.05   # fixed-step runs split on their grid
    model = plant_with_discrete_controller().compile()
    whole = simulate(model, t_final=2.0, solver=solver, **opts)
    first = simulate(model, t_final=t_split, solver=solver, **opts)
    second = simulate(model, t_final=2.0, solver=solver, initial_state=first.final_state, **opts)
    assert second.t[0] == t_split
    for name in ("y.out", "delay.out", "zoh.out", "n.count"):
        # compare on the uninterrupted run's times after the split
        sel = whole.t >= t_split
        if solver == "rk4":
            assert np.allclose(whole.t[sel], second.t[-sel.sum():], rtol=0, atol=1e-12)
            assert np.allclose(whole[name][sel], second[name][-sel.sum():], rtol=0, atol=1e-13)
        else:
            assert abs(whole[name][-1] - second[name][-1]) < 1e-8
