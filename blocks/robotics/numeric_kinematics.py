"""A numeric arm's kinematics over its DH table as arrays, where numba compiles them:
`dh_frames` and `dh_jacobian`, which NumericDynamics (numeric.py), ManipulatorDynamics'
and ResolvedRate's kernels for a numeric arm call with the table as a parameter.

InverseKinematics' kernels for a numeric arm: in Python they call the arm's own
kinematics (NumericDynamics: these functions); compiled, `dh_tool_position` and
`dh_position_jacobian` below, the same functions over the arm's numbers bound as
constants (equal to rounding; tests/blocks/control/test_kernels_control.py), so each
arm compiles its own code, as a symbolic arm's generated module does.
"""

from __future__ import annotations

import hashlib
import math
import sys
import types

import numpy as np

from blocks._jit import jitable

from . import kinematics
from .products import matmul


@jitable
def dh_transform(a, d, offset, sa, ca, revolute, qi):
    """A_i(q_i) of Link.transform: 4×4, frame i−1 to frame i."""
    theta, dist = (qi + offset, d) if revolute else (offset, qi + d)
    st, ct = math.sin(theta), math.cos(theta)
    return np.array(((ct, -st * ca, st * sa, a * ct), (st, ct * ca, -ct * sa, a * st),
                     (0.0, sa, ca, dist), (0.0, 0.0, 0.0, 1.0)))


@jitable
def dh_frames(dh, tool, q):
    """The frames T_00 = I, T_01, ..., T_0n and the tool frame T_0tool ((n+2)×4×4, base
    frame) of an arm's DH table dh (n×6: a, d, offset, sin α, cos α, revolute) and tool
    pose (4×4) at joint values q (rad or m)."""
    n = q.size
    Ts = np.empty((n + 2, 4, 4))
    T = np.eye(4)
    Ts[0] = T
    for i in range(n):
        r = dh[i]
        T = matmul(T, dh_transform(r[0], r[1], r[2], r[3], r[4], r[5] != 0.0, q[i]))
        Ts[i + 1] = T
    Ts[n + 1] = matmul(T, tool)
    return Ts


@jitable
def dh_jacobian(dh, Ts):
    """The 6×n geometric Jacobian [v; ω] of the tool point (base axes) from the frames of
    dh_frames: z_{i−1} × (p − o_{i−1}) and z_{i−1} for a revolute joint, z_{i−1} and 0
    for a prismatic one."""
    n = dh.shape[0]
    p = Ts[n + 1, :3, 3]
    J = np.zeros((6, n))
    for i in range(n):
        z, o = Ts[i, :3, 2], Ts[i, :3, 3]
        if dh[i, 5] != 0.0:
            w = p - o
            J[0, i] = z[1] * w[2] - z[2] * w[1]
            J[1, i] = z[2] * w[0] - z[0] * w[2]
            J[2, i] = z[0] * w[1] - z[1] * w[0]
            J[3:, i] = z
        else:
            J[:3, i] = z
    return J


def dh_tool_position(q):
    """The tool point (m, base frame); free names DH (n×6: a, d, offset, sin α, cos α,
    revolute) and TOOL (4×4), bound per arm."""
    T = dh_frames(DH, TOOL, q)[q.size + 1]   # noqa: F821 - bound per arm
    return np.array((T[0, 3], T[1, 3], T[2, 3]))


def dh_position_jacobian(q):
    """J_v (3×n, base axes) of the tool point."""
    return dh_jacobian(DH, dh_frames(DH, TOOL, q))[:3]   # noqa: F821 - bound per arm


def dh_table(arm) -> np.ndarray:
    """An arm's DH table as dh_frames takes it (n×6)."""
    return np.array([[link.a, link.d, link.offset, link.sin_alpha, link.cos_alpha,
                      1.0 if link.revolute else 0.0] for link in arm.links])


_made: dict = {}   # an arm's key digest -> its bound kernels


def numeric_kernels(arm):
    """(ik_from_state, ik_from_guess) for a numeric arm (kinematics.py's bodies), once
    per arm description, in a module of their own named by it."""
    digest = hashlib.sha256(repr(arm.key()).encode()).hexdigest()[:24]
    if digest in _made:
        return _made[digest]
    arrays = {"DH": dh_table(arm), "TOOL": np.array(arm.tool, dtype=float),
              "dh_frames": dh_frames, "dh_jacobian": dh_jacobian, "np": np}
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
