"""The flagship diagram against a hand-written monolithic RHS of the same equations.

benchmarks/hat_reference.py transcribes every block's equations once more by hand into
one function (sharing only the arm's generated dynamics and the sea's sinusoids). From
the same initial state, the two must give the same trajectory: an independent check of
the diagram's wiring, signs, units and block equations.
"""

import os
import sys

import numpy as np
from scipy.integrate import solve_ivp

import blocksim

HERE = os.path.dirname(__file__)
sys.path.insert(0, os.path.join(HERE, "..", "..", "benchmarks"))
from hat_reference import HatReference  # noqa: E402

DIAGRAM = os.path.join(HERE, "..", "..", "diagrams", "hat.yaml")


def test_diagram_equals_the_hand_written_model():
    diagram = blocksim.load(DIAGRAM)
    grid = np.linspace(0.0, 4.0, 41)
    r = blocksim.simulate(diagram, t_final=4.0, solver="radau", rtol=1e-10, atol=1e-10,
                          output_times=grid)
    ref = HatReference(seed=1)
    x0 = r.states[0]
    # the reference's own RHS at the rest state is zero too: same equations
    assert np.max(np.abs(ref(0.0, x0)[3:])) < 1e-6 * np.maximum(1.0, np.abs(x0[3:])).max()
    sol = solve_ivp(ref, (0.0, 4.0), x0, method="Radau", rtol=1e-10, atol=1e-10, t_eval=grid)
    assert sol.success
    # by 4 s the hand's sine waves (and the sea fading in) have moved the tip by millimetres
    assert np.ptp(r["arm.tip"][:, 2]) > 1e-3
    assert np.max(np.abs(ref.tip(sol.y.T) - r["arm.tip"])) < 1e-8
    # pressures (Pa) agree to within a part in 1e7 of their size
    assert np.max(np.abs(sol.y.T[:, 9:18] - r.states[:, 9:18]) / 2e7) < 1e-7
