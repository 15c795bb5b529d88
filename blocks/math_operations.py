"""Math operations (Simulink's Math Operations and Lookup Tables libraries).

Gains, sums, products, element-wise functions, expressions and lookup tables. All
are stateless with direct feedthrough; Abs locates its kink by a zero crossing.
"""

from __future__ import annotations

import numpy as np

from blocksim import (CONTINUOUS, REQUIRED, Array, Block, Data, ExpressionError, Flag, Kernel,
                      Number, Param, ShapeError, Text)
from blocksim.files.expressions import Expression
from blocksim.params import DiagramParameters
from blocksim.limits import MAX_PORTS

from . import _math_kernels as mk
from . import _minmax as minmax
from . import _tables as tables
from ._fcn_kernel import fcn_kernel
from ._util import (UNSET, broadcast_jacobian, broadcast_shape, check_breakpoints, flat,
                    scalar_or_array, shape_error, size_of)


def gain_elementwise(t, u, x, d, k):
    return k * u[0]


def gain_matrix(t, u, x, d, k):
    return k @ u[0]


def inverse(v):
    """inv(v) of a matrix (a '/' input of a matrix Product; a vector is refused at compile)."""
    if isinstance(v, float):
        return 1.0 / v
    if v.ndim == 2:
        return np.ascontiguousarray(np.linalg.inv(v))
    return v


def _factor(v, invert):
    return inverse(v) if invert else v


def product_matrix_one(t, u, x, d, invert):
    return _factor(u[0], invert)


def product_matrix_two(t, u, x, d, invert_first, invert_second):
    return _factor(u[0], invert_first) @ _factor(u[1], invert_second)


def product_matrix_three(t, u, x, d, invert_first, invert_second, invert_third):
    y = product_matrix_two(t, u, x, d, invert_first, invert_second)
    return y @ _factor(u[2], invert_third)


def product_matrix_many(t, u, x, d, inverts):
    """More than three inputs, of one type (square matrices)."""
    y = _factor(u[0], inverts[0])
    for i in range(1, len(inverts)):
        y = y @ _factor(u[i], inverts[i])
    return y


def dot_product(t, u, x, d):
    a, b = u[0], u[1]
    if isinstance(a, float):
        return a * b
    return float(np.vdot(flat(a), flat(b)))


def matrix_multiply(t, u, x, d):
    """u[0] @ u[1] of vectors and matrices (a vector·vector product is a float)."""
    return u[0] @ u[1]


def sum_elements(t, u, x, d, sign):
    return sign * np.sum(np.asarray(u[0]))


def sum_two(t, u, x, d, s):
    return s[0] * u[0] + s[1] * u[1]


def sum_three(t, u, x, d, s):
    return s[0] * u[0] + s[1] * u[1] + s[2] * u[2]


def sum_four(t, u, x, d, s):
    return s[0] * u[0] + s[1] * u[1] + s[2] * u[2] + s[3] * u[3]


def sum_five(t, u, x, d, s):
    return s[0] * u[0] + s[1] * u[1] + s[2] * u[2] + s[3] * u[3] + s[4] * u[4]


def sum_six(t, u, x, d, s):
    return sum_five(t, u, x, d, s) + s[5] * u[5]


def sum_seven(t, u, x, d, s):
    return sum_six(t, u, x, d, s) + s[6] * u[6]


def sum_eight(t, u, x, d, s):
    return sum_seven(t, u, x, d, s) + s[7] * u[7]


def sum_many(t, u, x, d, s):
    """More inputs, of one type (the compiled code indexes a homogeneous tuple)."""
    y = s[0] * u[0]
    for i in range(1, len(s)):
        y = y + s[i] * u[i]
    return y


SUMS = {2: sum_two, 3: sum_three, 4: sum_four, 5: sum_five, 6: sum_six, 7: sum_seven,
        8: sum_eight}


