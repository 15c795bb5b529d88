# A rotary hydraulic joint (HAT joint 1, the base yaw): a four-way servo valve feeds a
# vane actuator on the joint shaft. HAT_MODEL.md design point. Equations: docs/hydraulics.md.
name: rotary_joint
description: servo valve and rotary vane actuator
parameters:
  supply_pressure: 20.7e6        # Ps, Pa
  return_pressure: 0.2e6         # Pr, Pa
  rated_flow: 10 / 60000         # valve flow at the rated drop, fully open, m^3/s (10 L/min)
  rated_pressure_drop: 7.0e6     # Pa (70 bar)
  rated_current: 0.015           # A
  spool_time_constant: 0.003     # s
  valve_leakage: 1.0e-13         # null leakage of each metering edge, m^3/(s Pa)
  transition_pressure: 2.0e4     # Pa
  displacement: 2.5e-4           # vane displacement, m^3/rad
  angle_range: 100 * pi / 180    # the vane turns +- this far, rad
  dead_volume: 5.0e-5            # each chamber at the end of its travel, m^3
  bulk_modulus: 1.0e9            # Pa
  cross_port_leakage: 6.0e-12    # laminar bleed across the vane, m^3/(s Pa)
  viscous_friction: 200.0        # N m s/rad
  coulomb_friction: 30.0         # N m
  pressure_guess: 10.35e6        # initial chamber pressures, Pa (a guess: the run solves the rest state)
inputs:
  current: [valve.i]             # coil current, A
  theta: [actuator.theta]        # joint angle, rad
  theta_dot: [actuator.omega]    # joint rate, rad/s
outputs:
  torque: actuator.torque        # N m
  p1: actuator.p1                # Pa
  p2: actuator.p2                # Pa
  spool: valve.spool
blocks:
  valve:
    type: ServoValve
    rated_flow: rated_flow
    rated_pressure_drop: rated_pressure_drop
    rated_current: rated_current
    supply_pressure: supply_pressure
    return_pressure: return_pressure
    time_constant: spool_time_constant
    leakage: valve_leakage
    transition_pressure: transition_pressure
  actuator:
    type: RotaryActuator
    displacement: displacement
    kind: vane
    angle_min: -angle_range
    angle_max: angle_range
    dead_volume_1: dead_volume
    dead_volume_2: dead_volume
    bulk_modulus: bulk_modulus
    leakage: cross_port_leakage
    viscous_friction: viscous_friction
    coulomb_friction: coulomb_friction
    p1_0: pressure_guess
    p2_0: pressure_guess
connections:
  - valve.Q1 -> actuator.Q1
  - valve.Q2 -> actuator.Q2
  - actuator.p1 -> valve.p1
  - actuator.p2 -> valve.p2
