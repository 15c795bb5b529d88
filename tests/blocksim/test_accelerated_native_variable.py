"""The variable-step solvers compiled with the diagram (issue 25 §1): rk23, rk45, dop853,
radau and bdf run scipy's algorithms natively (blocksim/accelerated/native_rk.py,
native_radau.py, native_bdf.py). The expected values are the normal mode's, i.e. scipy's
own solvers on the same diagram (an independent implementation of the same algorithm), and the
published stiff test problems' reference values (Hairer & Wanner, Solving ODEs II, and
the Bari test set: Robertson, HIRES, Van der Pol).

Where the two modes' step counts differ, it is rounding: the derivatives are the same
expressions compiled by numba instead of evaluated by numpy, and sums (the stages'
combinations, the norms, LU's substitutions) are loops instead of BLAS, so values agree
to a few ulp; a step-size decision at the edge of a threshold (an error norm near 1, a
Newton rate near a test, radau's `factor < 1.2` keeping its LU) can then go the other
way and the two step sequences part, each still within the tolerance.
"""

import numpy as np
import pytest

import blocks
from blocksim import Diagram, simulate
from blocksim.accelerated import function_args, native_radau, variable_step


def ode(name, expression, x0):
    """x' = expression(u = x), as an Integrator fed back through an Fcn."""
    d = Diagram(name)
    d.add("x", blocks.Integrator(x0=list(x0)))
    d.add("f", blocks.Fcn(expression=expression))
    d.connect("x", "f")
    d.connect("f", "x")
    return d


def robertson(scope=False):
    """Robertson's chemical kinetics (Hairer & Wanner II, IV.1: stiff, 3 states); with
    `scope`, its state logged by a Scope 'seen' of every 2nd recorded row."""
    d = ode("robertson", "[-0.04 * u[0] + 1e4 * u[1] * u[2], "
                         "0.04 * u[0] - 1e4 * u[1] * u[2] - 3e7 * u[1] ** 2, "
                         "3e7 * u[1] ** 2]", [1.0, 0.0, 0.0])
    if scope:
        d.add("scope", blocks.Scope(name="seen", decimation=2))
        d.connect("x", "scope")
    return d


def hires():
    """HIRES (Schäfer 1975; Hairer & Wanner II, IV.10; Bari test set: 8 states)."""
    return ode("hires", "[-1.71 * u[0] + 0.43 * u[1] + 8.32 * u[2] + 0.0007, "
                        "1.71 * u[0] - 8.75 * u[1], "
                        "-10.03 * u[2] + 0.43 * u[3] + 0.035 * u[4], "
                        "8.32 * u[1] + 1.71 * u[2] - 1.12 * u[3], "
                        "-1.745 * u[4] + 0.43 * u[5] + 0.43 * u[6], "
                        "-280.0 * u[5] * u[7] + 0.69 * u[3] + 1.71 * u[4] - 0.43 * u[5] "
                        "+ 0.69 * u[6], "
                        "280.0 * u[5] * u[7] - 1.81 * u[6], "
                        "-280.0 * u[5] * u[7] + 1.81 * u[6]]",
                [1.0, 0, 0, 0, 0, 0, 0, 0.0057])


def van_der_pol(mu=1000.0):
    """Van der Pol's oscillator, y'' − mu (1 − y²) y' + y = 0, at mu = 1000 (stiff)."""
    return ode("vdp", f"[u[1], {mu!r} * (1 - u[0] ** 2) * u[1] - u[0]]", [2.0, 0.0])


def both(diagram, **options):
    normal = simulate(diagram, **options)
    accelerated = simulate(diagram, mode="accelerated", **options)
    return normal, accelerated


def assert_same_solver(normal, accelerated, rtol, atol, steps=0.05):
    """The native solver took the normal mode's steps (±`steps`), most of them natively,
    and its traces on the output grid agree within the tolerance."""
    n, a = normal.stats, accelerated.stats
    assert a["mode"] == "accelerated"
    assert abs(a["steps"] - n["steps"]) <= steps * n["steps"], (a["steps"], n["steps"])
    assert a["native_steps"] >= 0.9 * a["steps"] - 2
    np.testing.assert_array_equal(accelerated.t, normal.t)
    x_n, x_a = normal.states, accelerated.states
    bound = 10 * (rtol * np.abs(x_n).max(axis=0) + atol)   # a component's own scale
    assert np.all(np.abs(x_a - x_n) <= bound), np.abs(x_a - x_n).max(axis=0) / bound


