"""Response amplitude operators (RAOs): ship motion per metre of wave amplitude.

An RAO is any object with ``response(omega, omega_e, heading)`` returning the
complex response H(ω) for wave frequencies ``omega`` (rad/s, array), their
*signed* encounter frequencies ``omega_e`` (rad/s, see
:mod:`blocks.marine.encounter`) and the wave heading β (rad). The motion due
to one wave component of amplitude a and phase ε is

    x(t) = Re{H·a·e^{i(ω_e·t + ε)}} = |H|·a·cos(ω_e·t + ε + ∠H),

relative to the wave elevation a·cos(ω_e·t + ε) at the ship's origin. Units:
translations (heave, surge, sway) m/m, rotations (roll, pitch, yaw) rad/m.
Frame and signs as in :mod:`blocks.marine.signals` (x forward, y to port,
z up; roll lifts port, pitch puts the bow down, yaw turns the bow to port).
"""
from __future__ import annotations

import math

import numpy as np

from . import _checks
from .encounter import GRAVITY
from .signals import DOFS

ROTATIONS = ("roll", "pitch", "yaw")
TWO_PI = 2.0 * math.pi


def _fold(heading):
    """Heading wrapped to [0, 2π) and folded onto [0, π] (port/starboard mirror)."""
    b = heading % TWO_PI
    return b, (b if b <= math.pi else TWO_PI - b)


class TabulatedRAO:
    """RAO tabulated against wave frequency, optionally against heading.

    omega: wave frequencies (rad/s, increasing); amplitude (m/m or rad/m) and
    phase (rad) of shape (n_omega,) or (n_headings, n_omega); headings (rad,
    increasing, within [0, 2π]) when the tables are 2-D. Amplitude and
    unwrapped phase are interpolated linearly; outside the tabulated
    frequencies or headings the end values are held. The table must follow
    the convention of the module docstring (phase relative to the wave
    elevation at the ship's origin, for the ship's speed).
    """

    def __init__(self, omega, amplitude, phase, headings=None):
        owner = "TabulatedRAO"
        self.omega = _checks.array(owner, "omega", omega, min_len=2, increasing=True,
                                   minimum=0.0)
        ndim = 1 if headings is None else 2
        amp = _checks.array(owner, "amplitude", amplitude, ndim=ndim, minimum=0.0)
        ph = _checks.array(owner, "phase", phase, ndim=ndim)
        for name, arr in (("amplitude", amp), ("phase", ph)):
            if arr.shape[-1] != self.omega.size:
                raise ValueError(f"{owner}: {name} must have {self.omega.size} values "
                                 f"along its last axis (one per omega), got {arr.shape[-1]}")
        if headings is None:
            self.headings = None
            amp, ph = amp[None, :], ph[None, :]
        else:
            self.headings = _checks.array(owner, "headings", headings, increasing=True,
                                          minimum=0.0)
            if self.headings[-1] > TWO_PI + 1e-9:
                raise ValueError(f"{owner}: headings must lie within [0, 2π] rad, "
                                 f"got maximum {self.headings[-1]:g}")
            if amp.shape[0] != self.headings.size or ph.shape[0] != self.headings.size:
                raise ValueError(f"{owner}: amplitude and phase must have "
                                 f"{self.headings.size} rows (one per heading), got "
                                 f"{amp.shape[0]} and {ph.shape[0]}")
        self.amplitude = amp
        self.phase = np.unwrap(np.unwrap(ph, axis=1), axis=0)

    def _rows(self, heading):
        """Amplitude and phase rows interpolated to ``heading``."""
        if self.headings is None or self.headings.size == 1:
            return self.amplitude[0], self.phase[0]
        b = float(np.clip(heading % TWO_PI, self.headings[0], self.headings[-1]))
        i = int(np.clip(np.searchsorted(self.headings, b) - 1, 0, self.headings.size - 2))
        w = (b - self.headings[i]) / (self.headings[i + 1] - self.headings[i])
        return ((1 - w) * self.amplitude[i] + w * self.amplitude[i + 1],
                (1 - w) * self.phase[i] + w * self.phase[i + 1])

    def response(self, omega, omega_e, heading):
        amp, ph = self._rows(heading)
        omega = np.asarray(omega, dtype=float)
        return np.interp(omega, self.omega, amp) * np.exp(1j * np.interp(omega, self.omega, ph))


def _sinc(x):
    return np.sinc(x / math.pi)          # sin(x)/x


def _slope_fit(x):
    """3(sin x − x cos x)/x³: slope of the least-squares plane fitted to a
    cosine wave over a strip of half-width x/k, relative to its peak slope."""
    x = np.asarray(x, dtype=float)
    small = np.abs(x) < 1e-2
    xs = np.where(small, 1.0, x)
    return np.where(small, 1.0 - x**2 / 10.0, 3.0 * (np.sin(xs) - xs * np.cos(xs)) / xs**3)


