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


# ---- kernels (block contract point 11) of a system that is not `channels` -------------
# The state s is x (continuous) or d (discrete): one kernel of each for each callback.

def _vector(v):
    """The input as a vector (a scalar input of a one-input system is one element)."""
    return np.asarray(v, dtype=np.float64).ravel()


def _output(s, u, C, D, feed):
    """C·s + D·u (the input is read only with feedthrough: `feed`)."""
    y = C @ s
    if feed:
        y = y + D @ _vector(u[0])
    return y


def output_of_x(t, u, x, d, C, D, feed):
    return _output(x, u, C, D, feed)


def scalar_output_of_x(t, u, x, d, C, D, feed):
    return float(_output(x, u, C, D, feed)[0])


def output_of_d(t, u, x, d, C, D, feed):
    return _output(d, u, C, D, feed)


def scalar_output_of_d(t, u, x, d, C, D, feed):
    return float(_output(d, u, C, D, feed)[0])


def static_output(t, u, x, d, D):
    """D·u: a system without states."""
    return D @ _vector(u[0])


def scalar_static_output(t, u, x, d, D):
    return float(static_output(t, u, x, d, D)[0])


def _channel_output(s, u, c, dd, feed):
    """A `channels` system: c·s + dd·u per element (s is (n,) for a scalar input, one row
    per element for a vector one: numba prunes the branch by s.ndim)."""
    if s.ndim == 1:
        y = float(c @ s)
    else:
        y = s @ c
    if feed:
        return y + dd * u[0]
    return y


def _channel_map(s, u, a, b):
    v = u[0]
    if s.ndim == 1:
        return a @ s + b * v
    return s @ a.T + np.expand_dims(v, -1) * b


def channel_output_of_x(t, u, x, d, c, dd, feed):
    return _channel_output(x, u, c, dd, feed)


def channel_output_of_d(t, u, x, d, c, dd, feed):
    return _channel_output(d, u, c, dd, feed)


def channel_gain(t, u, x, d, dd):
    return dd * u[0]


def channel_derivatives(t, u, x, d, a, b):
    return _channel_map(x, u, a, b)


def channel_update(t, u, x, d, a, b):
    return _channel_map(d, u, a, b)


def derivatives_of_x(t, u, x, d, A, B):
    """A·x + B·u."""
    return A @ x + B @ _vector(u[0])


def update_of_d(t, u, x, d, A, B):
    """A·d + B·u."""
    return A @ d + B @ _vector(u[0])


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
            self._declare_channel_kernels(add_state)
        else:
            self._m, self._p = D.shape[1], D.shape[0]
            self.add_input("in", shape=self._check_input)
            # C and D fix the output's shape, so it is known before the input's (in a loop)
            self.add_output("out", shape=() if self._p == 1 else (self._p,), feedthrough=feed)
            if n:
                add_state(self._x0)
            self._declare_kernels(add_state)

    def _declare_kernels(self, add_state):
        """The outputs' kernel, and the state map's (derivatives or update)."""
        A, B, C, D = (np.ascontiguousarray(m, dtype=float) for m in self._abcd)
        scalar = self._p == 1
        if not self._n:
            self.add_kernel("outputs", scalar_static_output if scalar else static_output, D)
        elif getattr(add_state, "__name__", "") == "add_continuous_state":
            self.add_kernel("outputs", scalar_output_of_x if scalar else output_of_x,
                            C, D, self._feed)
            self.add_kernel("derivatives", derivatives_of_x, A, B)
        else:
            self.add_kernel("outputs", scalar_output_of_d if scalar else output_of_d,
                            C, D, self._feed)
            self.add_kernel("update", update_of_d, A, B)

    def _declare_channel_kernels(self, add_state):
        a, b, c = (np.ascontiguousarray(m, dtype=float) for m in (self._a, self._b, self._c))
        if not self._n:
            self.add_kernel("outputs", channel_gain, self._d)
        elif getattr(add_state, "__name__", "") == "add_continuous_state":
            self.add_kernel("outputs", channel_output_of_x, c, self._d, self._feed)
            self.add_kernel("derivatives", channel_derivatives, a, b)
        else:
            self.add_kernel("outputs", channel_output_of_d, c, self._d, self._feed)
            self.add_kernel("update", channel_update, a, b)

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
            y = y + self._abcd[3] @ _vector(u[0])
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