# ---- fast tier: short spans ----------------------------------------------------------

# fast tier: one solver a problem (each diagram x solver family compiles its own segment,
# the first diagram the solver's functions too: ~15 s of CPU cold); the others in the
# slow tier
@pytest.mark.parametrize("solver", [pytest.param("rk23", marks=pytest.mark.slow), "rk45",
                                    pytest.param("dop853", marks=pytest.mark.slow)])
def test_explicit_methods_on_van_der_pol_take_scipys_steps(solver):
    # mu = 1000 over 0.05 s: the fast start-up transient, ~hundreds of explicit steps
    normal, accelerated = both(van_der_pol(), t_final=0.05, solver=solver, rtol=1e-6,
                               atol=1e-9, output_step=0.005)
    assert normal.stats["steps"] > 20
    assert accelerated.stats["steps"] == normal.stats["steps"]   # none differ here
    assert accelerated.stats["rejected_steps"] == normal.stats["rejected_steps"]
    assert accelerated.stats["rhs_evaluations"] == normal.stats["rhs_evaluations"]
    assert_same_solver(normal, accelerated, 1e-6, 1e-9)


@pytest.mark.parametrize("solver", [pytest.param("rk45", marks=pytest.mark.slow), "dop853"])
def test_explicit_methods_on_hires(solver):
    normal, accelerated = both(hires(), t_final=5.0, solver=solver, rtol=1e-6, atol=1e-10,
                               output_step=0.5)
    assert_same_solver(normal, accelerated, 1e-6, 1e-10)


def test_radau_on_robertson_takes_scipys_steps_and_the_published_values():
    # with a Scope: its log within the native steps is the normal mode's (the fast tier's
    # check of test_accelerated_variable_step.py::test_output_grid_rows_and_scope_logs_...)
    normal, accelerated = both(robertson(scope=True), t_final=40.0, solver="radau",
                               rtol=1e-6, atol=1e-10, output_step=4.0)
    assert accelerated.stats["steps"] == normal.stats["steps"]   # none differ here
    assert accelerated.stats["jacobian_evaluations"] == normal.stats["jacobian_evaluations"]
    assert_same_solver(normal, accelerated, 1e-6, 1e-10)
    times, values = accelerated.logs["seen"]
    np.testing.assert_array_equal(times, normal.logs["seen"][0])
    np.testing.assert_array_equal(times, accelerated.t[::2])   # every 2nd grid row
    np.testing.assert_array_equal(values, accelerated.states[::2])   # the Scope sees x
    bound = 10 * (1e-6 * np.abs(normal.states).max(axis=0) + 1e-10)
    assert np.all(np.abs(values - normal.logs["seen"][1]) <= bound)
    # Hairer & Wanner II, IV.1, Table 1.2 (Robertson at t = 40):
    # y = (0.7158270687, 9.185534765e-6, 0.2841637457)
    expected = [0.7158270687, 9.185534765e-6, 0.2841637457]
    np.testing.assert_allclose(accelerated.states[-1], expected, rtol=1e-5)
    assert abs(accelerated.states[-1].sum() - 1.0) < 1e-9   # mass is conserved


@pytest.mark.slow
def test_radau_on_hires_takes_scipys_steps():
    normal, accelerated = both(hires(), t_final=321.8122, solver="radau", rtol=1e-7,
                               atol=1e-10, output_step=321.8122 / 10)
    assert_same_solver(normal, accelerated, 1e-7, 1e-10)
    # the Bari test set's reference at t = 321.8122 (Mazzia & Magherini, HIRES: y1, y7, y8)
    np.testing.assert_allclose(accelerated.states[-1][[0, 6, 7]],
                               [0.7371312573325668e-3, 0.2849998395185769e-2,
                                0.2850001604814231e-2], rtol=1e-4)
    x = accelerated.states   # y7' + y8' = 0: their sum stays 0.0057
    np.testing.assert_allclose(x[:, 6] + x[:, 7], 0.0057, rtol=1e-9)


