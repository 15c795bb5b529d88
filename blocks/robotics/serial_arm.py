"""A serial arm on a (possibly moving) ship deck: kinematics and rigid-body dynamics.

Equation of motion, robot coordinates q (rad for revolute, m for prismatic joints):

    M(q) q̈ + C(q, q̇) q̇ + g(q) + b_sea(q, q̇, sea) = τ + Jᵀ f_ext

with every vector and the Jacobian in BASE-frame axes (the arm's base frame is
T_ship · T_mount, see base_motion). Two independent implementations sit behind the
same API: method="numeric" (Newton–Euler + composite rigid body, numpy) and
method="symbolic" (Lagrange in sympy, generated and cached Python code).
"""

from __future__ import annotations

import numpy as np

from .base_motion import ship_pose
from .link import Link, snap, vector3
from .payload import Payload

METHODS = ("numeric", "symbolic")


def _transform(name: str, value) -> np.ndarray:
    try:
        T = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"SerialArm: parameter {name!r} must be a 4x4 matrix, "
                         f"got {value!r}") from None
    if T.shape != (4, 4) or not np.all(np.isfinite(T)):
        raise ValueError(f"SerialArm: parameter {name!r} must be a finite 4x4 matrix, "
                         f"got shape {T.shape}")
    if np.abs(T[3] - (0, 0, 0, 1)).max() > 1e-12:
        raise ValueError(f"SerialArm: parameter {name!r} must have last row [0, 0, 0, 1], "
                         f"got {T[3].tolist()}")
    R = T[:3, :3]
    if np.abs(R.T @ R - np.eye(3)).max() > 1e-9 or np.linalg.det(R) < 0:
        raise ValueError(f"SerialArm: parameter {name!r} must have a proper rotation "
                         f"(orthonormal, det +1) in its upper-left 3x3")
    # Rotation entries within 1e-14 of -1, 0, 1 are snapped (exact zeros for both paths).
    T[:3, :3] = np.vectorize(snap)(R)
    T[3] = (0.0, 0.0, 0.0, 1.0)
    return T


def _hex(a: np.ndarray) -> tuple:
    return tuple(float(x).hex() for x in np.ravel(a))