class Gain(Block):
    """out = gain·in, element-wise (scalar or array gain) or gain @ in (matrix)."""

    gain = Param(Array(), 1.0, "the gain", unit="out/in")
    multiplication = Param(Text(("elementwise", "matrix")), "elementwise",
                           "element-wise product or matrix product gain @ in")

    def check(self):
        if self.multiplication == "matrix" and self.gain.ndim != 2:
            self.fail("gain", f"must be a matrix for multiplication 'matrix', got shape "
                              f"{self.gain.shape}")

    def setup(self):
        self._k = scalar_or_array(self.gain)
        if self.multiplication == "matrix":
            # the gain's rows fix the output's shape, known before the input's (in a loop)
            self.add_input("in", shape=self._check_matrix_input)
            self.add_output("out", shape=(self.gain.shape[0],))
            self.add_kernel("outputs", gain_matrix, self._k)
        else:
            self.add_input("in")
            self.add_output("out", shape=self._out_shape)
            self.add_kernel("outputs", gain_elementwise, self._k)

    def _check_matrix_input(self, u):
        if len(u) != 1 or u[0] != self.gain.shape[1]:
            raise ShapeError(f"matrix gain of shape {self.gain.shape} cannot multiply an "
                             f"input of shape {u}")

    def _out_shape(self, shapes):
        u = shapes["in"]
        try:
            return broadcast_shape(self.gain.shape, u)
        except ValueError:
            raise ShapeError(f"gain of shape {self.gain.shape} does not broadcast with an input "
                             f"of shape {u}") from None

    def jacobian(self, t, u, x, d):
        if self.multiplication == "matrix":
            return None, None, None, self.gain.copy()
        shape = np.shape(u[0])
        return None, None, None, broadcast_jacobian(broadcast_shape(self.gain.shape, shape),
                                                    shape, self.gain)


class Sum(Block):
    """Add and subtract inputs by a sign string: '+--' has inputs in1, in2, in3.

    A single sign sums the elements of its one input."""

    signs = Param(Text(), "++", "one '+' or '-' per input ('|' is ignored), or a count "
                                "of inputs to add ('3' is '+++')")

    def check(self):
        signs = self.signs.replace("|", "")
        if len(signs) > MAX_PORTS or (signs.isdigit() and (len(signs.lstrip("0")) > 5
                                                           or int(signs) > MAX_PORTS)):
            self.fail("signs", f"more than {MAX_PORTS} inputs (the limit of ports a block "
                               f"may have)")
        if signs.isdigit() and int(signs) > 0:
            signs = "+" * int(signs)
        if not signs or set(signs) - {"+", "-"}:
            shown = self.signs if len(self.signs) <= 40 else self.signs[:37] + "..."
            self.fail("signs", f"must be a string of '+' and '-', got {shown!r}")
        self._signs = tuple(1.0 if c == "+" else -1.0 for c in signs)

    def setup(self):
        for i in range(len(self._signs)):
            self.add_input(f"in{i + 1}")
        self.add_output("out", shape=self._out_shape, unit="inputs")
        # a sign times an input is exact (±1), so s·u + s·v is the signed sum bit for bit
        n = len(self._signs)
        if n == 1:
            self.add_kernel("outputs", sum_elements, self._signs[0])
        else:
            self.add_kernel("outputs", SUMS.get(n, sum_many), self._signs)

    def _out_shape(self, shapes):
        if len(self._signs) == 1:
            return ()
        try:
            return broadcast_shape(*shapes.values())
        except ValueError:
            raise ShapeError("inputs of shapes " + ", ".join(map(str, shapes.values()))
                             + " cannot be added") from None

    def jacobian(self, t, u, x, d):
        shapes = [np.shape(v) for v in u]
        if len(self._signs) == 1:
            return None, None, None, np.full((1, int(np.prod(shapes[0], dtype=int))),
                                             self._signs[0])
        out = broadcast_shape(*shapes)
        return None, None, None, np.hstack([broadcast_jacobian(out, shape, sign)
                                            for sign, shape in zip(self._signs, shapes)])