@pytest.mark.slow
def test_radau_on_van_der_pol_takes_scipys_steps():
    normal, accelerated = both(van_der_pol(), t_final=300.0, solver="radau", rtol=1e-6,
                               atol=1e-8, output_step=10.0)
    assert normal.stats["steps"] > 50   # the slow drift: large steps
    assert_same_solver(normal, accelerated, 1e-6, 1e-8)


# bdf (native_bdf.py, scipy's bdf.py): one problem in the fast tier, the others slow
@pytest.mark.parametrize("diagram, t_final, rtol, atol, reference", [
    # Hairer & Wanner II, IV.1, Table 1.2 (Robertson at t = 40)
    (robertson, 40.0, 1e-6, 1e-10, ([0, 1, 2], [0.7158270687, 9.185534765e-6, 0.2841637457])),
    # the Bari test set's reference at t = 321.8122 (Mazzia & Magherini, HIRES: y1, y7, y8)
    pytest.param(hires, 321.8122, 1e-7, 1e-10,
                 ([0, 6, 7], [0.7371312573325668e-3, 0.2849998395185769e-2,
                              0.2850001604814231e-2]), marks=pytest.mark.slow),
    pytest.param(van_der_pol, 300.0, 1e-6, 1e-8, None, marks=pytest.mark.slow)])
def test_bdf_takes_scipys_steps(diagram, t_final, rtol, atol, reference):
    normal, accelerated = both(diagram(), t_final=t_final, solver="bdf", rtol=rtol, atol=atol,
                               output_step=t_final / 10)
    # measured: the same steps and Jacobians as scipy's BDF on all three (Robertson 155,
    # HIRES 422, Van der Pol 115); Robertson's Newton iterations differ by rounding in
    # two evaluations of 394
    assert accelerated.stats["steps"] == normal.stats["steps"]
    assert accelerated.stats["jacobian_evaluations"] == normal.stats["jacobian_evaluations"]
    assert abs(accelerated.stats["rhs_evaluations"] - normal.stats["rhs_evaluations"]) <= 2
    assert_same_solver(normal, accelerated, rtol, atol)
    if reference is not None:
        index, values = reference
        np.testing.assert_allclose(accelerated.states[-1][index], values, rtol=1e-4)


# the same diagrams x solvers as the fast tests above: their compiled modules (the
# refine count is an argument of the segment, not in its source)
@pytest.mark.parametrize("solver, diagram, t_final, atol", [
    ("rk45", van_der_pol, 0.05, 1e-9), ("radau", robertson, 40.0, 1e-10)])
def test_refine_rows_are_written_natively_as_the_python_loop_writes_them(
        solver, diagram, t_final, atol, monkeypatch):
    # no output grid: Refine's 4 rows a step (the default), from the native segment
    d, options = diagram(), dict(t_final=t_final, solver=solver, rtol=1e-6, atol=atol)
    refined = simulate(d, mode="accelerated", **options)
    steps_only = simulate(d, mode="accelerated", refine=1, **options)
    n = refined.stats["steps"]
    assert n == steps_only.stats["steps"]   # the rows inside a step never change the steps
    assert refined.stats["native_steps"] == steps_only.stats["native_steps"] >= 0.9 * n - 2
    assert len(refined.t) == 4 * n + 1   # the start, then 3 rows inside each step and its end
    for got, want in ((refined.t, steps_only.t), (refined.values, steps_only.values),
                      (refined.states, steps_only.states)):
        np.testing.assert_array_equal(got[::4], want)   # the step rows, bit for bit
    # the Python loop's rows (output_grid.py's _record_grid) over the same native steps,
    # one step a call: the segment's rows are the same bits
    monkeypatch.setattr(variable_step, "run_segment", lambda run, t, x, S, g, b: (t, x, S, g))
    python = simulate(d, mode="accelerated", **options)
    assert python.stats["native_steps"] == 0 and python.stats["steps"] == n
    np.testing.assert_array_equal(refined.t, python.t)
    np.testing.assert_array_equal(refined.values, python.values)
    np.testing.assert_array_equal(refined.states, python.states)
    # and the normal mode's (scipy's solver, its interpolant): within the tolerance
    normal = simulate(d, **options)
    assert abs(normal.stats["steps"] - n) <= 0.05 * n
    if normal.stats["steps"] == n:
        np.testing.assert_allclose(refined.t, normal.t, rtol=1e-6)
        bound = 10 * (1e-6 * np.abs(normal.states).max(axis=0) + atol)
        assert np.all(np.abs(refined.states - normal.states) <= bound)