class SerialArm:
    """An n-joint serial arm (standard DH links) carrying a payload at its tool point.

    links: list of `Link`, base to tip.
    gravity: gravity vector in the INERTIAL frame, m/s² (default (0, 0, -9.81)).
    mount: 4×4 pose of the arm's base frame in the ship frame (m, rotation).
    tool: 4×4 pose of the tool frame in the last link frame; its origin is the tool
        point (where the payload sits and external forces act).
    payload: None, a mass in kg, or a `Payload` (mass plus inertia about the tool point).
    method: "numeric" or "symbolic" (derives and caches generated code on first use).

    Sea states are 18 numbers (see base_motion); sea=None means the ship at rest with
    its frame on the inertial frame. f_ext: 3 (force, N) or 6 (force N, moment N·m)
    numbers applied at the tool point, base-frame axes.
    """

    def __init__(self, links, gravity=(0.0, 0.0, -9.81), mount=None, tool=None, payload=None,
                 method="numeric"):
        links = list(links)
        if not links or not all(isinstance(link, Link) for link in links):
            raise ValueError(f"SerialArm: parameter 'links' must be a non-empty list of Link, "
                             f"got {links!r}")
        if method not in METHODS:
            raise ValueError(f"SerialArm: parameter 'method' must be one of {METHODS}, "
                             f"got {method!r}")
        self.links = links
        self.n = len(links)
        self.gravity = vector3("SerialArm", "gravity", gravity)
        self.mount = _transform("mount", np.eye(4) if mount is None else mount)
        self.tool = _transform("tool", np.eye(4) if tool is None else tool)
        self.payload = Payload.coerce(payload)
        self.method = method
        if method == "numeric":
            from .numeric import NumericDynamics
            self._impl = NumericDynamics(self)
        else:
            from .generated import GeneratedDynamics
            self._impl = GeneratedDynamics(self)

    @classmethod
    def from_config(cls, data, evaluate):
        """Build from a diagram file's `objects:` entry (see config.py)."""
        from .config import serial_arm_from_config
        return serial_arm_from_config(cls, data, evaluate)

    def to_config(self) -> dict:
        """Data for a diagram file's `objects:` entry (the inverse of from_config)."""
        from .config import serial_arm_to_config
        return serial_arm_to_config(self)

    def key(self) -> tuple:
        """Exact description of every parameter that changes the dynamics."""
        return (tuple(link.key() for link in self.links), _hex(self.gravity), _hex(self.mount),
                _hex(self.tool), self.payload.key())

    # --- kinematics -----------------------------------------------------------
    def fkine(self, q) -> np.ndarray:
        """4×4 tool pose in the arm's base frame."""
        return self._impl.fkine(q)

    def jacobian(self, q) -> np.ndarray:
        """6×n Jacobian, rows [v; ω] of the tool point, base-frame axes."""
        return self._impl.jacobian(q)

    def tip_velocity(self, q, qd) -> np.ndarray:
        """Tool-point linear velocity relative to the base frame, base axes, m/s (J_v q̇)."""
        return self._impl.tip_velocity(q, qd)

    def base_pose(self, sea=None) -> np.ndarray:
        """4×4 pose of the arm's base frame in the inertial frame, T_ship · T_mount."""
        return ship_pose(sea) @ self.mount

    # --- dynamics -------------------------------------------------------------
    def mass_matrix(self, q) -> np.ndarray:
        """n×n joint-space mass matrix M(q)."""
        return self._impl.mass_matrix(q)

    def coriolis(self, q, qd) -> np.ndarray:
        """The vector C(q, q̇) q̇ (ship at rest, no gravity)."""
        return self._impl.coriolis(q, qd)

    def gravity_load(self, q) -> np.ndarray:
        """Generalized gravity force g(q), ship at rest."""
        return self._impl.gravity_load(q)

    def inverse_dynamics(self, q, qd, qdd, sea=None, f_ext=None) -> np.ndarray:
        """Joint forces τ (N·m or N) giving q̈ under the sea state and tool wrench f_ext."""
        return self._impl.inverse_dynamics(q, qd, qdd, sea, f_ext)

    def forward_dynamics(self, q, qd, tau, sea=None, f_ext=None) -> np.ndarray:
        """Joint accelerations q̈ (Eq. 21.14) for joint forces τ, sea state and f_ext."""
        return self._impl.forward_dynamics(q, qd, tau, sea, f_ext)

    def forward_dynamics_with_load(self, q, qd, tau, sea=None, f_ext=None):
        """(q̈, load force) from one evaluation: what a simulator needs every step.

        The load force is `load_force(q, qd, q̈, sea)` at the q̈ returned.
        """
        return self._impl.forward_with_load(q, qd, tau, sea, f_ext)

    def load_force(self, q, qd, qdd, sea=None) -> np.ndarray:
        """Force (N) a wrist sensor between arm and payload measures, base axes.

        m_p (g - a_p): a_p the payload's inertial acceleration, g the gravity vector,
        both in base-frame axes; -m_p·9.81·ẑ at rest on a level base. f_ext is not
        part of it.
        """
        return self._impl.load_force(q, qd, qdd, sea)

    # --- the generated code -----------------------------------------------------
    def export_source(self, path) -> str:
        """Write the generated Python source of this arm's dynamics to `path`.

        A numeric arm derives it on the spot (or takes it from the cache). Returns the text.
        """
        from .generated import GeneratedDynamics
        impl = self._impl if self.method == "symbolic" else GeneratedDynamics(self)
        text = impl.source()
        with open(path, "w", encoding="utf-8") as fh:
            fh.write(text)
        return text

    def __repr__(self):
        return (f"SerialArm(links={self.links!r}, gravity={self.gravity.tolist()!r}, "
                f"mount={self.mount.tolist()!r}, tool={self.tool.tolist()!r}, "
                f"payload={self.payload!r})")
