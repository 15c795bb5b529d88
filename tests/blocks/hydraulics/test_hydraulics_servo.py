"""A position servo: P controller → valve → cylinder → mass, against its first-order model.

Linearised: with the valve's spool lag and the oil's compliance much faster than the
loop, the piston speed is v = G_v·u with u = i/i_rated and i = Kp·(x_cmd − x), so
ẋ = (G_v·Kp/i_rated)·(x_cmd − x): a first-order lag of τ = i_rated/(G_v·Kp).
G_v (extending, no load force): both edges pass the same flow per area,
K_v·√(Ps − p1)/A1 = K_v·√(p2 − Pr)/A2, with p1·A1 = p2·A2; so with r = A2/A1,
p2 = (Pr + r²·Ps)/(1 + r³), p1 = r·p2 and G_v = K_v·√(Ps − p1)/A1.
A critically centred valve adds no damping at null, and the loop rings up at the
hydraulic frequency without some (HAT_MODEL.md); viscous friction c = 2000 N·s/m (the
HAT cylinders' value) damps it, at the price of a load force c·v < 300 N that shifts
G_v by under 1 %.
"""

import math

import numpy as np
import pytest
from hyd_parts import A1, A2, KV, PR, PS, hat_cylinder, hat_valve, mass, wire_actuator

import blocks
from blocks.hydraulics import hydraulic_equilibrium
from blocksim import Diagram, simulate

M, X0, STEP = 100.0, 0.15, 0.02
TAU = 0.1                                    # chosen loop time constant (s)
R = A2 / A1
P2 = (PR + R * R * PS) / (1 + R ** 3)
G_V = KV * math.sqrt(PS - R * P2) / A1       # m/s per unit spool opening
KP = 0.015 / (G_V * TAU)                     # A/m, so that i_rated/(G_v·Kp) = TAU


def servo_diagram():
    valve, cyl = hat_valve(), hat_cylinder(viscous_friction=2000.0)
    eq = hydraulic_equilibrium(valve, cyl, 0.0)          # at rest, no load
    d = Diagram("position_servo")
    d.add("cmd", blocks.Constant(X0 + STEP))
    d.add("err", blocks.Sum("+-"))
    d.add("kp", blocks.Gain(KP))
    d.add("valve", valve)
    d.add("cyl", cyl.with_params(p1_0=eq.p1, p2_0=eq.p2))
    d.add("load", mass(M, x0=X0))
    d.connect("cmd", "err.in1")
    d.connect("load.x", "err.in2")
    d.connect("err", "kp")
    d.connect("kp", "valve.i")
    wire_actuator(d)
    return d


RUNS = {"radau": dict(rtol=1e-6, atol=1e-8), "bdf": dict(rtol=1e-6, atol=1e-8),
        "rk4": dict(dt=1e-4)}
GRID = np.linspace(0.0, 1.0, 1001)


@pytest.fixture(scope="module")
def results():
    model = servo_diagram().compile()
    return {name: simulate(model, t_final=1.0, solver=name, output_times=GRID, **kw)
            for name, kw in RUNS.items()}


@pytest.mark.parametrize("solver", list(RUNS))
def test_servo_settles_with_the_linearised_time_constant(results, solver):
    r = results[solver]
    e = X0 + STEP - r["load.x"]
    assert e[-1] == pytest.approx(0.0, abs=1e-3 * STEP)          # settled on the command
    assert np.max(np.abs(r["valve.spool"])) < 1.0                # linear: never saturated
    # slope of ln e over the decay from 70 % to 5 % of the step: −1/τ
    window = (e < 0.7 * STEP) & (e > 0.05 * STEP)
    slope = np.polyfit(r.t[window], np.log(e[window]), 1)[0]
    assert -1.0 / slope == pytest.approx(TAU, rel=0.10)


def test_solvers_agree(results):
    # each run is accurate to far better than 1e-4 of the step (rtol 1e-6; RK4 at 0.1 ms)
    x = {name: r["load.x"] for name, r in results.items()}
    assert np.max(np.abs(x["bdf"] - x["radau"])) < 1e-4 * STEP
    assert np.max(np.abs(x["rk4"] - x["radau"])) < 1e-4 * STEP
