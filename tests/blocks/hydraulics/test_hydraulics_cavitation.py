"""Cavitation keeps the oil: a chamber at the floor opens a cavity and refills it (chambers.py).

The expected values come from the oil-mass balance alone, independent of any
integration. With ṗ = β/V·(net inflow) the oil's density goes as exp(p/β), so a
chamber's oil mass (per unit reference density) is M = (V − Vc)·exp(p/β), Vc the
cavity, and dM/dt = exp(p/β)·Q for an inflow Q at chamber pressure. A blocked
chamber keeps its M through any cavitation episode.
"""

import math

import numpy as np
import pytest
from hyd_parts import A1, A2, BETA, STROKE, hat_cylinder, mass
from scipy.optimize import brentq

import blocks
from blocksim import Diagram, simulate

X0, P0 = 0.16, 1e6          # m, Pa: mid-stroke, both chambers at 1 MPa


def _volumes(x):
    return 1e-4 + A1 * x, 1e-4 + A2 * (STROKE - x)


def _blocked_mass(solver, atol):
    """A 100-kg mass on a cylinder with blocked ports, thrown inwards at 1 m/s: the rod
    side cavitates, then both sides in turn, until viscous friction brings it to rest."""
    d = Diagram("blocked_mass")
    d.add("cyl", hat_cylinder(p1_0=P0, p2_0=P0, viscous_friction=1e4))
    d.add("zero", blocks.Constant(0.0))
    d.add("load", mass(100.0, x0=X0, v0=-1.0))
    d.connect("zero", "cyl.Q1", "cyl.Q2")
    d.connect("load.x", "cyl.x")
    d.connect("load.v", "cyl.v")
    d.connect("cyl.force", "load.f")
    return simulate(d, t_final=0.5, solver=solver, rtol=1e-8, atol=atol)


def _rest_by_mass_balance():
    """(x, p1, p2) at rest: each chamber keeps its oil mass, the forces balance."""
    m1, m2 = (v * math.exp(P0 / BETA) for v in _volumes(X0))

    def pressures(x):
        v1, v2 = _volumes(x)
        return BETA * math.log(m1 / v1), BETA * math.log(m2 / v2)

    x = brentq(lambda x: pressures(x)[0] * A1 - pressures(x)[1] * A2, 0.1, 0.2, xtol=1e-15)
    return (x, *pressures(x))


@pytest.mark.parametrize("solver,atol", [("radau", 1e-6), ("radau", 1e-9), ("bdf", 1e-6),
                                         ("rk45", 1e-6)])
def test_a_blocked_mass_comes_to_rest_at_the_pressures_mass_conservation_gives(solver, atol):
    x, p1, p2 = _rest_by_mass_balance()          # 0.16004 m, 0.8158 / 1.1718 MPa
    r = _blocked_mass(solver, atol)
    # both chambers cavitated on the way (so the test exercises the floor) ...
    assert r["cyl.cavity"][:, 0].max() > 1e-6 and r["cyl.cavity"][:, 1].max() > 1e-6
    # ... and the rest state keeps every drop of oil
    assert r["load.v"][-1] == pytest.approx(0.0, abs=1e-6)
    assert r["cyl.p1"][-1] == pytest.approx(p1, rel=1e-6)
    assert r["cyl.p2"][-1] == pytest.approx(p2, rel=1e-6)
    assert r["load.x"][-1] == pytest.approx(x, rel=1e-9)


def test_the_oil_balance_holds_across_cavitation_episodes():
    # the piston is driven x = X0 − a·sin(ωt) (1 mm at 5 Hz: both chambers cavitate in
    # turn, neither reaches relief); chamber 1 is fed Q = 1e-6 m³/s, chamber 2 is blocked.
    # Then at every instant M1(t) − M1(0) = ∫ exp(p1/β)·Q dt and M2(t) = M2(0).
    a, w, q = 1e-3, 2 * math.pi * 5, 1e-6
    motion = blocks.SFunction(output=lambda t, u, x, d: (X0 - a * math.sin(w * t),
                                                  -a * w * math.cos(w * t)),
                       inports=0, outports=["x", "v"])
    d = Diagram("driven")
    d.add("cyl", hat_cylinder(p1_0=P0, p2_0=P0))
    d.add("motion", motion)
    d.add("q", blocks.Constant(q))
    d.add("zero", blocks.Constant(0.0))
    d.connect("q", "cyl.Q1")
    d.connect("zero", "cyl.Q2")
    d.connect("motion.x", "cyl.x")
    d.connect("motion.v", "cyl.v")
    t = np.linspace(0.0, 0.2, 8001)
    r = simulate(d, t_final=0.2, solver="radau", rtol=1e-10, atol=1e-6, output_times=t)
    cav = r["cyl.cavity"]
    assert (cav[:, 0] > 1e-7).any() and (cav[:, 1] > 1e-7).any()
    v1, v2 = _volumes(r["motion.x"])
    m1 = (v1 - cav[:, 0]) * np.exp(r["cyl.p1"] / BETA)
    m2 = (v2 - cav[:, 1]) * np.exp(r["cyl.p2"] / BETA)
    f = q * np.exp(r["cyl.p1"] / BETA)
    fed = np.concatenate([[0.0], np.cumsum(0.5 * (f[1:] + f[:-1]) * np.diff(t))])
    scale = v1[0]
    assert np.max(np.abs(m1 - m1[0] - fed)) < 1e-10 * scale
    assert np.max(np.abs(m2 - m2[0])) < 1e-10 * scale
    # after a whole period the blocked chamber is back at its initial pressure
    assert r["cyl.p2"][-1] == pytest.approx(P0, rel=1e-8)


@pytest.mark.parametrize("q", [-1e-4, 1e-4])
def test_a_chamber_starting_on_a_bound_switches_too(q):
    # p1_0 on the floor and drained: the pressure stays at 0 and the cavity is the oil
    # drawn, Vc = −q·t (to the switch's ε·V0/β = 2.5e-14 m³). p1_0 at the relief setting
    # and fed: it stays there. The chamber at fixed x has V1 = V01 + A1·x.
    p0, pmax = (0.0, 25e6) if q < 0 else (25e6, 25e6)
    d = Diagram("on_a_bound")
    d.add("cyl", hat_cylinder(p1_0=p0, p2_0=1e6, max_pressure=pmax))
    d.add("q", blocks.Constant(q))
    d.add("zero", blocks.Constant(0.0))
    d.add("x", blocks.Constant(X0))
    d.connect("q", "cyl.Q1")
    d.connect("zero", "cyl.Q2", "cyl.v")
    d.connect("x", "cyl.x")
    r = simulate(d, t_final=0.01, solver="radau", rtol=1e-9, atol=1e-6,
                 output_times=np.linspace(0, 0.01, 11))
    assert r["cyl.p1"] == pytest.approx(np.full(11, p0), abs=0.1)
    expected_cavity = -q * r.t if q < 0 else 0.0 * r.t
    assert r["cyl.cavity"][:, 0] == pytest.approx(expected_cavity, abs=1e-13)
    assert r.stats["events"] == 1