class ParametricRAO:
    """Second-order response to wave forcing averaged over the waterplane.

    H(ω, β) = G(β)·E(ω, β) / (1 − (ω_e/ω_n)² + 2iζ·ω_e/ω_n)

    with the dynamics evaluated at the signed encounter frequency ω_e (the hull
    is forced at ω_e). E is the motion of a massless raft of the effective
    waterplane ``length`` × ``beam`` (m) riding the wave (k = ω²/g,
    kx = k·cos β, ky = k·sin β, a = length/2, b = beam/2, s_c = sign cos β,
    s_s = sign sin β, sinc(x) = sin x/x, F(x) = 3(sin x − x·cos x)/x³):

    - heave: sinc(kx·a)·sinc(ky·b)            (→ 1 m/m in long waves)
    - pitch: i·s_c·k·F(kx·a)·sinc(ky·b)       (→ k, the wave slope, rad/m)
    - roll:  −i·s_s·k·F(ky·b)·sinc(kx·a)      (→ k)
    - yaw:   −s_c·s_s·k·F(kx·a)·sinc(ky·b)    (→ k)
    - surge: −i·s_c·sinc(kx·a)·sinc(ky·b)     (→ 1, the orbital motion, m/m)
    - sway:  −i·s_s·sinc(kx·a)·sinc(ky·b)     (→ 1)

    G(β) is the *static gain*, the long-wave limit of |H|/|E|: for heave 1
    means the ship follows the surface (1 m/m); for roll, pitch and yaw 1 means
    the angle equals the maximum wave slope k·a (pitch ≈ |cos β|, roll ≈
    |sin β| for a ship that follows the surface); for surge and sway, the
    fraction of the horizontal orbital motion. ``gain`` is a number or one
    value per entry of ``headings`` (rad, increasing, in [0, π]), interpolated
    linearly in the heading folded onto [0, π]; waves from the other side
    (β → 2π − β) mirror the motion through s_s.

    natural_frequency ω_n (rad/s) and damping ratio ζ set the dynamics; with
    ``natural_frequency=None`` there is no dynamic filter (kinematic response).
    For surge, sway and yaw (no hydrostatic restoring) ω_n, ζ are a low-pass
    standing for the hull's inertia and damping, not a resonance.
    """

    def __init__(self, excitation, natural_frequency=None, damping=0.0, gain=1.0,
                 headings=None, length=0.0, beam=0.0):
        owner = "ParametricRAO"
        self.excitation = _checks.choice(owner, "excitation", excitation, DOFS)
        if natural_frequency is None:
            self.natural_frequency = None
            self.damping = _checks.number(owner, "damping", damping, minimum=0.0)
        else:
            self.natural_frequency = _checks.number(owner, "natural_frequency",
                                                    natural_frequency, "rad/s",
                                                    minimum=0.0, strict=True)
            self.damping = _checks.number(owner, "damping", damping, minimum=0.0,
                                          strict=True)
        self.length = _checks.number(owner, "length", length, "m", minimum=0.0)
        self.beam = _checks.number(owner, "beam", beam, "m", minimum=0.0)
        if headings is None:
            self.headings = None
            self.gain = np.array([_checks.number(owner, "gain", gain, minimum=0.0)])
        else:
            self.headings = _checks.array(owner, "headings", headings, increasing=True,
                                          minimum=0.0)
            if self.headings[-1] > math.pi + 1e-9:
                raise ValueError(f"{owner}: headings must lie within [0, π] rad (the "
                                 f"other side is mirrored), got maximum "
                                 f"{self.headings[-1]:g}")
            self.gain = _checks.array(owner, "gain", gain, minimum=0.0)
            if self.gain.shape != self.headings.shape:
                raise ValueError(f"{owner}: gain must have one value per heading "
                                 f"({self.headings.size}), got {self.gain.size}")

    def static_gain(self, heading):
        """G(β) for a heading β (rad)."""
        if self.headings is None:
            return float(self.gain[0])
        return float(np.interp(_fold(heading)[1], self.headings, self.gain))

    def excitation_shape(self, omega, heading):
        """E(ω, β) of the class docstring (m/m or rad/m)."""
        b, _ = _fold(heading)
        omega = np.asarray(omega, dtype=float)
        k = omega**2 / GRAVITY
        qx = k * math.cos(b) * self.length / 2.0
        qy = k * math.sin(b) * self.beam / 2.0
        sc = 1.0 if math.cos(b) >= -1e-12 else -1.0   # exactly beam: as following
        ss = 1.0 if b <= math.pi else -1.0
        e = self.excitation
        if e == "heave":
            return _sinc(qx) * _sinc(qy) + 0j
        if e == "pitch":
            return 1j * sc * k * _slope_fit(qx) * _sinc(qy)
        if e == "roll":
            return -1j * ss * k * _slope_fit(qy) * _sinc(qx)
        if e == "yaw":
            return -sc * ss * k * _slope_fit(qx) * _sinc(qy) + 0j
        side = sc if e == "surge" else ss
        return -1j * side * _sinc(qx) * _sinc(qy)

    def dynamics(self, omega_e):
        """1/(1 − r² + 2iζr), r = ω_e/ω_n, at signed encounter frequencies."""
        omega_e = np.asarray(omega_e, dtype=float)
        if self.natural_frequency is None:
            return np.ones_like(omega_e, dtype=complex)
        r = omega_e / self.natural_frequency
        return 1.0 / (1.0 - r**2 + 2j * self.damping * r)

    def response(self, omega, omega_e, heading):
        return (self.static_gain(heading) * self.excitation_shape(omega, heading)
                * self.dynamics(omega_e))

    def with_gain(self, gain, headings=None):
        """A copy with other static gains (same shape and dynamics)."""
        return ParametricRAO(self.excitation, self.natural_frequency, self.damping,
                             gain, headings, self.length, self.beam)
