"""InverseKinematics' kernels for a numeric arm: its tool point and position Jacobian
from the DH table as arrays, where numba compiles them.

In Python the kernels call the arm's own kinematics (NumericDynamics, Python objects:
the normal mode's values, unchanged); compiled, `dh_tool_position` and
`dh_position_jacobian` below, the same standard-DH products over the arm's numbers
(equal to rounding; tests/blocks/control/test_kernels_control.py). The arm's numbers
are the compiled functions' constants, so each arm compiles its own code, as a
symbolic arm's generated module does.
"""

from __future__ import annotations

import hashlib
import math
import sys
import types

import numpy as np

from blocks._jit import jitable

from . import kinematics


@jitable
def dh_transform(a, d, offset, sa, ca, revolute, qi):
    """A_i(q_i) of Link.transform: 4×4, frame i−1 to frame i."""
    theta, dist = (qi + offset, d) if revolute else (offset, qi + d)
    st, ct = math.sin(theta), math.cos(theta)
    return np.array(((ct, -st * ca, st * sa, a * ct), (st, ct * ca, -ct * sa, a * st),
                     (0.0, sa, ca, dist), (0.0, 0.0, 0.0, 1.0)))


def dh_tool_position(q):
    """The tool point (m, base frame); free names DH (n×6: a, d, offset, sin α, cos α,
    revolute) and TOOL (4×4), bound per arm."""
    T = np.eye(4)
    for i in range(q.size):
        r = DH[i]   # noqa: F821 - bound per arm
        T = T @ dh_transform(r[0], r[1], r[2], r[3], r[4], r[5] != 0.0, q[i])
    T = T @ TOOL   # noqa: F821
    return np.array((T[0, 3], T[1, 3], T[2, 3]))


def dh_position_jacobian(q):
    """J_v (3×n, base axes) of the tool point: z_{i−1} × (p − o_{i−1}) for a revolute
    joint, z_{i−1} for a prismatic one."""
    n = q.size
    T = np.eye(4)
    z, o = np.empty((n, 3)), np.empty((n, 3))
    for i in range(n):
        for k in range(3):
            z[i, k], o[i, k] = T[k, 2], T[k, 3]
        r = DH[i]   # noqa: F821
        T = T @ dh_transform(r[0], r[1], r[2], r[3], r[4], r[5] != 0.0, q[i])
    T = T @ TOOL   # noqa: F821
    J = np.empty((3, n))
    for i in range(n):
        if DH[i, 5] != 0.0:   # noqa: F821
            w = (T[0, 3] - o[i, 0], T[1, 3] - o[i, 1], T[2, 3] - o[i, 2])
            J[0, i] = z[i, 1] * w[2] - z[i, 2] * w[1]
            J[1, i] = z[i, 2] * w[0] - z[i, 0] * w[2]
            J[2, i] = z[i, 0] * w[1] - z[i, 1] * w[0]
        else:
            for k in range(3):
                J[k, i] = z[i, k]
    return J


_made: dict = {}   # an arm's key digest -> its bound kernels


def numeric_kernels(arm):
    """(ik_from_state, ik_from_guess) for a numeric arm (kinematics.py's bodies), once
    per arm description, in a module of their own named by it."""
    digest = hashlib.sha256(repr(arm.key()).encode()).hexdigest()[:24]
    if digest in _made:
        return _made[digest]
    dh = np.array([[link.a, link.d, link.offset, link.sin_alpha, link.cos_alpha,
                    1.0 if link.revolute else 0.0] for link in arm.links])
    arrays = {"DH": dh, "TOOL": np.array(arm.tool, dtype=float), "dh_transform": dh_transform,
              "np": np, "math": math}
    compiled_position = types.FunctionType(dh_tool_position.__code__, arrays,
                                           "dh_tool_position")
    compiled_jacobian = types.FunctionType(dh_position_jacobian.__code__, arrays,
                                           "dh_position_jacobian")

    def tool_position(q):
        return arm.fkine(q)[:3, 3]

    def position_jacobian(q):
        return arm.jacobian(q)[:3]

    jitable(tool_position, compiled=compiled_position)
    jitable(position_jacobian, compiled=compiled_jacobian)
    name = f"blocks_numeric_arm_{digest}"
    module = types.ModuleType(name)
    names = {**vars(kinematics), "__name__": name, "tool_position": tool_position,
             "position_jacobian": position_jacobian}
    for key, function in (("iterate", kinematics.lm_iterate),
                          ("solve_tip", kinematics.solve_tip),
                          ("ik_from_state", kinematics.ik_from_state),
                          ("ik_from_guess", kinematics.ik_from_guess)):
        names[key] = types.FunctionType(function.__code__, names, function.__name__)
    module.__dict__.update(names)
    sys.modules[name] = module   # numba's disk cache names the kernels' module
    _made[digest] = names["ik_from_state"], names["ik_from_guess"]
    return _made[digest]