class Product(Block):
    """Multiply and divide inputs by an op string: '*/' is in1 / in2.

    multiplication 'elementwise' or 'matrix' (then '/' multiplies by the inverse)."""

    ops = Param(Text(), "**", "one '*' or '/' per input, or a count of inputs to "
                              "multiply ('3' is '***')")
    multiplication = Param(Text(("elementwise", "matrix")), "elementwise",
                           "element-wise or matrix products")

    def check(self):
        if self.ops.isdigit() and int(self.ops) > 0:
            self.ops = "*" * int(self.ops)
        if not self.ops or set(self.ops) - {"*", "/"}:
            self.fail("ops", f"must be a string of '*' and '/', got {self.ops!r}")

    def setup(self):
        for i in range(len(self.ops)):
            self.add_input(f"in{i + 1}")
        self.add_output("out", shape=self._out_shape)
        if self.multiplication == "elementwise":
            divides = tuple(op == "/" for op in self.ops)
            if len(divides) in (2, 3):
                self.add_kernel("outputs", mk.product_two if len(divides) == 2
                                else mk.product_three, *divides)
            else:
                self.add_kernel("outputs", mk.product_many, divides)
            return
        inverts = tuple(op == "/" for op in self.ops)
        kernels = {1: product_matrix_one, 2: product_matrix_two, 3: product_matrix_three}
        if len(inverts) in kernels:
            self.add_kernel("outputs", kernels[len(inverts)], *inverts)
        else:
            self.add_kernel("outputs", product_matrix_many, inverts)

    def _out_shape(self, shapes):
        shapes = list(shapes.values())
        if self.multiplication == "elementwise":
            try:
                return broadcast_shape(*shapes)
            except ValueError:
                raise ShapeError("inputs of shapes " + ", ".join(map(str, shapes))
                                 + " cannot be multiplied element-wise") from None
        try:
            return np.shape(self._probe([np.zeros(s) for s in shapes]))
        except (ValueError, np.linalg.LinAlgError):
            raise ShapeError("inputs of shapes " + ", ".join(map(str, shapes))
                             + f" cannot be matrix-multiplied as {self.ops!r}") from None

    def _probe(self, u):
        """The matrix product of inputs `u` (zeros of the inputs' shapes), '/' by pinv."""
        y = None
        for op, v in zip(self.ops, u):
            if op == "/":
                if np.ndim(v) != 2 or v.shape[0] != v.shape[1]:
                    raise ValueError("'/' inverts a square matrix")
                v = np.linalg.pinv(v)   # (of zeros: inv would refuse it as singular)
            y = v if y is None else y @ v
        return y


def _broadcast_inputs(block):
    """A shape callable: the broadcast of all input shapes (ShapeError naming the block)."""
    def shape(shapes):
        try:
            return broadcast_shape(*shapes.values())
        except ValueError:
            raise shape_error(block, "inputs of shapes " + ", ".join(map(str, shapes.values()))
                              + " do not broadcast together") from None
    return shape


class Abs(Block):
    """out = |in|, element-wise; the sign of the input is a mode, so within a solver step
    the output is ±in, and the kink at 0 is located by a zero crossing."""

    detect_crossings = Param(Flag(), True, "locate sign changes of the input by zero crossings")

    def setup(self):
        self.add_input("in")
        self.add_output("out", shape="in", unit="in")
        self.add_modes(UNSET, shape="in")   # +1 where in >= 0, −1 below
        self.add_kernel("modes", mk.abs_modes)
        self.add_kernel("outputs", mk.abs_out)
        if self.detect_crossings:
            self.add_zero_crossings("in", "either")
            self.add_kernel("zero_crossings", mk.abs_crossings)



class MathFunction(Block):
    """An element-wise math function: exp, log, log10, pow10 (10^u), sqrt, square,
    reciprocal; with two inputs in1, in2: pow (in1^in2), mod (sign of in2, as Simulink's
    mod), rem (sign of in1), hypot."""

    function = Param(Text(mk.UNARY + mk.BINARY), "exp", "the function")

    def setup(self):
        if self.function in mk.BINARY:
            self.add_input("in1")
            self.add_input("in2")
            self.add_output("out", shape=_broadcast_inputs(self))
            self.add_kernel("outputs", mk.binary, mk.BINARY.index(self.function))
        else:
            self.add_input("in")
            self.add_output("out", shape="in")
            self.add_kernel("outputs", mk.unary, mk.UNARY.index(self.function))


class Trig(Block):
    """An element-wise trigonometric function of an angle in rad (atan2: in1 = y, in2 = x)."""

    function = Param(Text(mk.TRIG + ("atan2",)), "sin", "the function")

    def setup(self):
        if self.function == "atan2":
            self.add_input("in1", doc="y")
            self.add_input("in2", doc="x")
            self.add_output("out", shape=_broadcast_inputs(self), unit="rad")
            self.add_kernel("outputs", mk.atan2)
        else:
            self.add_input("in")
            self.add_output("out", shape="in")
            self.add_kernel("outputs", mk.trig, mk.TRIG.index(self.function))


