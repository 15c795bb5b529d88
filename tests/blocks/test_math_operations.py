"""Math operations and lookup tables against numpy/closed forms."""

import math

import numpy as np
import pytest

import blocks
from blocksim import Diagram, ParameterError, ShapeError

from stdlib_helpers import event_times, mode_times, run

X = np.array([0.3, -1.2, 2.5])
Y = np.array([1.5, 0.7, -0.4])


def apply(block, *inputs, t_final=1.0):
    """Run the block on constant inputs; returns its output (last row)."""
    parts = {f"c{i}": blocks.Constant(v) for i, v in enumerate(inputs)}
    parts["b"] = block
    names = block.input_names()
    wires = [(f"c{i}", f"b.{names[i]}") for i in range(len(inputs))]
    return run(parts, wires, t_final, solver="rk4", dt=t_final)["b.out"][-1]


def test_gain_scalar_elementwise_and_matrix():
    np.testing.assert_allclose(apply(blocks.Gain(2.5), X), 2.5 * X)
    np.testing.assert_allclose(apply(blocks.Gain([1.0, 2.0, 3.0]), X), [1, 2, 3] * X)
    K = np.array([[1.0, 2.0, 0.0], [0.0, -1.0, 4.0]])
    np.testing.assert_allclose(apply(blocks.Gain(K, multiplication="matrix"), X), K @ X)


def test_gain_matrix_shape_mismatch_is_a_shape_error():
    with pytest.raises(ShapeError, match=r"'b' \(Gain\).*matrix gain of shape \(2, 2\) cannot "
                                         r"multiply an input of shape \(3,\)"):
        apply(blocks.Gain(np.eye(2), multiplication="matrix"), X)


def test_sum_signs_count_and_element_sum():
    np.testing.assert_allclose(apply(blocks.Sum("+-+"), X, Y, 2.0), X - Y + 2.0)
    np.testing.assert_allclose(apply(blocks.Sum("3"), X, Y, X), 2 * X + Y)
    assert apply(blocks.Sum("-"), X) == pytest.approx(-X.sum())
    with pytest.raises(ParameterError, match=r"Sum: parameter 'signs' must be a string of '\+' "
                                             r"and '-', got '\+\*'"):
        blocks.Sum("+*")


def test_product_elementwise_and_matrix():
    np.testing.assert_allclose(apply(blocks.Product("*/"), X, Y), X / Y)
    A = np.array([[2.0, 1.0], [0.5, 3.0]])
    B = np.array([[1.0, -1.0], [2.0, 0.0]])
    np.testing.assert_allclose(apply(blocks.Product("*/", multiplication="matrix"), A, B),
                               A @ np.linalg.inv(B))


def test_abs_locates_sign_changes():
    # the Integrator gives the model a state (see test_variable_step_solvers.py, stateless max step)
    r = run({"s": blocks.Sine(frequency=2.0, phase=0.1), "a": blocks.Abs(),
             "i": blocks.Integrator()}, [("s", "a"), ("a", "i")], 4.0, solver="rk45")
    # out = ±in with the sign (a mode) of each row's instant: at a sign change the left
    # row keeps the sign held through the step (out = −1e-12, not |·|), the right one flips
    u = np.sin(2.0 * r.t + 0.1)
    sign = np.where(np.sin(2.0 * mode_times(r) + 0.1) >= 0, 1.0, -1.0)
    np.testing.assert_allclose(r["a.out"], sign * u, atol=1e-15)
    # sin(2t + 0.1) = 0 at t = (kπ − 0.1)/2
    np.testing.assert_allclose(event_times(r), (np.pi * np.arange(1, 3) - 0.1) / 2, atol=1e-8)
    # ∫|sin(2t + 0.1)| dt over [0, 4] in closed form, to the solver's tolerance
    F = lambda a, b: (np.cos(2 * a + 0.1) - np.cos(2 * b + 0.1)) / 2  # noqa: E731
    z1, z2 = (np.pi - 0.1) / 2, (2 * np.pi - 0.1) / 2
    exact = F(0, z1) - F(z1, z2) + F(z2, 4.0)
    assert r["i.out"][-1] == pytest.approx(exact, rel=1e-3)


