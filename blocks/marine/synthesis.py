"""Ship motion synthesised from a wave spectrum and RAOs (sum of sinusoids).

Long-crested irregular sea of N components (Fossen 2011, §8.2; MSS toolbox):
the band [ω_lo, ω_hi] is cut into N equal bins of width Δω; component k has a
random frequency ω_k uniform within bin k (so no common period: the series
does not repeat), amplitude A_k = √(2·S(ω_k)·Δω) and a random phase ε_k
shared by all six DOF. With the signed encounter frequency ω_e,k,

    η(t)   = Σ_k A_k·cos(ω_e,k·t + ε_k)                     (wave at the ship)
    x_j(t) = Σ_k |H_j(ω_k)|·A_k·cos(ω_e,k·t + ε_k + ∠H_j(ω_k))

and the rates and accelerations are the exact derivatives of these sums.
Using the signed ω_e equals the |ω_e| form with phases conjugated for the
waves the ship overtakes, which keeps the phases between DOF physical.
The random numbers come from ``numpy.random.default_rng(seed)``: first the N
in-bin positions, then the N phases.
"""
from __future__ import annotations

import math
import numbers

import numpy as np

from blocks._jit import jitable

from . import _checks
from .encounter import encounter_frequency
from .signals import DOFS, N_SIGNALS
from .spectra import SPECTRA, WaveSpectrum, sea_state

BAND = (1e-4, 0.99)   # the default band: from the 0.01 % to the 99 % point of m0 (quantiles)
_CHUNK = 4096   # times per block when evaluating arrays (bounds memory)


def _motion_compiled(t, omega_e, cos_part, sin_part):
    """motion_at in compiled code: each component's cosine and sine accumulated into the
    18 signals (numba's `@` on these small arrays costs more than the sums)."""
    n, m = cos_part.shape
    out = np.zeros(m)
    for k in range(n):
        th = omega_e[k] * t
        c, s = math.cos(th), math.sin(th)
        for j in range(m):
            out[j] += cos_part[k, j] * c + sin_part[k, j] * s
    return out


@jitable(compiled=_motion_compiled)
def motion_at(t, omega_e, cos_part, sin_part):
    """The 18 signals at a scalar t (s): Σ_k Re(c_k·e^{iω_e,k·t}) from the cosine and sine
    coefficients (N, 18), a component a row, and ω_e (N,), rad/s (a kernel helper, block
    contract point 11)."""
    th = omega_e * t
    return np.cos(th) @ cos_part + np.sin(th) @ sin_part


