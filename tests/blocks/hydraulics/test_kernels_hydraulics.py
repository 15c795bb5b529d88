"""The hydraulics blocks' kernels (block contract point 11) compile under numba and give
the values of the same functions in Python (the normal mode, which the other hydraulics
tests validate against Merritt's equations and conservation laws): every branch — the
spool below, inside and beyond its travel, each chamber mode, Coulomb friction on and
off, vane and motor volumes. Each kernel is compiled once, for one type signature."""

import numpy as np
import pytest
from hyd_parts import hat_cylinder, hat_valve
from kernel_check import assert_compiled_equals_python

from blocks.hydraulics import CylinderLinkage, PressureSource, RotaryActuator
from blocks.hydraulics.chambers import FLOOR, FREE, RELIEF

# chamber modes (cap side, rod side) covering FREE, FLOOR and RELIEF in both chambers
MODES = [np.array(m) for m in ((FREE, FREE), (FLOOR, RELIEF), (RELIEF, FLOOR))]
# chamber states: pressures within the bounds, and a floor state below the floor (a cavity)
STATES = [np.array([12e6, 8e6]), np.array([-3e5, 25e6])]


@pytest.mark.parametrize("spool", [-1.3, -0.4, 0.0, 0.7, 1.2])
def test_first_order_valve(spool):
    for valve in (hat_valve(), hat_valve(leakage=1e-12, underlap=0.02)):
        u = (0.02 * spool, 15e6, 3e6)          # coil current (A) and the port pressures
        assert_compiled_equals_python(valve, "outputs", 0.0, u, spool, None)
        assert_compiled_equals_python(valve, "spool", 0.0, u, spool, None)
        assert_compiled_equals_python(valve, "derivatives", 0.0, u, spool, None)


@pytest.mark.parametrize("spool", [-1.2, 0.3, 1.1])
def test_second_order_valve_with_pressure_inputs(spool):
    valve = hat_valve(spool_dynamics="second_order", pressure_inputs=True, leakage=1e-12)
    x = np.array([spool, -2.0])
    u = (0.03 * spool, 4e6, 16e6, 20.7e6, 0.2e6)
    for callback in ("outputs", "spool", "derivatives", "zero_crossings"):
        assert_compiled_equals_python(valve, callback, 0.0, u, x, None)


def test_second_order_valve_with_fixed_pressures():
    valve = hat_valve(spool_dynamics="second_order")
    assert_compiled_equals_python(valve, "outputs", 0.0, (0.0, 15e6, 3e6),
                                  np.array([-0.5, 1.0]), None)


@pytest.mark.parametrize("position", [-0.01, 0.1, 0.4])      # below, inside, beyond the stroke
def test_cylinder_in_every_mode(position):
    for cyl in (hat_cylinder(), hat_cylinder(coulomb_friction=300.0, viscous_friction=2e3,
                                             leakage=1e-13, min_pressure=-1e5)):
        u = (1e-4, -2e-4, position, 0.05)
        for d in MODES:
            for x in STATES:
                for callback in ("outputs", "p1", "p2", "cavity", "derivatives",
                                 "zero_crossings"):
                    assert_compiled_equals_python(cyl, callback, 0.0, u, x, d)


@pytest.mark.parametrize("kind", ["vane", "motor"])
def test_rotary_actuator_in_every_mode(kind):
    act = RotaryActuator(displacement=2.5e-4, kind=kind, coulomb_friction=20.0,
                         viscous_friction=5.0, leakage=1e-13)
    for theta in (-2.0, 0.3, 2.0):                  # below, inside, beyond the vane's range
        u = (1e-4, -2e-4, theta, -0.4)
        for d in MODES:
            for x in STATES:
                for callback in ("outputs", "p1", "p2", "cavity", "derivatives",
                                 "zero_crossings"):
                    assert_compiled_equals_python(act, callback, 0.0, u, x, d)


def test_linkage_and_source():
    link = CylinderLinkage(**CylinderLinkage.example)
    for theta in (0.5, 1.0, 1.65):
        u = (theta, 0.7, 2e4)
        assert_compiled_equals_python(link, "outputs", 0.0, u, None, None)
        assert_compiled_equals_python(link, "torque", 0.0, u, None, None)
    assert assert_compiled_equals_python(PressureSource(pressure=3e6), "outputs", 0.0, (),
                                         None, None) == 3e6
