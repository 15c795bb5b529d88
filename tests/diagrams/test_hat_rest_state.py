"""The flagship's hydraulic rest state does not hang on the valves' 1e-13 null leak.

Hand statics (HAT_MODEL.md geometry, calm water, hand still): the arm's rods and
payload weigh on joints 2 and 3 with τ_g = (4345.6, 2686.4) N·m at the home pose
q = (61.640°, −83.973°); the human's m·g/α = 22.24 N upwards at the tip takes
22.24 N × (1.680, 1.110) m off them. Through a linkage at φ = 90° (dL/dθ =
ab/√(a² + b²)) a cylinder holds F = τ/(dL/dθ). A critically centred valve holding it
at rest with the spool open just enough to feed the cross-port bleed Ci has
Ps − p1 = p2 − Pr (equal drops over the two metering edges), hence
p1 = (F + A2·(Ps + Pr))/(A1 + A2), p2 = Ps + Pr − p1, and the spool
u = Ci·(p1 − p2)/(K_v·sg(Ps − p1)).
"""

import math
import os

import numpy as np
import pytest

import blocksim
from blocksim import simulate

HAT = os.path.join(os.path.dirname(__file__), "..", "..", "diagrams", "hat.yaml")
CALM = {"sea_state_on": 0, "hand_motion_on": 0}
G, M, ALPHA = 9.81, 226.7, 100.0
PS, PR, PCR = 20.7e6, 0.2e6, 2e4
A1 = math.pi / 4 * 0.0635 ** 2
A2 = A1 - math.pi / 4 * 0.035 ** 2
KV = 38 / 60000 / math.sqrt(7e6 / 2)
CI = {2: 1.2e-11, 3: 1.8e-11}


def _hand_statics():
    """{joint: (p1, p2, spool)} from the module docstring's statics."""
    reach, height = 1.88 - 0.2, 1.20 - 0.6
    q3 = -math.acos((reach ** 2 + height ** 2 - 2 * 1.2 ** 2) / (2 * 1.2 ** 2))
    q2 = math.atan2(height, reach) - math.atan2(1.2 * math.sin(q3), 1.2 + 1.2 * math.cos(q3))
    x2, x3 = 1.2 * math.cos(q2), 1.2 * math.cos(q2 + q3)       # horizontal lever arms, m
    tau3 = G * (M * x3 + 40.0 * x3 / 2) - M * G / ALPHA * x3
    tau2 = tau3 + G * ((M + 40.0) * x2 + 60.0 * x2 / 2) - M * G / ALPHA * x2
    arm = 0.2 * 0.6 / math.hypot(0.2, 0.6)
    out = {}
    for j, tau in ((2, tau2), (3, tau3)):
        p1 = (tau / arm + A2 * (PS + PR)) / (A1 + A2)
        p2 = PS + PR - p1
        drop = PS - p1
        out[j] = (p1, p2, CI[j] * (p1 - p2) / (KV * drop / (drop ** 2 + PCR ** 2) ** 0.25))
    return out


@pytest.mark.parametrize("leak_free", [("j2",), ("j3",), ("j1", "j2", "j3")])
def test_rest_state_without_valve_leakage_is_the_hand_statics_one(leak_free):
    # j3 alone used to find the valve closed at p1 = p2 = 14.58 MPa, j2 alone no rest
    # state at all (its closed-valve pair, 23.6 MPa, lies above Ps)
    overrides = {**CALM, **{f"hydraulics/{j}.valve_leakage": 0.0 for j in leak_free}}
    r = simulate(blocksim.load(HAT, overrides), t_final=2.0)
    for j, (p1, p2, spool) in _hand_statics().items():
        assert r[f"hydraulics/j{j}.p1"][0] == pytest.approx(p1, rel=1e-6)
        assert r[f"hydraulics/j{j}.p2"][0] == pytest.approx(p2, rel=1e-6)
        if f"j{j}" in leak_free:        # the spool feeds the bleed alone
            assert r.state(f"hydraulics/j{j}/valve")[0] == pytest.approx(spool, rel=1e-5)
    # joint 1 holds (almost) no torque: its vane's pressures also split Ps + Pr evenly,
    # where without a leak any equal pair would balance
    j1 = r["hydraulics/j1.p1"][0] + r["hydraulics/j1.p2"][0]
    assert j1 == pytest.approx(PS + PR, rel=1e-9)
    # the published pressures (HAT_MODEL.md): 12.81/8.09 and 11.19/9.71 MPa
    got = [r[f"hydraulics/j{j}.{p}"][0] / 1e6 for j in (2, 3) for p in ("p1", "p2")]
    assert np.allclose(got, [12.81, 8.09, 11.19, 9.71], atol=0.005)
    # and it is a rest state: nothing moves
    q = r["arm.q"]
    assert np.max(np.abs(q - q[0])) < 1e-9