@pytest.mark.parametrize("name, fn", [
    ("exp", np.exp), ("log", np.log), ("log10", np.log10), ("pow10", lambda v: 10.0 ** v),
    ("sqrt", np.sqrt), ("square", np.square), ("reciprocal", lambda v: 1 / v)])
def test_math_function_unary(name, fn):
    v = np.array([0.5, 1.7, 3.0])
    np.testing.assert_allclose(apply(blocks.MathFunction(name), v), fn(v), rtol=1e-14)
    assert apply(blocks.MathFunction(name), 1.7) == pytest.approx(float(fn(1.7)), rel=1e-14)


def test_math_function_binary():
    a, b = np.array([-1.0, 7.5, 2.0]), np.array([3.0, -2.0, 0.5])
    # mod takes the divisor's sign (Simulink, MATLAB), rem the dividend's
    np.testing.assert_allclose(apply(blocks.MathFunction("mod"), a, b), [2.0, -0.5, 0.0])
    np.testing.assert_allclose(apply(blocks.MathFunction("rem"), a, b), [-1.0, 1.5, 0.0])
    assert apply(blocks.MathFunction("mod"), -1.0, 3.0) == 2.0
    assert apply(blocks.MathFunction("rem"), -1.0, 3.0) == -1.0
    np.testing.assert_allclose(apply(blocks.MathFunction("pow"), np.abs(a), b), np.abs(a) ** b)
    assert apply(blocks.MathFunction("hypot"), 3.0, 4.0) == 5.0


@pytest.mark.parametrize("name", ["sin", "cos", "tan", "asin", "acos", "atan", "sinh", "cosh",
                                  "tanh", "asinh", "atanh"])
def test_trig(name):
    v = np.array([-0.6, 0.1, 0.8])
    fn = getattr(np, {"asin": "arcsin", "acos": "arccos", "atan": "arctan",
                      "asinh": "arcsinh", "atanh": "arctanh"}.get(name, name))
    np.testing.assert_allclose(apply(blocks.Trig(name), v), fn(v), rtol=1e-14)
    assert apply(blocks.Trig(name), 0.1) == pytest.approx(float(fn(0.1)), rel=1e-14)


def test_trig_atan2_takes_y_then_x():
    assert apply(blocks.Trig("atan2"), 1.0, -1.0) == pytest.approx(3 * math.pi / 4)
    np.testing.assert_allclose(apply(blocks.Trig("atan2"), X, Y), np.arctan2(X, Y))


def test_min_max():
    assert apply(blocks.MinMax("max"), X) == X.max()
    assert apply(blocks.MinMax("min"), X) == X.min()
    np.testing.assert_array_equal(apply(blocks.MinMax("max", 3), X, Y, 0.0),
                                  np.maximum(np.maximum(X, Y), 0.0))
    assert apply(blocks.MinMax("min", 2), 2.0, -3.0) == -3.0


def test_fcn_expression_of_u_t_and_parameters():
    fcn = blocks.Fcn("k * sin(u[0]) + u[1] ** 2 - t", {"k": 3.0})
    r = run({"c": blocks.Constant([0.4, 1.5]), "f": fcn}, [("c", "f")], 2.0, solver="rk4",
            dt=0.5)
    np.testing.assert_allclose(r["f.out"], 3.0 * math.sin(0.4) + 1.5 ** 2 - r.t, rtol=1e-15)
    assert r["f.out"].shape == (len(r.t),)
    vec = blocks.Fcn("2 * u + 1")
    np.testing.assert_allclose(apply(vec, X), 2 * X + 1)


