"""Accommodation (admittance) control of a strength amplifier (Kazerooni's extenders)."""
from __future__ import annotations

import math

import numpy as np

from blocksim import Array, Block, Number, Param
from blocks._jit import jitable

from ._gains import apply_gain, kernel_gain, vector_gain


def _limited(v, limit):
    """v scaled to the norm `limit` where it is longer."""
    s = math.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
    return v * (limit / s) if s > limit else v


def _velocity(alpha, is_matrix, k, K, deadband, limit, human, load):
    f = alpha * human + load
    if deadband > 0.0:
        n = math.sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2])
        f = f * (1.0 - deadband / n) if n > deadband else 0.0 * f
    return _limited(apply_gain(is_matrix, k, K, f), limit)


def _accommodation_compiled(t, u, x, d, alpha, is_matrix, k, K, deadband, limit):
    """accommodation_velocity in compiled code: a scalar gain without deadband in one
    loop, the same arithmetic per element (one array made, not three)."""
    human, load = u
    if is_matrix or deadband > 0.0:
        return _velocity(alpha, is_matrix, k, K, deadband, limit, human, load)
    v = np.empty(3)
    for i in range(3):
        v[i] = k * (alpha * human[i] + load[i])
    return _limited(v, limit)


@jitable(compiled=_accommodation_compiled)
def accommodation_velocity(t, u, x, d, alpha, is_matrix, k, K, deadband, limit):
    """ẋ_cmd = K_a·f, f = α·F_human + F_load past the deadband (N), norm limited to
    `limit` (m/s, inf: none); K_a the gain (is_matrix, k, K) of kernel_gain."""
    human, load = u
    return _velocity(alpha, is_matrix, k, K, deadband, limit, human, load)


class Accommodation(Block):
    """Commanded tip velocity ẋ_cmd = K_a·(α·F_human + F_load).

    F_load is the force a wrist sensor between arm and payload measures (−m·g·ẑ at
    rest), so the arm stops where α·F_human = −F_load: the human carries m·g/α.
    Deadband δ (N) on the net force f = α·F_human + F_load, applied to its norm:
    f·max(0, 1 − δ/|f|); the net force, not the human force, is zero at rest, so
    the deadband stops creep from sensor offsets and noise without moving the
    equilibrium. Velocity limit on the norm of ẋ_cmd (scaled, direction kept).
    """

    amplification = Param(Number(min=0, min_exclusive=True), 100.0,
                          "force amplification alpha", unit="-")
    admittance = Param(Array(ndim=(0, 2)), 3e-5,
                       "admittance K_a, a scalar or a 3x3 matrix", unit="m/(N·s)")
    velocity_limit = Param(Number(min=0, min_exclusive=True, optional=True), None,
                           "limit on the norm of the commanded velocity (None: none)",
                           unit="m/s")
    deadband = Param(Number(min=0), 0.0,
                     "deadband on the norm of the net force alpha·F_human + F_load", unit="N")

    def check(self):
        self._ka = vector_gain(self, "admittance")

    def setup(self):
        self._alpha = float(self.amplification)
        self.add_input("human_force", shape=(3,), doc="force of the human on the handle",
                       unit="N")
        self.add_input("load_force", shape=(3,), doc="wrist-sensor force of the payload",
                       unit="N")
        self.add_output("velocity", shape=(3,), doc="commanded tip velocity", unit="m/s")
        limit = math.inf if self.velocity_limit is None else float(self.velocity_limit)
        self.add_kernel("outputs", accommodation_velocity, self._alpha, *kernel_gain(self._ka),
                        float(self.deadband), limit)
