"""The accelerated mode under scipy's variable-step methods (issue 17): the implicit
methods take their finite-difference Jacobian from one compiled call over all columns
(scipy's own num_jac, as in the normal mode), solve with compiled substitutions, and
record output-grid rows in one compiled call per step. Expected values: the normal
mode (the reference) and, for the solves, `solvers/plain_lu.py`'s substitutions."""

import sys
from pathlib import Path

import numpy as np
import pytest
import scipy.linalg

import blocks
from blocksim import Diagram, SimulationError, simulate
from blocksim.accelerated.plain_lu import solve_lu_compiled
from blocksim.solvers.plain_lu import solve_lu_plain

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "examples"))
from msd_api import build as build_msd  # noqa: E402


# radau in the slow tier: on an output grid it is the native radau now (its own compiled
# module, ~20 s of CPU cold), whose steps and Jacobian evaluations equal scipy's in the
# fast tier's test_accelerated_native_variable.py::test_radau_on_robertson_...
@pytest.mark.parametrize("solver", [pytest.param("radau", marks=pytest.mark.slow), "bdf"])
def test_implicit_methods_take_the_normal_modes_steps(solver):
    # the same num_jac over the same RHS: the same Newton matrices, so the same steps,
    # evaluations and Jacobians as the normal mode, and its numbers to rounding
    options = dict(t_final=10.0, solver=solver, rtol=1e-8, atol=1e-10, output_step=0.5)
    normal = simulate(build_msd(), **options)
    accelerated = simulate(build_msd(), mode="accelerated", **options)
    for key in ("steps", "rhs_evaluations", "jacobian_evaluations"):
        assert accelerated.stats[key] == normal.stats[key], key
    assert normal.stats["jacobian_evaluations"] >= 1
    np.testing.assert_array_equal(accelerated.t, normal.t)
    np.testing.assert_allclose(accelerated.states, normal.states, rtol=1e-12, atol=1e-300)
    np.testing.assert_allclose(accelerated["x.out"], normal["x.out"], rtol=1e-12, atol=1e-300)


@pytest.mark.parametrize("dtype", [float, complex])
def test_compiled_solves_equal_the_plain_substitutions(dtype):
    # real systems: the same operations in the same order, so the same bits; complex
    # ones: numpy's complex multiply uses fused multiply-adds, so the last bits differ
    rng = np.random.default_rng(7)
    for n in (1, 2, 5, 24):
        a = rng.normal(size=(n, n)) + (1j * rng.normal(size=(n, n)) if dtype is complex else 0)
        b = rng.normal(size=n) + (1j * rng.normal(size=n) if dtype is complex else 0)
        factors = scipy.linalg.lu_factor(a)
        expected = solve_lu_plain(factors, b)
        got = solve_lu_compiled(factors, b)
        assert got.dtype == expected.dtype
        if dtype is float:
            np.testing.assert_array_equal(got, expected)
        else:
            np.testing.assert_allclose(got, expected, rtol=1e-12)
        np.testing.assert_allclose(a @ got, b, rtol=1e-9, atol=1e-12)


def scoped_lag():
    """y' = sin(2t) − y, logged through a Scope of every 2nd recorded row."""
    d = Diagram("scoped_lag")
    d.add("src", blocks.Sine(frequency=2.0))
    d.add("lag", blocks.TransferFunction(num=[1.0], den=[1.0, 1.0]))
    d.add("scope", blocks.Scope(name="seen", decimation=2))
    d.connect("src", "lag")
    d.connect("lag", "scope")
    return d


# slow: the native radau's own module for this diagram (~25 s of CPU cold); the fast
# tier's test_accelerated_native_variable.py::test_radau_on_robertson_... checks the grid
# rows and a Scope's log of the native radau against the normal mode's
@pytest.mark.slow
def test_output_grid_rows_and_scope_logs_within_variable_steps():
    options = dict(t_final=3.0, solver="radau", rtol=1e-8, atol=1e-10, output_step=0.01)
    normal = simulate(scoped_lag(), **options)
    accelerated = simulate(scoped_lag(), mode="accelerated", **options)
    assert accelerated.stats["steps"] == normal.stats["steps"] < 301   # several rows a step
    np.testing.assert_array_equal(accelerated.t, normal.t)
    np.testing.assert_allclose(accelerated.t, np.linspace(0.0, 3.0, 301), rtol=0, atol=1e-12)
    for name in normal.names:
        np.testing.assert_allclose(accelerated[name], normal[name], rtol=1e-10, atol=1e-14)
    times, values = accelerated.logs["seen"]
    np.testing.assert_array_equal(times, normal.logs["seen"][0])
    np.testing.assert_allclose(values, normal.logs["seen"][1], rtol=1e-10, atol=1e-14)
    # y(t) = (2e^{−t} + sin 2t − 2 cos 2t)/5 from y(0) = 0
    exact = (2 * np.exp(-times) + np.sin(2 * times) - 2 * np.cos(2 * times)) / 5
    np.testing.assert_allclose(values, exact, rtol=0, atol=1e-7)


@pytest.mark.filterwarnings("ignore::blocksim.BlocksimWarning")
def test_a_non_finite_grid_row_fails_as_in_the_normal_mode():
    # sqrt(x) with x = 0.25 − t: NaN first at the grid time 0.251 s, inside a step (a
    # 1-vector: numpy's sqrt gives NaN in both modes, where math.sqrt raises in Python)
    d = Diagram("root")
    d.add("slope", blocks.Constant(value=[-1.0]))
    d.add("x", blocks.Integrator(x0=[0.25]))
    d.add("root", blocks.MathFunction(function="sqrt"))
    d.connect("slope", "x")
    d.connect("x", "root")
    messages = []
    for mode in ("normal", "accelerated"):
        with pytest.raises(SimulationError) as err:
            simulate(d, t_final=1.0, solver="radau", output_step=0.001, mode=mode)
        messages.append(str(err.value))
    assert messages[0] == messages[1]
    assert "is not finite at t = 0.251 s" in messages[0]


@pytest.mark.slow
def test_the_flagship_120_s_under_radau_in_both_modes():
    # the 1e-6 mm on the flagship's 120-s traces, under its own solver: at
    # rtol 1e-9 (the validation's reference tolerance) the two modes' tips agree to
    # 4e-10 m; at rtol 1e-6 rounding differences grow through scipy's step-size control
    # to the tolerance's size (5e-7 m, below that run's own error of 6.7e-7 m), which
    # is why this is checked at the tight tolerance
    from blocksim import load
    model = load(str(ROOT / "diagrams" / "hat.yaml")).compile()
    options = dict(t_final=120.0, solver="radau", rtol=1e-9, atol=1e-9)
    normal = simulate(model, **options)
    accelerated = simulate(model, mode="accelerated", **options)
    assert accelerated.stats["mode"] == "accelerated"   # compiled, not the normal mode's run
    assert accelerated.stats["native_steps"] >= accelerated.stats["steps"] - 2
    np.testing.assert_array_equal(accelerated.t, normal.t)   # the file's 50-ms grid
    assert np.max(np.abs(accelerated["arm.tip"] - normal["arm.tip"])) <= 1e-9