@pytest.mark.parametrize("expression, message", [
    ("sine(u)", r"Fcn: parameter 'expression' is not valid: unknown function 'sine' in "
                r"expression 'sine\(u\)'. Did you mean 'sin'"),
    ("u + gain", r"Fcn: parameter 'expression' is not valid: unknown name 'gain'"),
    ("u.real", r"Fcn: parameter 'expression' is not valid: attribute access '.real' is not "
               r"allowed"),
    ("__import__('os')", r"Fcn: parameter 'expression' is not valid"),
])
def test_fcn_rejects_bad_expressions(expression, message):
    with pytest.raises(ParameterError, match=message):
        blocks.Fcn(expression)


def test_fcn_rejects_reserved_parameter_names():
    with pytest.raises(ParameterError, match=r"Fcn: parameter 'parameters' has an invalid name "
                                             r"'u'"):
        blocks.Fcn("u", {"u": 1.0})


BP = np.array([0.0, 1.0, 3.0, 4.0])
TAB = np.array([1.0, 3.0, 2.0, 5.0])


def test_lookup1d_linear_clip_and_extrapolate():
    u = np.array([-1.0, 0.5, 2.0, 3.5, 6.0])
    np.testing.assert_allclose(apply(blocks.Lookup1D(BP, TAB), u), np.interp(u, BP, TAB))
    ext = apply(blocks.Lookup1D(BP, TAB, extrapolation="extrapolate"), u)
    # end segments: slope 2 below 0, slope 3 above 4
    np.testing.assert_allclose(ext[[0, -1]], [1.0 - 2.0, 5.0 + 3.0 * 2.0])
    np.testing.assert_allclose(ext[1:-1], np.interp(u[1:-1], BP, TAB))
    for v in u:
        assert apply(blocks.Lookup1D(BP, TAB), float(v)) == pytest.approx(np.interp(v, BP, TAB))


def test_lookup1d_nearest():
    u = np.array([-1.0, 0.4, 0.6, 2.1, 3.6, 9.0])
    np.testing.assert_array_equal(apply(blocks.Lookup1D(BP, TAB, "nearest"), u),
                                  [1.0, 1.0, 3.0, 2.0, 5.0, 5.0])


def test_lookup1d_cubic_reproduces_a_cubic():
    # with 4 breakpoints the not-a-knot spline is the interpolating cubic itself
    p = np.poly1d([0.5, -2.0, 1.0, 3.0])
    lut = blocks.Lookup1D(BP, p(BP), "cubic", extrapolation="extrapolate")
    u = np.array([-0.5, 0.7, 2.2, 3.9, 4.5])
    np.testing.assert_allclose(apply(lut, u), p(u), rtol=1e-12)
    clipped = apply(blocks.Lookup1D(BP, p(BP), "cubic"), u)
    np.testing.assert_allclose(clipped, p(np.clip(u, 0.0, 4.0)), rtol=1e-12)


def test_lookup1d_bad_parameters():
    with pytest.raises(ParameterError, match=r"Lookup1D: parameter 'breakpoints' must be "
                                             r"strictly increasing"):
        blocks.Lookup1D([0.0, 2.0, 1.0], [1.0, 2.0, 3.0])
    with pytest.raises(ParameterError, match=r"Lookup1D: parameter 'table' must have one value "
                                             r"per breakpoint \(3\), got shape \(2,\)"):
        blocks.Lookup1D([0.0, 1.0, 2.0], [1.0, 2.0])


def bilinear(x, y):
    return 1.0 + 2.0 * x - 0.5 * y + 0.25 * x * y


