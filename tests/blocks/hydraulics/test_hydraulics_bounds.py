"""Chamber pressures stay within [min_pressure, max_pressure] (cavitation floor, ideal relief).

The bounds are located by zero crossings and the state clamped onto them (chambers.py);
the engine records the state at the located crossing, at most its location tolerance
(1e-12 s, times |ṗ| ≲ 1e10 Pa/s: 0.01 Pa) past the bound — hence the 1 Pa margin below.
"""

import math

import numpy as np
import pytest
from hyd_parts import A1, BETA, STROKE, hat_cylinder, hat_valve, mass, wire_actuator

import blocks
from blocks.hydraulics import RotaryActuator
from blocksim import Diagram, simulate

MARGIN = 1.0       # Pa, see the module docstring
PMAX = 25e6


def _blocked(actuator, q1, position, ports):
    d = Diagram("blocked")
    d.add("act", actuator)
    d.add("q1", blocks.Constant(q1))
    d.add("zero", blocks.Constant(0.0))
    d.add("pos", blocks.Constant(position))
    d.connect("q1", "act.Q1")
    d.connect("zero", "act.Q2", f"act.{ports[1]}")
    d.connect("pos", f"act.{ports[0]}")
    return simulate(d, t_final=0.02, solver="radau", rtol=1e-9, atol=1e-6,
                    output_times=np.linspace(0, 0.02, 81))


def test_a_blocked_chamber_fed_on_stops_at_the_relief_setting():
    # ideal relief: p(t) = min(p0 + β·Q·t/V, p_max)
    act = RotaryActuator(displacement=2.5e-4, p1_0=10e6, p2_0=10e6, max_pressure=PMAX)
    r = _blocked(act, 5e-4, 0.0, ("theta", "omega"))
    v1 = 5e-5 + 2.5e-4 * math.pi / 2          # reaches PMAX at t = 13 ms
    assert r["act.p1"] == pytest.approx(np.minimum(10e6 + BETA * 5e-4 * r.t / v1, PMAX), rel=1e-9)
    assert r.stats["events"] == 1


def test_a_blocked_chamber_drained_on_stops_at_the_cavitation_floor():
    # cavitation floor: p(t) = max(p0 − β·Q·t/V, 0)
    x = 0.1
    r = _blocked(hat_cylinder(p1_0=2e6, p2_0=2e6), -1e-4, x, ("x", "v"))
    v1 = 1e-4 + A1 * x                        # reaches 0 at t = 8.3 ms
    assert r["act.p1"] == pytest.approx(np.maximum(2e6 - BETA * 1e-4 * r.t / v1, 0.0),
                                        rel=1e-9, abs=MARGIN)
    assert r.stats["events"] == 1


def _bang_bang(solver, **cyl):
    # ±15 mA square wave at 2 Hz (switching located by a zero crossing) driving a 2000 kg
    # mass on a 2e6 N/m spring: the valve slams shut on a moving load, so the braking
    # chamber overshoots Ps and the other one is drained
    d = Diagram("bang_bang")
    d.add("i", blocks.SFunction(output=lambda t, u, x, dd: 0.015 if math.sin(4 * math.pi * t) >= 0
                                else -0.015,
                                zero_crossings=lambda t, u, x, dd: (math.sin(4 * math.pi * t),),
                                n_zero_crossings=1, inports=0, outports=["out"]))
    d.add("valve", hat_valve())
    d.add("cyl", hat_cylinder(p1_0=8.58e6, p2_0=12.32e6, **cyl))
    d.add("load", mass(2000.0, x0=0.16, stiffness=2e6, x_rest=0.16))
    wire_actuator(d)
    d.connect("i", "valve.i")
    return simulate(d, t_final=1.0, solver=solver, rtol=1e-6, atol=1e-6)


@pytest.mark.parametrize("solver", ["radau", "bdf"])
def test_pressures_stay_physical_under_bang_bang_against_a_hard_load(solver):
    r = _bang_bang(solver, max_pressure=PMAX)
    p = np.concatenate([r["cyl.p1"], r["cyl.p2"]])
    assert np.all(p >= -MARGIN) and np.all(p <= PMAX + MARGIN)
    # both bounds were reached, so the test exercised them
    assert p.min() <= MARGIN and p.max() >= PMAX - MARGIN
    x = r["load.x"]
    assert np.all((x > 0) & (x < STROKE))


def test_without_the_bounds_the_same_run_goes_unphysical():
    # the same run with the bounds moved out of the way: pressures below vacuum and
    # above the relief setting, which the bounded model prevents
    r = _bang_bang("radau", min_pressure=-1e9, max_pressure=1e9)
    p = np.concatenate([r["cyl.p1"], r["cyl.p2"]])
    assert p.min() < 0.0 and p.max() > PMAX
