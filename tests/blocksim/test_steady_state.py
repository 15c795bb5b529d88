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


def tank():
    """h' = 0.5 − 0.3·√h (a tank filled at a constant rate, drained through an orifice):
    at rest √h = 5/3, h = 25/9."""
    d = Diagram("tank")
    d.add("h", blocks.Integrator(1.0))
    d.add("net", blocks.Fcn(expression="0.5 - 0.3 * sqrt(abs(u))"))
    d.connect("h", "net")
    d.connect("net", "h")
    return d


@pytest.mark.parametrize("bounds", [{"h": [0.0, 10.0]}, None])
def test_the_compiled_jacobian_gives_the_same_rest_state(monkeypatch, bounds):
    """The accelerated mode's steady state takes scipy's '2-point' Jacobian in one
    compiled call of its columns (trim._columns_jacobian, bounded for dogbox, unbounded
    for lm); the reference is least_squares with jac='2-point': on this tank the same
    rest state to the bit, and the analytic one."""
    from blocksim.run import trim
    model = tank().compile()
    options = dict(t_final=1e-3, mode="accelerated", steady_state={"bounds": bounds})
    used = []
    real = trim._columns_jacobian
    monkeypatch.setattr(trim, "_columns_jacobian", lambda *a: used.append(1) or real(*a))
    compiled = simulate(model, **options)
    assert used
    monkeypatch.setattr(trim, "_columns_jacobian", lambda *a: "2-point")
    reference = simulate(model, **options)
    assert np.array_equal(compiled.states[0], reference.states[0])
    assert compiled.states[0][0] == pytest.approx(25.0 / 9.0, rel=1e-12)


def test_the_columns_jacobian_is_scipys_2_point_difference():
    """trim._columns_jacobian against scipy's approx_derivative (the difference
    least_squares takes for jac='2-point'), bit for bit: free states 0, 2, 3 of four,
    one of them at its upper bound (the step turns one-sided), and without bounds."""
    from scipy.optimize._numdiff import approx_derivative

    from blocksim.run.trim import _columns_jacobian
    x0 = np.array([0.3, -2.0, 1.0, 7.5])
    free = np.array([0, 2, 3])

    def f(x):   # any smooth map of the whole state, column by column
        return np.array([np.sin(x[0]) * x[2], x[3] ** 2 - x[1], np.exp(x[0] - x[3])])

    def residual(z):
        x = x0.copy()
        x[free] = z
        return f(x)

    def columns(X):
        return np.stack([f(X[:, j]) for j in range(X.shape[1])], axis=1)

    z = np.array([0.31, 1.2, 8.0])
    lo, hi = np.array([0.0, 0.0, 0.0]), np.array([1.0, 2.0, 8.0])
    for bounds in ((lo, hi), (-np.inf, np.inf)):
        expected = approx_derivative(residual, z, method="2-point", bounds=bounds)
        assert np.array_equal(_columns_jacobian(columns, x0, free, bounds)(z), expected)
