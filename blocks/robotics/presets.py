"""Arms shared by tests, benchmarks and diagrams: the HAT arm and the Puma 560.

HAT arm (HAT_MODEL.md, after section 21.4.2 of the Robotics and Automation Handbook;
the real arm's numbers are unpublished, these are the proposed ones). Standard DH,
base yaw, shoulder pitch, elbow pitch:

    joint  d (m)  a (m)  alpha  mass (kg)  link modelled as
    1      0.6    0.2    90°    80         rod from joint 1 to joint 2 (0.632 m)
    2      0      1.2    0      60         rod along x2, 1.2 m
    3      0      1.2    0      40         rod along x3, 1.2 m

Each link is a slender rod between its two joint origins: COM at mid-link,
inertia m·L²/12 about every axis across the rod, zero along it. The payload is a
226.7 kg point mass (2224 N) at the tip (tool = last frame). Home pose
q = (0°, 61.64°, -83.97°) puts the tip at about (1.880, 0, 1.200) m in the base
frame. The arm's base sits 5 m forward of and 3 m above the ship's centre of motion,
with its axes parallel to the ship's.

Puma 560: Corke's standard-DH model (mdl_puma560, Corke & Armstrong-Hélouvry 1994
consensus parameters), without motor armature inertia, gearing and friction.
"""

from __future__ import annotations

import math

import numpy as np

from .link import Link, snap
from .serial_arm import SerialArm

HAT_DH = ((0.6, 0.2, math.pi / 2, 80.0),  # (d m, a m, alpha rad, mass kg) per joint
          (0.0, 1.2, 0.0, 60.0),
          (0.0, 1.2, 0.0, 40.0))
HAT_PAYLOAD = 226.7                                 # kg (2224 N at 9.81 m/s²)
HAT_HOME = np.radians([0.0, 61.64, -83.97])         # rad
HAT_MOUNT = (5.0, 0.0, 3.0)                         # m, base origin in the ship frame
GRAVITY = (0.0, 0.0, -9.81)                         # m/s², inertial frame


def rod_link(d: float, a: float, alpha: float, mass: float, **kw) -> Link:
    """A DH link modelled as a slender rod from joint origin i-1 to joint origin i."""
    ca, sa = snap(math.cos(alpha)), snap(math.sin(alpha))
    # Origin i-1 seen from frame i: inverse of Tz(d)·Tx(a)·Rx(alpha) applied to 0.
    start = np.array([-a, -d * sa, -d * ca])
    length = float(np.linalg.norm(start))
    u = start / length
    inertia = mass * length**2 / 12.0 * (np.eye(3) - np.outer(u, u))
    return Link(a=a, alpha=alpha, d=d, mass=mass, com=start / 2.0, inertia=inertia, **kw)


def hat_arm(method: str = "numeric", mount=True, payload: float = HAT_PAYLOAD) -> SerialArm:
    """The 3-DOF HAT arm. mount=False puts its base on the ship's centre of motion."""
    links = [rod_link(d, a, alpha, m) for d, a, alpha, m in HAT_DH]
    T = np.eye(4)
    if mount:
        T[:3, 3] = HAT_MOUNT
    return SerialArm(links, gravity=GRAVITY, mount=T, payload=payload, method=method)


def _inertia(xx, yy, zz, xy=0.0, yz=0.0, xz=0.0):
    return [[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]]


PUMA560_LINKS = (  # (d, a, alpha, mass, com, inertia about COM), SI units
    (0.0, 0.0, math.pi / 2, 0.0, (0, 0, 0), _inertia(0, 0.35, 0)),
    (0.0, 0.4318, 0.0, 17.4, (-0.3638, 0.006, 0.2275), _inertia(0.13, 0.524, 0.539)),
    (0.15005, 0.0203, -math.pi / 2, 4.8, (-0.0203, -0.0141, 0.070), _inertia(0.066, 0.086, 0.0125)),
    (0.4318, 0.0, math.pi / 2, 0.82, (0, 0.019, 0), _inertia(1.8e-3, 1.3e-3, 1.8e-3)),
    (0.0, 0.0, -math.pi / 2, 0.34, (0, 0, 0), _inertia(0.3e-3, 0.4e-3, 0.3e-3)),
    (0.0, 0.0, 0.0, 0.09, (0, 0, 0.032), _inertia(0.15e-3, 0.15e-3, 0.04e-3)),
)


def puma560(method: str = "numeric", **kw) -> SerialArm:
    """Puma 560 (standard DH, rigid body only). kw go to SerialArm (mount, payload, ...)."""
    links = [Link(a=a, alpha=alpha, d=d, mass=m, com=c, inertia=I)
             for d, a, alpha, m, c, I in PUMA560_LINKS]
    return SerialArm(links, method=method, **kw)
