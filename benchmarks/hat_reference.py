"""A hand-written, monolithic RHS of the HAT model (diagrams/hat.yaml) — the baseline.

The equations of every block of the flagship diagram, transcribed once more by hand
into one function from HAT_MODEL.md and the block docs (docs/hydraulics.md,
docs/human_and_control.md): sea-state ramp, hand, human impedance, accommodation,
resolved rate, three PID controllers, three servo valves, the rotary actuator, two
cylinders with their linkages. Two library pieces are shared rather than rewritten,
because re-deriving them here would test nothing about the diagram: the arm's
generated Lagrange dynamics (`SerialArm.forward_dynamics_with_load`, `jacobian`,
`fkine`) and the sea's sum of sinusoids (`ShipMotion.evaluate`).

The state vector has the diagram's layout (model.state_names()):
    planner q_des (3) | Gc1, Gc2, Gc3 (integral, filter) | j1 spool, p1, p2 |
    j2 spool, p1, p2 | j3 spool, p1, p2 | arm q (3), qd (3)
"""

from __future__ import annotations

import math

import numpy as np

from blocks.marine import ShipMotion, destroyer, knots
from blocks.robotics import SerialArm
from blocks.robotics.presets import rod_link

# --- the numbers of diagrams/hat.yaml and its subsystem files (HAT_MODEL.md) ----------
G, M_PAYLOAD = 9.81, 226.7
ALPHA, K_A, K_H, B_H = 100.0, 3.0e-5, 500.0, 15.0
TIP_HOME = np.array([1.88, 0.0, 1.20])
HAND_AMP = np.array([0.006, 0.004, 0.018])
HAND_W = np.array([0.21, 0.33, 0.13])
KP = np.array([0.40, 0.25, 0.25])
KI = np.array([1.20, 0.75, 0.75])
KD = np.array([0.020, 0.005, 0.005])
N_FILTER, I_MAX = 200.0, 0.015
PS, PR, BETA = 20.7e6, 0.2e6, 1.0e9
P_CR2 = 2.0e4 ** 2
TAU_SPOOL, I_RATED, VALVE_LEAK = 0.003, 0.015, 1.0e-13
KV = [q / math.sqrt(7.0e6 / 2.0) for q in (10 / 60000, 38 / 60000, 38 / 60000)]
CI = [6.0e-12, 1.2e-11, 1.8e-11]
# joint 1: vane actuator
D_VANE, V0_VANE, ANGLE = 2.5e-4, 5.0e-5, 100 * math.pi / 180
C_VANE, TC_VANE = 200.0, 30.0
# joints 2, 3: cylinders and linkages
A1 = math.pi / 4 * 0.0635 ** 2
A2 = math.pi / 4 * (0.0635 ** 2 - 0.035 ** 2)
STROKE, L_RETRACTED, V0_CYL = 0.32, 0.455, 1.0e-4
C_CYL, FC_CYL = 2000.0, 300.0
PIN_A, PIN_B = 0.20, 0.60
# the linkages' pin radii are at 90° in the home pose: φ0 = π/2 − q, q from the closed-form
# (elbow-up) inverse kinematics of TIP_HOME
_REACH, _HEIGHT = math.hypot(TIP_HOME[0], TIP_HOME[1]) - 0.2, TIP_HOME[2] - 0.6
_Q3 = -math.acos((_REACH ** 2 + _HEIGHT ** 2 - 2 * 1.2 ** 2) / (2 * 1.2 * 1.2))
_Q2 = math.atan2(_HEIGHT, _REACH) - math.atan2(1.2 * math.sin(_Q3), 1.2 + 1.2 * math.cos(_Q3))
PHI0 = [None, math.pi / 2 - _Q2, math.pi / 2 - _Q3]
SEA_RAMP = 10.0


def hat_arm():
    links = [rod_link(0.6, 0.2, math.pi / 2, 80.0), rod_link(0.0, 1.2, 0.0, 60.0),
             rod_link(0.0, 1.2, 0.0, 40.0)]
    mount = np.eye(4)
    mount[:3, 3] = (5.0, 0.0, 3.0)
    return SerialArm(links, gravity=(0, 0, -G), mount=mount, payload=M_PAYLOAD, method="symbolic")


def sg(dp):
    return dp / math.sqrt(math.sqrt(dp * dp + P_CR2))


def valve_flows(u, p1, p2, kv):
    u = min(max(u, -1.0), 1.0)
    if u >= 0.0:
        q1 = kv * u * sg(PS - p1)
        q2 = -kv * u * sg(p2 - PR)
    else:
        q1 = kv * u * sg(p1 - PR)
        q2 = -kv * u * sg(PS - p2)
    # null leakage of each metering edge
    q1 += VALVE_LEAK * ((PS - p1) - (p1 - PR))
    q2 += VALVE_LEAK * ((PS - p2) - (p2 - PR))
    return q1, q2