class MinMax(Block):
    """The minimum or maximum: of one input's elements (scalar out), or element-wise
    across several inputs in1..inN.

    Which input (or element) is selected is a mode, held through solver steps; the
    instant another one overtakes it is located by a zero crossing."""

    function = Param(Text(("min", "max")), "min", "min or max")
    inputs = Param(Number(min=1, max=MAX_PORTS, integer=True), 1, "number of inputs", unit="1")
    detect_crossings = Param(Flag(), True, "locate changes of the selected input")

    def setup(self):
        s = 1.0 if self.function == "max" else -1.0
        if self.inputs == 1:
            self.add_input("in")
            self.add_output("out", shape=())
            self.add_modes(UNSET)                    # the selected element (flat index)
            count = lambda s: size_of(s["in"])      # noqa: E731
        else:
            for i in range(self.inputs):
                self.add_input(f"in{i + 1}")
            out = _broadcast_inputs(self)
            self.add_output("out", shape=out)
            self.add_modes(UNSET, shape=out)         # the selected input, per element
            count = lambda s: self.inputs * size_of(out(s))   # noqa: E731
        modes, outputs, crossings = minmax.KERNELS.get(self.inputs, minmax.MANY)
        self.add_kernel("modes", modes, s)
        self.add_kernel("outputs", outputs, s)
        if self.detect_crossings:
            # each other candidate minus the selected one (max; the reverse for min)
            # rises through 0 when it overtakes
            self.add_zero_crossings(count, "rising")
            self.add_kernel("zero_crossings", crossings, s)


def _constants(value):
    if not isinstance(value, dict):
        raise ValueError(f"expected a mapping of names to numbers, got {value!r}")
    out = {}
    for name, v in value.items():
        if not isinstance(name, str) or not name.isidentifier() or name in ("u", "t"):
            raise ValueError(f"has an invalid name {name!r} (identifiers other than u and t)")
        try:
            arr = np.array(v, dtype=float)
        except (TypeError, ValueError):
            raise ValueError(f"'{name}' must be a number or an array, got {v!r}") from None
        out[name] = float(arr) if arr.ndim == 0 else arr
    return out


# Inputs the compile-time shape probe tries in turn: an expression singular at one (1/(u-1)
# at 1) evaluates at another; values unlikely to be a singular point of a user's formula.
PROBE_VALUES = (1.0, 0.5772156649, -1.6180339887, 2.7182818285)


class Fcn(Block):
    """out = an expression of the input `u`, the time `t` (s) and named parameters.

    The expression is read by blocksim's restricted evaluator (numbers, arithmetic,
    comparisons, `a if c else b`, u[i], and math functions such as sin, exp, sqrt,
    atan2, min, max, clip): e.g. "k * sin(u[0]) + u[1] ** 2". In a diagram file it may
    also read the file's `parameters:` by name (so `--set k=...` reaches it); the
    block's own `parameters` take precedence. The output's shape is found at compile
    time by evaluating the expression at probe inputs of the input's shape (the first
    of several values at which it evaluates decides, so a singular point does not)."""

    expression = Param(Text(), REQUIRED, "the expression of u, t and the parameters")
    parameters = Param(Data(check=_constants, description="mapping of names to numbers"), {},
                       "named constants the expression reads (their units are the user's)")
    diagram_parameters = Param(DiagramParameters(), {}, "names the expression may read besides "
                               "its own parameters; the loader fills it in")

    example = {"expression": "k * sin(u)", "parameters": {"k": 2.0}}

    def check(self):
        outer = {k: v for k, v in self.diagram_parameters.items() if k not in ("u", "t")}
        try:
            self._expr = Expression(self.expression, allowed={"u", "t", *self.parameters, *outer})
        except ExpressionError as exc:
            self.fail("expression", f"is not valid: {exc}")
        read = {k: outer[k] for k in self._expr.names if k in outer and k not in self.parameters}
        try:
            self._constants = {**_constants(read), **self.parameters}
        except ValueError as exc:
            self.fail("expression", f"reads a diagram parameter that is not a number: {exc}")

    def setup(self):
        self.add_input("in")
        self.add_output("out", shape=self._out_shape)
        if "t" in self._expr.names:      # a function of time changes between input hits
            self.set_sample_time(CONTINUOUS)

    def _out_shape(self, shapes):
        first = None
        for value in PROBE_VALUES:
            probe = value if shapes["in"] == () else np.full(shapes["in"], value)
            try:
                with np.errstate(all="ignore"):
                    out = self._expr({**self._constants, "u": probe, "t": 0.0})
            except ExpressionError as exc:
                first = first or exc
                continue
            return np.shape(out)
        raise shape_error(self, f"cannot evaluate {self.expression!r} for an input of shape "
                                f"{shapes['in']}: {first}") from None

    def shape_kernels(self, input_shapes):
        """The expression translated into a kernel (blocks/_fcn_kernel.py), if the
        translation covers it and gives the evaluator's values at the probe inputs;
        else none, and the evaluator computes the output (outputs below)."""
        made = fcn_kernel(self._expr, input_shapes[0], self._constants)
        if made is None or not self._agrees(*made, input_shapes[0]):
            return {}
        return {"outputs": made[0]}

    def _agrees(self, kernel, translated, shape):
        """Whether the translation gives outputs()'s values, in shape and kind, where
        both evaluate at the probe inputs (and at one of them at least)."""
        agreed = False
        for value in PROBE_VALUES:
            u = (value if shape == () else np.full(shape, value),)
            with np.errstate(all="ignore"):
                try:
                    expected = self.outputs(0.5, u, None, None)
                except ExpressionError:
                    continue
                try:
                    got = translated(0.5, u, None, None, *kernel.params)
                except (ArithmeticError, ValueError, TypeError, IndexError):
                    return False
            if type(got) is not type(expected) or np.shape(got) != np.shape(expected) or \
                    not np.array_equal(got, expected, equal_nan=True):
                return False
            agreed = True
        return agreed

    def outputs(self, t, u, x, d):
        value = self._expr.evaluate_raw({**self._constants, "u": u[0], "t": t})
        return float(value) if np.ndim(value) == 0 else np.asarray(value, dtype=float)


