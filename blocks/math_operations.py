"""Math operations: gains, sums, products (Simulink's Math Operations library)."""

from __future__ import annotations

import numpy as np

from blocksim import Array, Block, Param, ShapeError, Text

from ._util import broadcast_shape, scalar_or_array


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
        self.add_input("in")
        self.add_output("out", shape=self._out_shape)

    def _out_shape(self, shapes):
        u = shapes["in"]
        if self.multiplication == "matrix":
            if len(u) != 1 or u[0] != self.gain.shape[1]:
                raise ShapeError(f"matrix gain of shape {self.gain.shape} cannot multiply an "
                                 f"input of shape {u}")
            return (self.gain.shape[0],)
        try:
            return broadcast_shape(self.gain.shape, u)
        except ValueError:
            raise ShapeError(f"gain of shape {self.gain.shape} does not broadcast with an input "
                             f"of shape {u}") from None

    def outputs(self, t, u, x, d):
        if self.multiplication == "matrix":
            return self._k @ u[0]
        return self._k * u[0]


class Sum(Block):
    """Add and subtract inputs by a sign string: '+--' has inputs in1, in2, in3.

    A single sign sums the elements of its one input."""

    signs = Param(Text(), "++", "one '+' or '-' per input ('|' is ignored)")

    def check(self):
        signs = self.signs.replace("|", "")
        if not signs or set(signs) - {"+", "-"}:
            self.fail("signs", f"must be a string of '+' and '-', got {self.signs!r}")
        self._signs = tuple(1.0 if c == "+" else -1.0 for c in signs)

    def setup(self):
        for i in range(len(self._signs)):
            self.add_input(f"in{i + 1}")
        self.add_output("out", shape=self._out_shape)

    def _out_shape(self, shapes):
        if len(self._signs) == 1:
            return ()
        try:
            return broadcast_shape(*shapes.values())
        except ValueError:
            raise ShapeError("inputs of shapes " + ", ".join(map(str, shapes.values()))
                             + " cannot be added") from None

    def outputs(self, t, u, x, d):
        s = self._signs
        if len(s) == 1:
            return s[0] * float(np.sum(u[0]))
        y = u[0] if s[0] > 0 else -u[0]
        for sign, v in zip(s[1:], u[1:]):
            y = y + v if sign > 0 else y - v
        return y


class Product(Block):
    """Multiply and divide inputs by an op string: '*/' is in1 / in2.

    multiplication 'elementwise' or 'matrix' (then '/' multiplies by the inverse)."""

    ops = Param(Text(), "**", "one '*' or '/' per input")
    multiplication = Param(Text(("elementwise", "matrix")), "elementwise",
                           "element-wise or matrix products")

    def check(self):
        if not self.ops or set(self.ops) - {"*", "/"}:
            self.fail("ops", f"must be a string of '*' and '/', got {self.ops!r}")

    def setup(self):
        for i in range(len(self.ops)):
            self.add_input(f"in{i + 1}")
        self.add_output("out", shape=self._out_shape)

    def _out_shape(self, shapes):
        shapes = list(shapes.values())
        if self.multiplication == "elementwise":
            try:
                return broadcast_shape(*shapes)
            except ValueError:
                raise ShapeError("inputs of shapes " + ", ".join(map(str, shapes))
                                 + " cannot be multiplied element-wise") from None
        dummy = [np.zeros(s) for s in shapes]
        try:
            return np.shape(self._matrix(dummy, probe=True))
        except (ValueError, np.linalg.LinAlgError):
            raise ShapeError("inputs of shapes " + ", ".join(map(str, shapes))
                             + f" cannot be matrix-multiplied as {self.ops!r}") from None

    def _matrix(self, u, probe=False):
        y = None
        for op, v in zip(self.ops, u):
            if op == "/":
                v = np.linalg.pinv(v) if probe else np.linalg.inv(v)
            y = v if y is None else y @ v
        return y

    def outputs(self, t, u, x, d):
        if self.multiplication == "matrix":
            return self._matrix(u)
        y = None
        for op, v in zip(self.ops, u):
            if y is None:
                y = v if op == "*" else 1.0 / v
            else:
                y = y * v if op == "*" else y / v
        return y