class ShipMotion:
    """Generator of the 18-number sea-state signal (see :mod:`.signals`).

    hs (m), t0 modal period (s); spectrum "ITTC" or "JONSWAP" (gamma its peak
    enhancement); speed U (m/s, ``knots(20)`` for 20 kn); heading β (rad,
    π = head seas, see :mod:`.encounter`); raos: mapping from DOF name
    ("roll", "pitch", "yaw", "heave", "surge", "sway") to an RAO object (see
    :mod:`.rao`), missing DOF stay at zero (``raos=None``: only the wave);
    n_components N; seed for the random frequencies and phases;
    omega_range (ω_lo, ω_hi) in rad/s, by default the 0.01 % and 99 % energy
    quantiles of the spectrum (0.39–2.16 rad/s in sea state 5), with the
    amplitudes rescaled by √(m0/m0_band) so that the elevation's variance is the
    whole spectrum's m0 = Hs²/16 (the 1 % above the band are waves shorter than
    13 m in sea state 5, which move a ship by nothing, but whose encounter
    frequencies would be up to 26 rad/s); an omega_range given is used as it is,
    without rescaling. ``energy_scale`` is the factor m0/m0_band applied (1 then).

    ``evaluate(t)`` gives an (18,) array for a scalar t (s) or (n_t, 18) for
    an array of times. Thread-safe; everything is precomputed. Attributes:
    omega, omega_e (signed), amplitude A_k, phase ε_k, delta_omega, rao (6, N)
    complex H, coefficients (6, N) = H·A·e^{iε}.
    """

    def __init__(self, hs, t0, spectrum="ITTC", gamma=3.3, speed=0.0, heading=math.pi,
                 raos=None, n_components=100, seed=0, omega_range=None):
        owner = "ShipMotion"
        hs = _checks.number(owner, "hs", hs, "m", minimum=0.0)
        t0 = _checks.number(owner, "t0", t0, "s", minimum=0.0, strict=True)
        spectrum = _checks.choice(owner, "spectrum", spectrum, SPECTRA)
        gamma = _checks.number(owner, "gamma", gamma, minimum=1.0, maximum=10.0)
        self.spectrum = WaveSpectrum(hs, t0, spectrum, gamma)
        self.speed = _checks.number(owner, "speed", speed, "m/s", minimum=0.0)
        self.heading = _checks.number(owner, "heading", heading, "rad")
        n = self.n_components = _checks.integer(owner, "n_components", n_components,
                                                minimum=1)
        if not (seed is None or (isinstance(seed, numbers.Integral) and seed >= 0)):
            raise ValueError(f"{owner}: seed must be a non-negative integer or None, "
                             f"got {seed!r}")
        self.seed = seed
        rescale = omega_range is None
        if rescale:
            omega_range = (self.spectrum.quantile(BAND[0]), self.spectrum.quantile(BAND[1]))
        try:
            lo, hi = (float(w) for w in omega_range)
        except (TypeError, ValueError):
            raise ValueError(f"{owner}: omega_range must be a pair (low, high) in rad/s, "
                             f"got {omega_range!r}") from None
        if not (0.0 < lo < hi < math.inf):
            raise ValueError(f"{owner}: omega_range must satisfy 0 < low < high < inf "
                             f"rad/s, got ({lo:g}, {hi:g})")
        self.omega_range = (lo, hi)
        # the default band holds the fraction BAND[1] − BAND[0] of m0 by its definition
        self.energy_scale = 1.0 / (BAND[1] - BAND[0]) if rescale and self.spectrum.hs > 0 else 1.0

        rng = np.random.default_rng(seed)
        self.delta_omega = (hi - lo) / n
        self.omega = lo + (np.arange(n) + rng.random(n)) * self.delta_omega
        self.phase = rng.uniform(0.0, 2.0 * math.pi, n)
        self.amplitude = np.sqrt(2.0 * self.spectrum(self.omega) * self.delta_omega
                                 * self.energy_scale)
        self.omega_e = encounter_frequency(self.omega, self.speed, self.heading, signed=True)
        self.rao = self._rao_matrix(raos)

        # x_j = Σ Re{c_jk e^{iω_e t}} = Σ Re(c)·cos − Im(c)·sin, c = H·A·e^{iε}
        ce = self.amplitude * np.exp(1j * self.phase)
        c = self.coefficients = self.rao * ce
        we = self.omega_e
        cos_part = np.vstack([c.real, -we * c.imag, -we**2 * c.real])
        sin_part = np.vstack([-c.imag, -we * c.real, we**2 * c.imag])
        self._mc = np.ascontiguousarray(cos_part.T)     # (N, 18)
        self._ms = np.ascontiguousarray(sin_part.T)
        self._ec, self._es = ce.real.copy(), -ce.imag

    @classmethod
    def from_sea_state(cls, code, hs=None, t0=None, **kwargs):
        """ShipMotion for a sea-state code 0–9 (mean Hs, most probable T0 of
        :func:`.spectra.sea_state`); ``hs`` or ``t0`` override the table."""
        row = sea_state(code)
        t0 = row.t0 if t0 is None else t0
        if t0 is None:
            raise ValueError(f"ShipMotion.from_sea_state: sea state {row.code} has no "
                             f"tabulated modal period; pass t0 (s)")
        return cls(row.hs if hs is None else hs, t0, **kwargs)

    def _rao_matrix(self, raos):
        h = np.zeros((len(DOFS), self.n_components), dtype=complex)
        if raos is None:
            return h
        if not hasattr(raos, "items"):
            raise ValueError(f"ShipMotion: raos must be a mapping from DOF name to RAO, "
                             f"got {type(raos).__name__}")
        for name, rao in raos.items():
            if name not in DOFS:
                raise ValueError(f"ShipMotion: raos has unknown DOF {name!r}; expected "
                                 f"names from {', '.join(DOFS)}")
            if not callable(getattr(rao, "response", None)):
                raise ValueError(f"ShipMotion: raos[{name!r}] must have a "
                                 f"response(omega, omega_e, heading) method, got "
                                 f"{type(rao).__name__}")
            row = np.asarray(rao.response(self.omega, self.omega_e, self.heading),
                             dtype=complex)
            if row.shape != (self.n_components,) or not np.all(np.isfinite(row)):
                raise ValueError(f"ShipMotion: raos[{name!r}].response must return "
                                 f"{self.n_components} finite values, got shape {row.shape}")
            h[DOFS.index(name)] = row
        return h

    def kernel_params(self) -> tuple:
        """(ω_e, cosine and sine coefficients (N, 18)): what a kernel needs to evaluate
        the signal at a scalar t as `evaluate` does (sea_state_blocks.py)."""
        return self.omega_e, self._mc, self._ms

    def evaluate(self, t):
        """Sea-state signal at time t (s): (18,) for a scalar, (n_t, 18) for
        an array of times."""
        if type(t) is float or np.ndim(t) == 0:
            return motion_at(t, self.omega_e, self._mc, self._ms)
        t = np.asarray(t, dtype=float)
        flat = t.ravel()
        out = np.empty((flat.size, N_SIGNALS))
        for i in range(0, flat.size, _CHUNK):
            th = np.multiply.outer(flat[i:i + _CHUNK], self.omega_e)
            out[i:i + _CHUNK] = np.cos(th) @ self._mc + np.sin(th) @ self._ms
        return out.reshape(t.shape + (N_SIGNALS,))

    __call__ = evaluate

    def wave_elevation(self, t):
        """Wave elevation η (m, up) at the ship's origin, moving with the ship."""
        if type(t) is float or np.ndim(t) == 0:
            th = self.omega_e * t
            return float(self._ec @ np.cos(th) + self._es @ np.sin(th))
        t = np.asarray(t, dtype=float)
        flat = t.ravel()
        out = np.empty(flat.size)
        for i in range(0, flat.size, _CHUNK):
            th = np.multiply.outer(flat[i:i + _CHUNK], self.omega_e)
            out[i:i + _CHUNK] = np.cos(th) @ self._ec + np.sin(th) @ self._es
        return out.reshape(t.shape)

    def std(self):
        """Standard deviations (18,) of this realisation over infinite time:
        σ² = Σ_k |c_k|²·ω_e,kⁿ²/2 for displacement (n=0), rate, acceleration."""
        p = np.abs(self.coefficients) ** 2 / 2.0
        we2 = self.omega_e**2
        return np.sqrt(np.concatenate([p.sum(1), (p * we2).sum(1), (p * we2**2).sum(1)]))

    def significant_amplitudes(self):
        """Significant single amplitudes 2σ (18,) of this realisation."""
        return 2.0 * self.std()

    def __repr__(self):
        return (f"ShipMotion({self.spectrum!r}, speed={self.speed:g} m/s, heading="
                f"{math.degrees(self.heading):g} deg, n_components={self.n_components}, "
                f"seed={self.seed})")
