"""Energy balance of valve + cylinder + load along a trajectory.

Power drawn from the supply, Ps·Qs − Pr·Qr, splits exactly into
    mechanical power F·v                  (→ kinetic + spring energy of the load)
  + compression power Σ p·V·ṗ/β           (= d/dt Σ V·p²/2β − Σ V̇·p²/2β)
  + losses: throttling Σ Δp·q over the four metering edges, cross-port leakage
    Ci·(p1 − p2)², friction (c·v + Fc·tanh(v/vs))·v  — each ≥ 0.
The −Σ V̇·p²/2β term is the elastic energy carried by the swept volume in the linear
fluid model (ṗ = β/V·(Q − V̇)); it is not a loss and has no sign.
Every power below is computed here from the equations, not read from the blocks.
"""

import math

import numpy as np
import pytest
from hyd_parts import A1, A2, BETA, KV, PR, PS, STROKE, hat_cylinder, hat_valve, mass, wire_actuator

import blocks
from blocksim import Diagram, simulate

PCR2 = 2e4 ** 2
LAP, CL = 0.01, 2e-13            # valve underlap (fraction) and edge leakage (m³/(s·Pa))
CI, C, FC, VS = 3e-12, 1500.0, 250.0, 0.01
M, K, X_REST = 200.0, 2e5, 0.16


def edges(u, p1, p2):
    """[(q, Δp)] of the edges P→A, A→T, P→B, B→T (independent of ServoValve's code)."""
    sg = lambda dp: dp / (dp * dp + PCR2) ** 0.25
    out = []
    for opening, dp in ((u + LAP, PS - p1), (LAP - u, p1 - PR), (LAP - u, PS - p2), (u + LAP, p2 - PR)):
        out.append((KV * max(opening, 0.0) * sg(dp) + CL * dp, dp))
    return out


def powers(u, p1, p2, v):
    (q_pa, _), (q_at, _), (q_pb, _), (q_bt, _) = e = edges(u, p1, p2)
    supply = PS * (q_pa + q_pb) - PR * (q_at + q_bt)
    throttle = sum(q * dp for q, dp in e)
    leak = CI * (p1 - p2) ** 2
    friction = (C * v + FC * math.tanh(v / VS)) * v
    convected = (p1 ** 2 * A1 - p2 ** 2 * A2) * v / (2 * BETA)   # Σ V̇·p²/2β
    return supply, throttle, leak, friction, convected


def test_energy_balance_closes_along_a_trajectory():
    d = Diagram("energy")
    d.add("i", blocks.Sine(amplitude=0.008, frequency=2 * math.pi * 2.5))
    d.add("valve", hat_valve(underlap=LAP, leakage=CL))
    d.add("cyl", hat_cylinder(leakage=CI, viscous_friction=C, coulomb_friction=FC,
                              coulomb_velocity=VS, p1_0=9e6, p2_0=9e6 * A1 / A2))
    d.add("load", mass(M, x0=X_REST, stiffness=K, x_rest=X_REST))
    wire_actuator(d)
    d.connect("i", "valve.i")
    d.add("meter", blocks.SFunction(derivative=lambda t, u, x, dd: powers(*u),
                                    inports=["u", "p1", "p2", "v"], outports=0, x0=[0.0] * 5))
    for port, src in (("u", "valve.spool"), ("p1", "cyl.p1"), ("p2", "cyl.p2"), ("v", "load.v")):
        d.connect(src, f"meter.{port}")
    r = simulate(d, t_final=1.0, solver="radau", rtol=1e-11, atol=1e-9,
                 output_times=np.linspace(0, 1.0, 2001))
    assert r.stats["events"] == 0                       # never at a pressure bound
    x, v, p1, p2 = r["load.x"], r["load.v"], r["cyl.p1"], r["cyl.p2"]
    assert np.ptp(x) > 0.02 and np.max(np.abs(v)) > 0.1   # a real trajectory

    # each loss is ≥ 0 at every recorded instant
    table = np.array([powers(*s) for s in zip(r["valve.spool"], p1, p2, v)])
    assert np.all(table[:, 1:4] >= 0.0)

    supply, throttle, leak, friction, convected = r.final_state.x[-5:]
    mech = 0.5 * M * (v[-1] ** 2 - v[0] ** 2) + 0.5 * K * ((x[-1] - X_REST) ** 2 - (x[0] - X_REST) ** 2)
    stored = lambda k: ((1e-4 + A1 * x[k]) * p1[k] ** 2
                        + (1e-4 + A2 * (STROKE - x[k])) * p2[k] ** 2) / (2 * BETA)
    compression = stored(-1) - stored(0) - convected
    assert min(throttle, leak, friction) > 1e-3 * supply     # every term matters
    assert supply == pytest.approx(mech + compression + throttle + leak + friction, rel=1e-6)
