"""Fixed-step solvers (ode1..ode5) on y' = -y against their exact one-step maps."""

import numpy as np
import pytest

import blocks
from blocksim import Diagram, simulate


def decay(y0=1.0):
    d = Diagram("decay")
    d.add("y", blocks.Integrator(x0=y0))
    d.add("neg", blocks.Gain(-1.0))
    d.connect("y", "neg")
    d.connect("neg", "y")
    return d


# Expected y(1) with dt = 0.1: R(h)^10, R the method's stability polynomial at h = -0.1
# (Euler 1+z, Heun 1+z+z²/2, BS3 and RK4 the Taylor polynomial to order 3 and 4, DP5 the
# 5th-order Taylor polynomial plus its z⁶/600 term) — the values the issue quotes.
EXPECTED = {
    "euler": 0.3486784401,
    "heun": 0.3685409848,
    "bogacki_shampine": 0.3678628343,
    "rk4": 0.3678797744,
    "dormand_prince": 0.3678794424,
}


@pytest.mark.parametrize("solver", list(EXPECTED))
def test_decay_value_matches_one_step_map(solver):
    r = simulate(decay(), t_final=1.0, solver=solver, dt=0.1)
    assert r.t[-1] == 1.0
    assert abs(r["y.out"][-1] - EXPECTED[solver]) < 1e-10


@pytest.mark.parametrize("solver,order", [("euler", 1), ("heun", 2), ("bogacki_shampine", 3),
                                          ("rk4", 4), ("dormand_prince", 5)])
def test_observed_order_of_convergence(solver, order):
    # Global error against exp(-1) for halving steps: the ratio is 2^order.
    errors = []
    for dt in (0.1, 0.05, 0.025):
        r = simulate(decay(), t_final=1.0, solver=solver, dt=dt)
        errors.append(abs(r["y.out"][-1] - np.exp(-1.0)))
    observed = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all(np.abs(observed - order) < 0.15), observed


def test_simulink_aliases_select_the_same_solvers():
    a = simulate(decay(), t_final=1.0, solver="ode4", dt=0.1)
    assert abs(a["y.out"][-1] - EXPECTED["rk4"]) < 1e-10
    assert a.stats["solver"] == "rk4"
