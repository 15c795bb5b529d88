"""What the continuous and discrete linear blocks share.

A subclass sets self._abcd = (A, B, C, D) and self._x0 in check(). `channels` systems
are SISO and act element-wise on a vector input (one state vector per element).
The state s is the continuous state x or the discrete state d; its map A·s + B·u is
the derivative of the one and the update of the other.
"""

from __future__ import annotations

import numpy as np

from blocksim import Block

from ._util import check_state_space, like_input, proper_tf, shape_error, size_of, tf_to_ss


class LinearBlock(Block):
    """Base of TransferFunction, StateSpace, ZeroPole and their discrete twins."""

    channels = False

    def _realise_transfer_function(self):
        """_abcd and _x0 from the parameters num, den, realization and x0."""
        num, den = proper_tf(self, self.num, self.den)
        A, B, C, D = tf_to_ss(num, den, self.realization)
        self._abcd = (A, B, C, D)
        self._x0 = check_state_space(self, A, B, C, D, self.x0)[4]

    def _declare(self, add_state):
        """Ports and state; `add_state` is add_continuous_state or add_discrete_state."""
        A, B, C, D = self._abcd
        self._n = n = A.shape[0]
        self._feed = feed = bool(np.any(D != 0))
        if self.channels:
            self.add_input("in")
            self._a, self._b, self._c, self._d = A, B[:, 0].copy(), C[0].copy(), float(D[0, 0])
            self.add_output("out", shape=like_input(), feedthrough=feed)
            if n:
                add_state(self._x0, shape=lambda s: tuple(s["in"]) + (n,))
        else:
            self._m, self._p = D.shape[1], D.shape[0]
            self.add_input("in", shape=self._check_input)
            # C and D fix the output's shape, so it is known before the input's (in a loop)
            self.add_output("out", shape=() if self._p == 1 else (self._p,), feedthrough=feed)
            if n:
                add_state(self._x0)

    def _check_input(self, got):
        if size_of(got) != self._m or len(got) > 1:
            raise shape_error(self, f"input must be a vector of {self._m} values (the columns "
                                    f"of B and D), got shape {got}")

    def jacobian(self, t, u, x, d):
        """The exact (A, B, C, D); a `channels` system repeats its SISO one per element."""
        if not self.channels:
            return self._abcd
        eye = np.eye(int(np.size(u[0])))
        return (np.kron(eye, self._a), np.kron(eye, self._b[:, None]),
                np.kron(eye, self._c[None, :]), self._d * eye)

    def _output(self, s, u):
        """C·s + D·u (without feedthrough, D = 0, the input is not available here)."""
        if self.channels:
            if self._n == 0:
                return self._d * u[0]
            y = float(self._c @ s) if s.ndim == 1 else s @ self._c
            return y + self._d * u[0] if self._feed else y
        y = self._abcd[2] @ s if self._n else np.zeros(self._p)
        if self._feed:
            y = y + self._abcd[3] @ np.atleast_1d(u[0])
        return float(y[0]) if self._p == 1 else y

    def _state_map(self, s, u):
        """A·s + B·u."""
        v = u[0]
        if self.channels:
            if s.ndim == 1:
                return self._a @ s + self._b * v
            return s @ self._a.T + v[..., None] * self._b
        A, B = self._abcd[0], self._abcd[1]
        return A @ s + B @ np.atleast_1d(v)