def test_a_second_diagram_reuses_the_solvers_compiled_code():
    # issue 25 §4: the solver's functions and the stepping loops are compiled once (their
    # modules are the same for every diagram), for the pass arguments' types, which van
    # der Pol's and this decay's passes share: the second diagram compiles its passes and
    # step ends, no new signature of the solver or of the loops (variable- and fixed-step),
    # and still takes scipy's steps (the normal mode's counts) and rk4's (its own)
    from blocksim.accelerated import fixed_step, native_rk
    for solver in ("rk45", "rk4"):
        simulate(van_der_pol(), t_final=0.01, solver=solver, mode="accelerated",
                 **({"dt": 1e-3} if solver == "rk4" else {}))
    shared = (variable_step.solver_module(native_rk).rk_advance,
              variable_step.segment_module().vsegment, fixed_step.segment_module().segment)
    signatures = [list(f.signatures) for f in shared]
    decay = ode("decay", "[-3.0 * u[0] + 1.0]", [2.0])
    normal, accelerated = both(decay, t_final=2.0, solver="rk45", rtol=1e-6, atol=1e-9)
    fixed = simulate(decay, t_final=2.0, solver="rk4", dt=1e-2, mode="accelerated")
    assert [f.signatures for f in shared] == signatures
    assert accelerated.stats["steps"] == normal.stats["steps"]
    assert accelerated.stats["native_steps"] >= accelerated.stats["steps"] - 2
    assert_same_solver(normal, accelerated, 1e-6, 1e-9)
    # rk4 on x' = 1 - 3x: x_{k+1} = 1/3 + R(-3h)(x_k - 1/3), R(z) = 1 + z + z²/2 + z³/6 + z⁴/24
    z = -3.0 * 1e-2
    amplification = 1 + z + z * z / 2 + z ** 3 / 6 + z ** 4 / 24
    np.testing.assert_allclose(fixed["x.out"][-1],
                               1 / 3 + (2.0 - 1 / 3) * amplification ** 200, rtol=1e-12)
    assert fixed.stats["native_steps"] >= 198


def test_a_compiled_function_passed_from_python_is_looked_up_once(monkeypatch):
    # function_args.py: numba's own lookup of a generated function's address for a
    # signature runs once; later calls get the same address from the memo (the expected
    # value: numba's own lookup), and a function of no generated module is never kept
    from numba import njit
    from numba.experimental import function_type
    simulate(van_der_pol(), t_final=0.01, solver="rk45", mode="accelerated")   # installs
    advance = variable_step.solver_module(variable_step.METHODS["rk45"]).rk_advance
    sig = advance.overloads[advance.signatures[0]].signature
    twice = njit(lambda v: 2.0 * v)
    twice(1.0)
    plain = twice.overloads[twice.signatures[0]].signature
    for name in function_args.NAMES:
        lookup = getattr(function_type, name)
        calls = []
        monkeypatch.setattr(lookup, "original",
                            lambda f, s, o=lookup.original, c=calls: c.append(f) or o(f, s))
        monkeypatch.setattr(function_args, "_remembered", {})
        first, again = lookup(advance, sig), lookup(advance, sig)
        assert first == again == lookup.original(advance, sig) > 0
        assert len(calls) == 2    # the first lookup and the check above, not the second
        lookup(twice, plain)
        assert [key[1] for key in function_args._remembered] == [id(advance)]


def test_the_compiled_lu_solves_as_scipys():
    # lu_factor_into's factors and plain_lu's substitution solve what scipy.linalg does
    import scipy.linalg
    from blocksim.accelerated.plain_lu import _substitute
    rng = np.random.default_rng(3)
    for dtype in (float, complex):
        for n in (1, 3, 24):
            a = rng.normal(size=(n, n)) + (1j * rng.normal(size=(n, n)) if dtype is complex
                                           else 0)
            b = rng.normal(size=n).astype(dtype)
            lu, piv = a.copy(), np.zeros(n, dtype=np.int64)
            native_radau.lu_factor_into(lu, piv)
            ref_lu, ref_piv = scipy.linalg.lu_factor(a)
            np.testing.assert_array_equal(piv, ref_piv)   # the same pivots as LAPACK
            np.testing.assert_allclose(lu, ref_lu, rtol=1e-10, atol=1e-12)
            np.testing.assert_allclose(_substitute(lu, piv, b.copy()),
                                       scipy.linalg.solve(a, b), rtol=1e-9, atol=1e-12)


