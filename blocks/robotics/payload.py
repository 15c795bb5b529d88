"""The payload a serial arm carries: a rigid body with its centre of mass at the tool point."""

from __future__ import annotations

import math
import numbers

import numpy as np

from .link import inertia_tensor


class Payload:
    """A payload held at the tool point (the origin of the tool frame).

    mass: kg (>= 0). inertia: optional 3×3 tensor about the tool point in tool-frame
    axes, kg·m² (None: a point mass).
    """

    def __init__(self, mass, inertia=None):
        if isinstance(mass, bool) or not isinstance(mass, numbers.Real) or not math.isfinite(mass):
            raise ValueError(f"Payload: parameter 'mass' must be a finite number, got {mass!r}")
        if mass < 0:
            raise ValueError(f"Payload: parameter 'mass' must be >= 0, got {mass}")
        self.mass = float(mass)
        self.inertia = inertia_tensor("Payload", "inertia",
                                      np.zeros((3, 3)) if inertia is None else inertia)

    @classmethod
    def coerce(cls, value) -> Payload:
        """A Payload from None (no payload), a mass in kg, or a Payload."""
        if value is None:
            return cls(0.0)
        if isinstance(value, Payload):
            return value
        if isinstance(value, numbers.Real) and not isinstance(value, bool):
            return cls(value)
        raise ValueError(f"SerialArm: parameter 'payload' must be None, a mass in kg or a "
                         f"Payload, got {value!r}")

    def key(self) -> tuple:
        return (self.mass.hex(), tuple(float(x).hex() for x in self.inertia.ravel()))

    def __repr__(self):
        return f"Payload(mass={self.mass!r}, inertia={self.inertia.tolist()!r})"