METHODS = ("linear", "nearest", "cubic")
EXTRAPOLATION = ("clip", "extrapolate")


class Lookup1D(Block):
    """out = table(in): a 1-D lookup table, element-wise on the input.

    Interpolation linear, nearest or cubic (a not-a-knot spline); outside the
    breakpoints clip (hold the end values) or extrapolate (the end segment, or the
    spline's end polynomial)."""

    breakpoints = Param(Array(ndim=1), REQUIRED, "input values, strictly increasing",
                        unit="in")
    table = Param(Array(ndim=1), REQUIRED, "output values, one per breakpoint", unit="out")
    method = Param(Text(METHODS), "linear", "interpolation between breakpoints")
    extrapolation = Param(Text(EXTRAPOLATION), "clip", "outside the breakpoints")

    example = {"breakpoints": [0.0, 1.0, 2.0], "table": [0.0, 1.0, 4.0]}

    def check(self):
        bp = check_breakpoints(self, "breakpoints", self.breakpoints)
        if self.table.shape != bp.shape:
            self.fail("table", f"must have one value per breakpoint ({bp.size}), got shape "
                               f"{self.table.shape}")

    def setup(self):
        self.add_input("in")
        self.add_output("out", shape="in")
        xp, fp = self.breakpoints.astype(float), self.table.astype(float)
        clip = self.extrapolation == "clip"
        if self.method == "nearest":      # holds the end values either way
            params = ((xp[:-1] + xp[1:]) / 2, fp)
        elif self.method == "cubic":
            from scipy.interpolate import CubicSpline
            c = np.ascontiguousarray(CubicSpline(xp, fp, extrapolate=True).c)
            lo, hi = (xp[0], xp[-1]) if clip else (-np.inf, np.inf)
            params = (xp, c, float(lo), float(hi))
        else:
            params = (xp, fp)
        self._kernels = [Kernel(f, *params) for f in tables.LOOKUPS[self.method, clip]]

    def shape_kernels(self, input_shapes):
        """The scalar or the element-wise kernel."""
        return {"outputs": self._kernels[input_shapes[0] != ()]}

    def outputs(self, t, u, x, d):
        return self._kernels[not isinstance(u[0], float)](t, u, x, d)


def _breakpoint_list(value):
    if not isinstance(value, (list, tuple)) or not value:
        raise ValueError(f"expected a list of breakpoint vectors, one per dimension, got {value!r}")
    out = []
    for k, bp in enumerate(value):
        try:
            arr = np.array(bp, dtype=float)
        except (TypeError, ValueError):
            raise ValueError(f"dimension {k + 1}: expected numbers, got {bp!r}") from None
        if arr.ndim != 1 or arr.size < 2 or np.any(np.diff(arr) <= 0) \
                or not np.all(np.isfinite(arr)):
            raise ValueError(f"dimension {k + 1}: expected at least 2 strictly increasing "
                             f"finite values, got {arr.tolist()}")
        out.append(arr)
    return out


