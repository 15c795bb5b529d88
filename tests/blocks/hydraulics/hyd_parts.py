"""Shared parts for the hydraulics tests: HAT-sized parts and a test mass block.

Sizes are the HAT design point of shared/reference/HAT_MODEL.md: bore 63.5 mm, rod
35 mm, stroke 0.32 m, dead volume 1e-4 m³ a side, 38 L/min at 70 bar valve, Ps 20.7 MPa,
Pr 0.2 MPa, β 1 GPa.
"""

import math

import blocks
from blocks.hydraulics import HydraulicCylinder, ServoValve, cylinder_areas

LPM = 1e-3 / 60.0
A1, A2 = cylinder_areas(0.0635, 0.035)
STROKE = 0.32
PS, PR = 20.7e6, 0.2e6
BETA = 1e9
KV = 38 * LPM / math.sqrt(7e6 / 2)      # Q_N/√(Δp_N/2), HAT_MODEL.md


def hat_valve(**changes) -> ServoValve:
    params = dict(rated_flow=38 * LPM, rated_pressure_drop=7e6, rated_current=0.015,
                  supply_pressure=PS, return_pressure=PR, time_constant=3e-3,
                  transition_pressure=2e4)
    params.update(changes)
    return ServoValve(**params)


def hat_cylinder(**changes) -> HydraulicCylinder:
    params = dict(cap_area=A1, rod_side_area=A2, stroke=STROKE, dead_volume_cap=1e-4,
                  dead_volume_rod=1e-4, bulk_modulus=BETA)
    params.update(changes)
    return HydraulicCylinder(**params)


def mass(m, x0=0.0, v0=0.0, stiffness=0.0, x_rest=0.0):
    """A point mass m (kg) on an optional linear spring: m·a = f − k·(x − x_rest).
    Input 'f' (N); outputs 'x' (m), 'v' (m/s), both from the state."""
    def derivative(t, u, x, d):
        return (x[1], (u[0] - stiffness * (x[0] - x_rest)) / m)
    return blocks.SFunction(output=lambda t, u, x, d: (x[0], x[1]), derivative=derivative,
                            inports=["f"], outports=["x", "v"], feedthrough=False, x0=[x0, v0])


def wire_actuator(d, valve="valve", cyl="cyl", load="load"):
    """valve ⇄ cylinder ⇄ load wiring used by several tests."""
    d.connect(f"{valve}.Q1", f"{cyl}.Q1")
    d.connect(f"{valve}.Q2", f"{cyl}.Q2")
    d.connect(f"{cyl}.p1", f"{valve}.p1")
    d.connect(f"{cyl}.p2", f"{valve}.p2")
    d.connect(f"{load}.x", f"{cyl}.x")
    d.connect(f"{load}.v", f"{cyl}.v")
    d.connect(f"{cyl}.force", f"{load}.f")

