"""diagrams/one_dof_platform.yaml against the chapter's 1-DOF equation derived by hand."""

import math
import os

import numpy as np
from scipy.integrate import solve_ivp
from test_robotics_one_dof import hand_qdd

import blocksim

DIAGRAM = os.path.join(os.path.dirname(__file__), "..", "..", "..", "diagrams",
                       "one_dof_platform.yaml")


def test_diagram_file_follows_the_hand_derived_equation():
    diagram = blocksim.load(DIAGRAM)
    p = diagram.parameters
    # the hand derivation's constants are the file's (L, M, Iz, g of that test module)
    assert (p["L"], p["M"], p["Iz"], p["g"]) == (1.3, 7.5, 0.42, 9.81)
    grid = np.linspace(0.0, 10.0, 101)
    r = blocksim.simulate(diagram, output_times=grid)
    amp = np.zeros(6)
    amp[1], amp[3], amp[4] = p["pitch_amplitude"], p["heave_amplitude"], p["surge_amplitude"]
    w = np.ones(6)
    w[1], w[3], w[4] = p["w_pitch"], p["w_heave"], p["w_surge"]

    def sea(t):   # displacement A sin(wt), rate A w cos(wt), acceleration -A w² sin(wt)
        return np.concatenate([amp * np.sin(w * t), amp * w * np.cos(w * t),
                               -amp * w**2 * np.sin(w * t)])
    assert np.allclose(r["sea.out"][37], sea(grid[37]), atol=1e-12)
    x0, z0 = p["pivot"][0], p["pivot"][2]
    sol = solve_ivp(lambda t, y: [y[1], hand_qdd(y[0], y[1], 0.0, sea(t), x0, z0)],
                    (0.0, 10.0), [p["q0"], 0.0], method="DOP853", rtol=1e-12, atol=1e-12,
                    t_eval=grid)
    assert np.max(np.abs(r["link.q"][:, 0] - sol.y[0])) < 1e-8
    # and the link really swings through the platform's motion
    assert np.ptp(r["link.q"][:, 0]) > 1.0 and math.isfinite(r["link.q"][-1, 0])