class LookupND(Block):
    """out = table(in1, ..., inN): an N-D lookup table on a rectangular grid.

    One input per dimension (scalars, or arrays of one broadcast shape for element-wise
    lookups); table has shape (len(breakpoints[0]), ..., len(breakpoints[N-1])).
    Interpolation linear, nearest or cubic; outside the grid clip or extrapolate."""

    breakpoints = Param(Data(check=_breakpoint_list, description="list of vectors"), REQUIRED,
                        "the grid: one strictly increasing vector per dimension (input units)")
    table = Param(Array(), REQUIRED, "output values on the grid", unit="out")
    method = Param(Text(METHODS), "linear", "interpolation between grid points")
    extrapolation = Param(Text(EXTRAPOLATION), "clip", "outside the grid")

    example = {"breakpoints": [[0.0, 1.0], [0.0, 1.0, 2.0]],
               "table": [[0.0, 1.0, 2.0], [1.0, 2.0, 3.0]]}

    def check(self):
        want = tuple(bp.size for bp in self.breakpoints)
        if self.table.shape != want:
            self.fail("table", f"must have shape {want} (the breakpoint counts), got shape "
                               f"{self.table.shape}")
        if self.method == "cubic" and min(want) < 4:
            self.fail("method", f"'cubic' needs at least 4 breakpoints per dimension, got {want}")
        from scipy.interpolate import RegularGridInterpolator
        self._interp = RegularGridInterpolator(
            self.breakpoints, self.table, method=self.method, bounds_error=False,
            fill_value=None)
        self._lo = np.array([bp[0] for bp in self.breakpoints])
        self._hi = np.array([bp[-1] for bp in self.breakpoints])
        self._clip = self.extrapolation == "clip"

    def setup(self):
        for k in range(len(self.breakpoints)):
            self.add_input(f"in{k + 1}")
        self.add_output("out", shape=_broadcast_inputs(self))
        sizes = [bp.size for bp in self.breakpoints]
        table = np.ascontiguousarray(self.table, dtype=float)
        strides = np.array(table.strides, dtype=np.int64) // table.itemsize
        inf = np.full(len(sizes), np.inf)
        # the kernel's arrays: breakpoints, their starts, the table's strides, the table
        self._grid = (np.concatenate(self.breakpoints), np.cumsum([0] + sizes, dtype=np.int64),
                      strides, table.ravel(),
                      self._lo if self._clip else -inf, self._hi if self._clip else inf)

    def shape_kernels(self, input_shapes):
        if self.method == "linear" and all(s == () for s in input_shapes):
            return {"outputs": Kernel(tables.grid_linear, *self._grid)}
        return {}   # arrays, nearest and cubic: scipy's RegularGridInterpolator, below

    def outputs(self, t, u, x, d):
        if self.method == "linear" and all(isinstance(v, float) for v in u):
            return tables.grid_linear(t, u, x, d, *self._grid)
        arrays = np.broadcast_arrays(*[np.asarray(v, dtype=float) for v in u])
        pts = np.stack(arrays, axis=-1)
        if self._clip:
            pts = np.clip(pts, self._lo, self._hi)
        y = self._interp(pts.reshape(-1, len(u))).reshape(arrays[0].shape)
        return float(y) if y.ndim == 0 else y


class DotProduct(Block):
    """out = Σ in1·in2 over all elements (a scalar)."""

    def setup(self):
        self.add_input("in1")
        self.add_input("in2")
        self.add_output("out", shape=self._out_shape)
        self.add_kernel("outputs", dot_product)

    def _out_shape(self, shapes):
        if shapes["in1"] != shapes["in2"]:
            raise shape_error(self, f"inputs must have one shape, got {shapes['in1']} and "
                                    f"{shapes['in2']}")
        return ()


class MatrixMultiply(Block):
    """out = in1 @ in2 (matrix–matrix, matrix–vector or vector–vector products)."""

    def setup(self):
        self.add_input("in1")
        self.add_input("in2")
        self.add_output("out", shape=self._out_shape)

    def _out_shape(self, shapes):
        a, b = shapes["in1"], shapes["in2"]
        try:
            return np.matmul(np.zeros(a), np.zeros(b)).shape
        except ValueError:
            raise shape_error(self, f"cannot multiply shapes {a} @ {b}") from None

    def shape_kernels(self, input_shapes):
        if all(len(s) <= 2 for s in input_shapes):
            return {"outputs": Kernel(matrix_multiply)}
        return {}    # stacks of matrices (numba's @ takes vectors and matrices): below

    def outputs(self, t, u, x, d):
        y = u[0] @ u[1]
        return float(y) if np.ndim(y) == 0 else y