# ---- slow tier: the full spans -------------------------------------------------------

@pytest.mark.slow
@pytest.mark.parametrize("solver", ["rk23", "rk45", "dop853"])
def test_explicit_methods_on_robertson_and_van_der_pol_full(solver):
    for diagram, t_final in ((robertson(), 0.3), (van_der_pol(), 0.6)):
        normal, accelerated = both(diagram, t_final=t_final, solver=solver, rtol=1e-6,
                                   atol=1e-10, output_step=t_final / 10)
        assert_same_solver(normal, accelerated, 1e-6, 1e-10)


@pytest.mark.slow
def test_radau_on_van_der_pol_over_two_periods():
    normal, accelerated = both(van_der_pol(), t_final=3000.0, solver="radau", rtol=1e-6,
                               atol=1e-8, output_step=100.0)
    assert_same_solver(normal, accelerated, 1e-6, 1e-8)


def test_events_inside_native_steps_are_the_normal_modes():
    # the relay thermostat (engine_helpers): each switch is one event, at the normal
    # mode's instant. The state after an event comes from the located step's interpolant
    # when the fresh re-integration has not crossed yet (events.py _state_after); the
    # native stepper's interpolant once read the re-integrated step instead, which put the
    # state short of the crossing and logged every switch twice.
    from engine_helpers import thermostat
    runs = [simulate(thermostat(), t_final=12.0, solver="rk45", rtol=1e-9, atol=1e-12,
                     mode=mode) for mode in ("normal", "accelerated")]
    normal, accelerated = (r.stats for r in runs)
    assert accelerated["native_steps"] > 0
    # analytic: heating T = a (1 − e^(−0.45 t)) + ..., a = 2.5 · 5 / 0.45 °C, reaches 25
    # first at ln(a / (a − 25)) / 0.45; then it cools from 25 to 23 in ln(25/23) / 0.45
    # and heats from 23 to 25 in ln((a − 23) / (a − 25)) / 0.45, and so on
    a = 12.5 / 0.45
    t, cool, heat = (np.log(a / (a - 25)) / 0.45, np.log(25 / 23) / 0.45,
                     np.log((a - 23) / (a - 25)) / 0.45)
    expected = [t]
    while True:
        t += cool if len(expected) % 2 else heat
        if t > 12.0:
            break
        expected.append(t)
    assert accelerated["events"] == normal["events"] == len(expected) == 10
    np.testing.assert_allclose(normal["event_times"], expected, rtol=0, atol=1e-7)
    np.testing.assert_allclose(accelerated["event_times"], normal["event_times"],
                               rtol=0, atol=1e-9)
    np.testing.assert_allclose(runs[1]["T.out"], runs[0]["T.out"], rtol=0, atol=1e-9)


@pytest.mark.parametrize("solver", ["rk45", "radau"])
def test_a_native_steps_crossing_is_located_by_the_loops_own_bisection(solver, monkeypatch):
    # the expected run is the one whose crossings the Python loop bisects itself
    # (run/events.py _locate, over the stepper's dense()): located in one compiled call
    # (variable_step.locate, vlocate), every event time, row and state is the same bits
    from engine_helpers import thermostat
    calls = []
    native = variable_step.locate

    def counted(*args):
        calls.append(args[1])
        return native(*args)
    monkeypatch.setattr(variable_step, "locate", counted)
    compiled = simulate(thermostat(), t_final=12.0, solver=solver, mode="accelerated")
    monkeypatch.setattr(variable_step, "locate", lambda *args: None)
    bisected = simulate(thermostat(), t_final=12.0, solver=solver, mode="accelerated")
    assert len(calls) == compiled.stats["events"] == 10   # each switch located natively
    assert compiled.stats["event_times"] == bisected.stats["event_times"]
    assert np.array_equal(compiled.t, bisected.t)
    assert np.array_equal(compiled["T.out"], bisected["T.out"])
