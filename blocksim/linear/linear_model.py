"""LinearModel: x' = A x + B u, y = C x + D u (or x[k+1] = A x[k] + B u[k] at dt), named."""

from __future__ import annotations

import numpy as np
import scipy.linalg as la

from ..errors import BlocksimError, LinearizationError
from .margins import stability_margins


class LinearModel:
    """A linear model with named states, inputs and outputs; dt None: continuous time,
    else the sample time in s. `report` maps each block to how it was linearised;
    `point` is the operating point (a SimState)."""

    def __init__(self, A, B, C, D, states, inputs, outputs, dt=None, report=None, point=None):
        self.A, self.B, self.C, self.D = (np.atleast_2d(np.asarray(m, dtype=float))
                                          for m in (A, B, C, D))
        n, m, p = len(states), len(inputs), len(outputs)
        self.A, self.B = self.A.reshape(n, n), self.B.reshape(n, m)
        self.C, self.D = self.C.reshape(p, n), self.D.reshape(p, m)
        self.states, self.inputs, self.outputs = list(states), list(inputs), list(outputs)
        self.dt, self.report, self.point = dt, dict(report or {}), point

    @property
    def is_siso(self) -> bool:
        return len(self.inputs) == 1 and len(self.outputs) == 1

    # ---- structure ----------------------------------------------------------------
    def poles(self) -> np.ndarray:
        """The eigenvalues of A (rad/s, or z-plane for discrete time)."""
        return np.linalg.eigvals(self.A) if self.A.size else np.zeros(0, dtype=complex)

    def zeros(self) -> np.ndarray:
        """The invariant zeros of a SISO model: finite generalised eigenvalues of the
        Rosenbrock pencil [[A, B], [C, D]] − s·[[I, 0], [0, 0]]."""
        self._need_siso("zeros")
        n = self.A.shape[0]
        M = np.block([[self.A, self.B], [self.C, self.D]])
        N = np.zeros_like(M)
        N[:n, :n] = np.eye(n)
        alpha, beta = la.eigvals(M, N, homogeneous_eigvals=True)
        finite = np.abs(beta) > 1e-9 * np.abs(alpha)
        return alpha[finite] / beta[finite]

    def transfer_function(self):
        """(num, den) of a SISO model, highest power first."""
        self._need_siso("transfer_function")
        from scipy.signal import ss2tf
        if not self.states:
            return np.array([self.D[0, 0]]), np.array([1.0])
        num, den = ss2tf(self.A, self.B, self.C, self.D)
        return np.real_if_close(num[0]), np.real_if_close(den)

    # ---- frequency domain -------------------------------------------------------------
    def frequency_response(self, w) -> np.ndarray:
        """C (sI − A)⁻¹ B + D at s = jω (z = e^(jωdt)), ω in rad/s: complex array of shape
        (n_outputs, n_inputs, len(w))."""
        w = np.atleast_1d(np.asarray(w, dtype=float))
        s = np.exp(1j * w * self.dt) if self.dt else 1j * w
        n = self.A.shape[0]
        H = np.empty((len(self.outputs), len(self.inputs), w.size), dtype=complex)
        if not n:
            H[:] = self.D[:, :, None]
            return H
        eye = np.eye(n)
        # plain LU solves, a batch of frequencies at a time: an orthogonal (Hessenberg)
        # reduction first would mix the scales of badly scaled models (pressures next to
        # angles) and lose digits
        for lo in range(0, s.size, 256):
            sk = s[lo:lo + 256, None, None]
            X = np.linalg.solve(sk * eye - self.A, np.broadcast_to(self.B, (sk.shape[0],) +
                                                                   self.B.shape))
            H[:, :, lo:lo + 256] = np.moveaxis(self.C @ X + self.D, 0, -1)
        return H

    def dcgain(self) -> np.ndarray:
        """The steady-state gain (n_outputs, n_inputs): the response at s = 0 (z = 1)."""
        n = self.A.shape[0]
        if not n:
            return self.D.copy()
        shift = np.eye(n) if self.dt else np.zeros((n, n))
        try:
            return self.C @ np.linalg.solve(shift - self.A, self.B) + self.D
        except np.linalg.LinAlgError:
            return np.full(self.D.shape, np.inf)

    def margins(self):
        """A SISO loop's (gain margin (ratio), phase margin (deg), phase-crossover and
        gain-crossover frequencies (rad/s)); inf/nan where there is no crossover."""
        self._need_siso("margins")
        return stability_margins(self)

    def default_frequencies(self, n=400) -> np.ndarray:
        """Log-spaced ω (rad/s), two decades either side of the poles' and zeros' span."""
        roots = self.poles()
        if self.dt:
            roots = np.log(roots[np.abs(roots) > 0].astype(complex)) / self.dt
        mag = np.abs(roots[np.abs(roots) > 1e-9])
        lo, hi = (mag.min(), mag.max()) if mag.size else (1.0, 1.0)
        top = np.log10(np.pi / self.dt) if self.dt else np.log10(hi) + 2
        return np.logspace(np.log10(lo) - 2, top, n)

    # ---- other forms ---------------------------------------------------------------
    def to_control(self):
        """A python-control StateSpace with the names, '.' written ':' ('arm:q[1]': python-
        control forbids dots in names). Needs `pip install 'blocksim[control]'`."""
        try:
            import control
        except ImportError:
            raise BlocksimError("to_control() needs python-control: pip install "
                                "'blocksim[control]'") from None
        def names(items):
            return [name.replace(".", ":") for name in items]
        return control.ss(self.A, self.B, self.C, self.D, self.dt or 0,
                          inputs=names(self.inputs), outputs=names(self.outputs),
                          states=names(self.states))

    def to_dict(self) -> dict:
        """A JSON-ready dict: A, B, C, D, states, inputs, outputs, poles ([re, im])."""
        return {"A": self.A.tolist(), "B": self.B.tolist(), "C": self.C.tolist(),
                "D": self.D.tolist(), "states": self.states, "inputs": self.inputs,
                "outputs": self.outputs, "dt": self.dt,
                "poles": [[float(p.real), float(p.imag)] for p in self.poles()]}

    def bode(self, path=None, w=None):
        """A Bode plot (magnitude in dB, phase in degrees) of every input/output pair; saved
        to `path` (atomically) when given. Returns the matplotlib figure."""
        from .plots import bode_figure
        return bode_figure(self, path, w)

    def describe(self) -> str:
        from .text import describe
        return describe(self)

    def _need_siso(self, what):
        if not self.is_siso:
            raise LinearizationError(f"{what}() is for one input and one output; this model "
                                     f"has {len(self.inputs)} inputs and {len(self.outputs)} "
                                     f"outputs")

    def __repr__(self):
        kind = f"dt = {self.dt:g} s" if self.dt else "continuous"
        return (f"LinearModel({len(self.states)} states, {len(self.inputs)} inputs, "
                f"{len(self.outputs)} outputs, {kind})")
