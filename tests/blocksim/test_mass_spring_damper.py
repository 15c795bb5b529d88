"""The README's mass-spring-damper against its analytic steady state and solve_ivp."""

import math
import os
import sys

import numpy as np
from scipy.integrate import solve_ivp

from blocksim import simulate

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "examples"))
from msd_api import build  # noqa: E402


def test_steady_state_amplitude_and_phase():
    # m x'' + c x' + k x = sin(t): after the transient (decaying as exp(-c t / 2m), e^-25 at
    # 100 s) x = X sin(t - phi), X = 1/sqrt((k - m)² + c²), phi = atan2(c, k - m).
    m, c, k = 1.0, 0.5, 4.0
    X, phi = 1 / math.hypot(k - m, c), math.atan2(c, k - m)
    grid = np.linspace(90.0, 100.0, 201)
    r = simulate(build(m, c, k), t_final=100.0, solver="rk45", rtol=1e-10, atol=1e-12,
                 output_times=grid)
    assert np.max(np.abs(r["x.out"] - X * np.sin(grid - phi))) < 1e-7


def test_rk4_matches_an_independent_solve_ivp():
    r = simulate(build(), t_final=10.0, solver="rk4", dt=1e-3)
    ref = solve_ivp(lambda t, y: [y[1], math.sin(t) - 0.5 * y[1] - 4 * y[0]], (0, 10), [0, 0],
                    method="DOP853", rtol=1e-12, atol=1e-14)
    assert abs(r["x.out"][-1] - ref.y[0, -1]) < 1e-10