class HatReference:
    """fun(t, x) of the whole HAT model in one function (see the module docstring)."""

    def __init__(self, seed=1, heading=3 * math.pi / 4, sea_on=1.0, hand_on=1.0):
        self.arm = hat_arm()
        self.sea = ShipMotion.from_sea_state(5, speed=knots(20.0), heading=heading,
                                             raos=destroyer(), n_components=100, seed=seed)
        self.sea_on, self.hand_on = sea_on, hand_on
        self.hand_point = TIP_HOME + np.array([0, 0, M_PAYLOAD * G / (ALPHA * K_H)])

    def sea_state(self, t):
        eta = self.sea.evaluate(t) * self.sea_on
        if t >= SEA_RAMP:
            return eta
        s = max(t, 0.0) / SEA_RAMP
        r = s ** 3 * (10 - 15 * s + 6 * s * s)
        r1 = 30 * s * s * (1 - s) ** 2 / SEA_RAMP
        r2 = 60 * s * (1 - s) * (1 - 2 * s) / SEA_RAMP ** 2
        p, v, a = eta[:6], eta[6:12], eta[12:]
        return np.concatenate([r * p, r1 * p + r * v, r2 * p + 2 * r1 * v + r * a])

    def __call__(self, t, x):
        arm = self.arm
        q_des, q, qd = x[0:3], x[18:21], x[21:24]
        # human: hand on the deck plus its sines, impedance to the tip
        hand = self.hand_point + self.hand_on * HAND_AMP * np.sin(HAND_W * t)
        hand_v = self.hand_on * HAND_AMP * HAND_W * np.cos(HAND_W * t)
        tip = arm.fkine(q)[:3, 3]
        f_h = K_H * (hand - tip) + B_H * (hand_v - arm.tip_velocity(q, qd))
        # joint controllers and valves
        e = q_des - q
        dx = np.empty(24)
        current = np.empty(3)
        for j in range(3):
            integral, filt = x[3 + 2 * j], x[4 + 2 * j]
            v = KP[j] * e[j] + integral + KD[j] * N_FILTER * (e[j] - filt)
            current[j] = min(max(v, -I_MAX), I_MAX)
            dx[3 + 2 * j] = KI[j] * e[j]
            dx[4 + 2 * j] = N_FILTER * (e[j] - filt)
        tau = np.empty(3)
        # joint 1: valve and vane actuator
        spool, p1, p2 = x[9], x[10], x[11]
        dx[9] = (min(max(current[0] / I_RATED, -1.0), 1.0) - spool) / TAU_SPOOL
        q1, q2 = valve_flows(spool, p1, p2, KV[0])
        th = min(max(q[0], -ANGLE), ANGLE)
        v1, v2 = V0_VANE + D_VANE * (th + ANGLE), V0_VANE + D_VANE * (ANGLE - th)
        leak = CI[0] * (p1 - p2)
        dx[10] = BETA / v1 * (q1 - D_VANE * qd[0] - leak)
        dx[11] = BETA / v2 * (q2 + D_VANE * qd[0] + leak)
        tau[0] = D_VANE * (p1 - p2) - C_VANE * qd[0] - TC_VANE * math.tanh(qd[0] / 0.01)
        # joints 2, 3: valve, cylinder, "theta to L"
        for j in (1, 2):
            k = 12 + 3 * (j - 1)
            spool, p1, p2 = x[k], x[k + 1], x[k + 2]
            dx[k] = (min(max(current[j] / I_RATED, -1.0), 1.0) - spool) / TAU_SPOOL
            q1, q2 = valve_flows(spool, p1, p2, KV[j])
            phi = q[j] + PHI0[j]
            length = math.sqrt(PIN_A ** 2 + PIN_B ** 2 - 2 * PIN_A * PIN_B * math.cos(phi))
            arm_ratio = PIN_A * PIN_B * math.sin(phi) / length          # dL/dθ, m/rad
            ext = min(max(length - L_RETRACTED, 0.0), STROKE)
            vel = arm_ratio * qd[j]
            v1, v2 = V0_CYL + A1 * ext, V0_CYL + A2 * (STROKE - ext)
            leak = CI[j] * (p1 - p2)
            dx[k + 1] = BETA / v1 * (q1 - A1 * vel - leak)
            dx[k + 2] = BETA / v2 * (q2 + A2 * vel + leak)
            force = p1 * A1 - p2 * A2 - C_CYL * vel - FC_CYL * math.tanh(vel / 0.01)
            tau[j] = force * arm_ratio
        # arm on the moving deck; accommodation and resolved rate
        qdd, load = arm.forward_dynamics_with_load(q, qd, tau, self.sea_state(t), f_h)
        dx[18:21] = qd
        dx[21:24] = qdd
        velocity = K_A * (ALPHA * f_h + load)
        dx[0:3] = np.linalg.solve(arm.jacobian(q_des)[:3], velocity)
        return dx

    def tip(self, x):
        """Tip positions (m, base frame) of states x (n, 24)."""
        return np.array([self.arm.fkine(row[18:21])[:3, 3] for row in np.atleast_2d(x)])
