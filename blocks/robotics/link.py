"""One link of a serial arm in standard (distal) Denavit–Hartenberg form.

The transform from frame i-1 to frame i is

    A_i = Rz(theta) · Tz(d) · Tx(a) · Rx(alpha),

with theta = q + offset for a revolute joint and d = q + d for a prismatic one. Joint i
moves about / along the z axis of frame i-1; the link's mass properties are given in
its own frame i (the frame after the transform).
"""

from __future__ import annotations

import math
import numbers

import numpy as np

JOINT_TYPES = ("revolute", "prismatic")

# sin/cos of a DH twist closer than this to -1, 0 or 1 are snapped to it, so that
# alpha = pi/2 gives an exact 0 (6e-17 otherwise) in both dynamics paths.
_SNAP = 1e-14


def snap(x: float) -> float:
    """x rounded to -1, 0 or 1 when within 1e-14 of it (exact zeros keep code small)."""
    for k in (-1.0, 0.0, 1.0):
        if abs(x - k) < _SNAP:
            return k
    return float(x)


def _number(name: str, value) -> float:
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ValueError(f"Link: parameter {name!r} must be a real number, got {value!r}")
    value = float(value)
    if not math.isfinite(value):
        raise ValueError(f"Link: parameter {name!r} must be finite, got {value}")
    return value


def vector3(owner: str, name: str, value) -> np.ndarray:
    """`value` as a finite float 3-vector, or ValueError naming owner and parameter."""
    try:
        v = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{owner}: parameter {name!r} must be 3 numbers, got {value!r}") from None
    if v.shape != (3,) or not np.all(np.isfinite(v)):
        raise ValueError(f"{owner}: parameter {name!r} must be 3 finite numbers, got {value!r}")
    return v


def inertia_tensor(owner: str, name: str, value) -> np.ndarray:
    """`value` as a symmetric positive semi-definite 3×3 float array (kg·m²)."""
    try:
        inertia = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{owner}: parameter {name!r} must be a 3x3 matrix, "
                         f"got {value!r}") from None
    if inertia.shape != (3, 3) or not np.all(np.isfinite(inertia)):
        raise ValueError(f"{owner}: parameter {name!r} must be a finite 3x3 matrix, "
                         f"got shape {inertia.shape}")
    scale = 1e-9 * (1.0 + np.abs(inertia).max())
    if np.abs(inertia - inertia.T).max() > scale:
        raise ValueError(f"{owner}: parameter {name!r} must be symmetric, got {inertia.tolist()}")
    inertia = 0.5 * (inertia + inertia.T)
    if np.linalg.eigvalsh(inertia).min() < -scale:
        raise ValueError(f"{owner}: parameter {name!r} must be positive semi-definite, "
                         f"got eigenvalues {np.linalg.eigvalsh(inertia).tolist()}")
    return inertia


class Link:
    """A rigid link and the joint that moves it (standard DH, SI units).

    a: link length, m (along x_i). alpha: link twist, rad (about x_i).
    d: link offset, m (along z_{i-1}); for a prismatic joint the joint value adds to it.
    offset: joint-angle offset, rad; for a revolute joint theta = q + offset.
    joint: "revolute" (q in rad) or "prismatic" (q in m).
    mass: link mass, kg (>= 0).
    com: centre of mass in the link's own frame i, m.
    inertia: 3×3 inertia tensor about the centre of mass, axes of frame i, kg·m².
    """

    def __init__(self, a, alpha, d, offset=0.0, joint="revolute", mass=0.0,
                 com=(0.0, 0.0, 0.0), inertia=None):
        self.a = _number("a", a)
        self.alpha = _number("alpha", alpha)
        self.d = _number("d", d)
        self.offset = _number("offset", offset)
        if joint not in JOINT_TYPES:
            raise ValueError(f"Link: parameter 'joint' must be one of {JOINT_TYPES}, got {joint!r}")
        self.joint = joint
        self.mass = _number("mass", mass)
        if self.mass < 0:
            raise ValueError(f"Link: parameter 'mass' must be >= 0, got {mass}")
        self.com = vector3("Link", "com", com)
        self.inertia = inertia_tensor("Link", "inertia",
                                      np.zeros((3, 3)) if inertia is None else inertia)
        # Snapped sin/cos of the twist, shared by both dynamics paths.
        self.sin_alpha = snap(math.sin(self.alpha))
        self.cos_alpha = snap(math.cos(self.alpha))

    @property
    def revolute(self) -> bool:
        return self.joint == "revolute"

    @property
    def has_mass(self) -> bool:
        """True when the link contributes to the dynamics (mass or inertia nonzero)."""
        return self.mass > 0 or bool(np.any(self.inertia))

    def theta_d(self, q: float) -> tuple[float, float]:
        """(theta in rad, d in m) of this link at joint value q."""
        if self.revolute:
            return q + self.offset, self.d
        return self.offset, q + self.d

    def transform(self, q: float) -> np.ndarray:
        """4×4 homogeneous transform A_i(q) from frame i-1 to frame i."""
        theta, d = self.theta_d(q)
        st, ct = math.sin(theta), math.cos(theta)
        sa, ca = self.sin_alpha, self.cos_alpha
        return np.array([[ct, -st * ca, st * sa, self.a * ct],
                         [st, ct * ca, -ct * sa, self.a * st],
                         [0.0, sa, ca, d],
                         [0.0, 0.0, 0.0, 1.0]])

    def key(self) -> tuple:
        """Exact, hashable description of every parameter (used for the code cache)."""
        return (self.joint, self.a.hex(), self.alpha.hex(), self.d.hex(), self.offset.hex(),
                self.mass.hex(), tuple(float(x).hex() for x in self.com),
                tuple(float(x).hex() for x in self.inertia.ravel()))

    def __repr__(self):
        return (f"Link(a={self.a!r}, alpha={self.alpha!r}, d={self.d!r}, offset={self.offset!r}, "
                f"joint={self.joint!r}, mass={self.mass!r}, com={self.com.tolist()!r}, "
                f"inertia={self.inertia.tolist()!r})")