def test_lookup2d_linear_reproduces_a_bilinear_function():
    bx, by = np.array([0.0, 1.0, 3.0]), np.array([-1.0, 0.0, 2.0, 5.0])
    table = bilinear(bx[:, None], by[None, :])
    lut = blocks.LookupND([bx, by], table, extrapolation="extrapolate")
    for x, y in [(0.5, 1.0), (2.9, -0.3), (-1.0, 6.0), (3.0, 5.0)]:
        assert apply(lut, x, y) == pytest.approx(bilinear(x, y), rel=1e-13)
    xs, ys = np.array([0.2, 1.5, 2.5]), np.array([4.0, -0.5, 1.0])
    np.testing.assert_allclose(apply(lut, xs, ys), bilinear(xs, ys), rtol=1e-13)
    clipped = blocks.LookupND([bx, by], table)
    assert apply(clipped, 4.0, -2.0) == pytest.approx(bilinear(3.0, -1.0))
    assert apply(blocks.LookupND([bx, by], table, "nearest"), 0.9, 1.5) == bilinear(1.0, 2.0)


def test_lookupnd_table_shape_must_match_breakpoints():
    with pytest.raises(ParameterError, match=r"LookupND: parameter 'table' must have shape "
                                             r"\(2, 3\) \(the breakpoint counts\), got shape "
                                             r"\(3, 2\)"):
        blocks.LookupND([[0, 1], [0, 1, 2]], np.zeros((3, 2)))
    with pytest.raises(ParameterError, match=r"LookupND: parameter 'breakpoints' dimension 2: "
                                             r"expected at least 2 strictly increasing"):
        blocks.LookupND([[0, 1], [1, 0]], np.zeros((2, 2)))


def test_dot_product_and_matrix_multiply():
    assert apply(blocks.DotProduct(), X, Y) == pytest.approx(float(X @ Y))
    M = np.arange(6.0).reshape(2, 3)
    np.testing.assert_allclose(apply(blocks.MatrixMultiply(), M, X), M @ X)
    with pytest.raises(ShapeError, match=r"MatrixMultiply: cannot multiply shapes \(2, 3\) @ "
                                         r"\(2,\)"):
        apply(blocks.MatrixMultiply(), M, np.ones(2))


def test_minmax_holds_the_selected_input_and_locates_the_overtaking():
    # max(sin t, cos t): cos is larger until π/4, sin until 5π/4, cos again after;
    # ∫_0^4 max = sin(π/4) + (cos(π/4) − cos(5π/4)) + (sin 4 − sin(5π/4))
    for parts, wires in (
            ({"a": blocks.Sine(), "b": blocks.Sine(phase=np.pi / 2), "m": blocks.MinMax("max", 2)},
             [("a", "m.in1"), ("b", "m.in2")]),
            ({"a": blocks.Sine(), "b": blocks.Sine(phase=np.pi / 2), "mux": blocks.Mux(2),
              "m": blocks.MinMax("max")},
             [("a", "mux.in1"), ("b", "mux.in2"), ("mux", "m")])):
        parts["i"] = blocks.Integrator()
        r = run(parts, wires + [("m", "i")], 4.0, solver="rk45", rtol=1e-10, atol=1e-12)
        np.testing.assert_allclose(event_times(r), [np.pi / 4, 5 * np.pi / 4], atol=1e-8)
        right = ~r.left_rows
        np.testing.assert_allclose(r["m.out"][right],
                                   np.maximum(np.sin(r.t), np.cos(r.t))[right], atol=1e-15)
        exact = np.sin(np.pi / 4) + (np.cos(np.pi / 4) - np.cos(5 * np.pi / 4)) \
            + (np.sin(4.0) - np.sin(5 * np.pi / 4))
        assert r.final("i.out") == pytest.approx(exact, abs=1e-9)


def test_matrix_product_refuses_to_invert_a_non_square_input():
    # '/' is an inverse: a 2 × 3 input is refused when the diagram compiles, not at the
    # first evaluation (numpy's inv would refuse it there)
    d = Diagram("p")
    d.add("a", blocks.Constant(value=np.ones((2, 3))))
    d.add("p", blocks.Product(ops="/", multiplication="matrix"))
    d.connect("a", "p")
    with pytest.raises(ShapeError, match=r"^block 'p' \(Product\): inputs of shapes \(2, 3\) "
                       r"cannot be matrix-multiplied as '/'$"):
        d.compile()
