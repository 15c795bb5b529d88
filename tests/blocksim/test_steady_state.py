"""Steady-state initialisation: held states stay, the others make the derivatives vanish."""

import numpy as np
import pytest

import blocks
from blocksim import Diagram, SimulationError, simulate
from blocksim.run.trim import steady_state

M, K, KP, KI, R = 2.0, 50.0, 30.0, 10.0, 0.4


def pi_on_a_spring_mass():
    # m x'' = u - k x, u = Kp e + Ki z, z' = e, e = r - x.
    d = Diagram("pi")
    d.add("r", blocks.Constant(R))
    d.add("e", blocks.Sum("+-"))
    d.add("z", blocks.Integrator(0.0))
    d.add("kp", blocks.Gain(KP))
    d.add("ki", blocks.Gain(KI))
    d.add("u", blocks.Sum("++"))
    d.add("mass", blocks.SFunction(
        derivative=lambda t, u, x, _d: np.array([x[1], (u[0] - K * x[0]) / M]),
        output=lambda t, u, x, _d: x[0], x0=[R, 0.0], feedthrough=False))
    d.connect("r", "e.in1")
    d.connect("mass", "e.in2")
    d.connect("e", "z")
    d.connect("e", "kp")
    d.connect("z", "ki")
    d.connect("kp", "u.in1")
    d.connect("ki", "u.in2")
    d.connect("u", "mass")
    return d


def test_integrator_state_that_holds_the_mass():
    # At rest at x = r: e = 0, so u = Ki z must balance k r: z = k r / Ki.
    model = pi_on_a_spring_mass().compile()
    x = steady_state(model, hold=["mass"])
    z = x[model.block("z").x_start]
    assert z == pytest.approx(K * R / KI, rel=1e-12)
    r = simulate(model, t_final=5.0, solver="rk45", rtol=1e-10, atol=1e-12,
                 steady_state={"hold": ["mass"]})
    assert np.max(np.abs(r["mass.out1"] - R)) < 1e-10


def test_impossible_steady_state_says_which_derivatives_stay():
    # Holding the mass away from r while its integrator must stand still cannot work:
    # e ≠ 0 keeps z moving.
    d = pi_on_a_spring_mass()
    model = d.compile()
    x0 = model.x0.copy()
    x0[model.block("mass").x_start] = R + 0.1
    with pytest.raises(SimulationError) as err:
        steady_state(model, hold=["mass"], x0=x0)
    assert "no steady state found holding ['mass']: derivatives of z" in str(err.value)
