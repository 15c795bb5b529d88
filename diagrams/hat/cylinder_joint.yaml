# A cylinder-driven revolute joint (HAT joints 2 and 3, Figure 21.15 of the chapter):
# a four-way servo valve feeds an asymmetric cylinder that turns the joint through a
# "theta to L" linkage. The defaults are the HAT_MODEL.md design point for joint 2;
# hydraulics.yaml passes each joint's own values. Equations: docs/hydraulics.md.
name: cylinder_joint
description: servo valve, asymmetric cylinder and theta-to-L linkage
parameters:
  supply_pressure: 20.7e6        # Ps, Pa (3000 psi)
  return_pressure: 0.2e6         # Pr, Pa
  rated_flow: 38 / 60000         # valve flow at the rated drop, fully open, m^3/s (38 L/min)
  rated_pressure_drop: 7.0e6     # valve drop at rated flow, both edges, Pa (70 bar)
  rated_current: 0.015           # coil current opening the valve fully, A
  spool_time_constant: 0.003     # first-order spool lag, s
  valve_leakage: 1.0e-13         # null leakage of each metering edge, m^3/(s Pa)
  transition_pressure: 2.0e4     # laminar-turbulent transition of the orifice law, Pa
  bore: 0.0635                   # piston diameter, m
  rod: 0.035                     # rod diameter, m
  stroke: 0.32                   # m
  retracted_length: 0.455        # pin-to-pin length fully retracted, m
  dead_volume: 1.0e-4            # each chamber at the end of its stroke, hoses included, m^3
  bulk_modulus: 1.0e9            # effective, oil and hoses, Pa
  cross_port_leakage: 1.2e-11    # laminar bleed across the piston, m^3/(s Pa)
  viscous_friction: 2000.0       # N s/m
  coulomb_friction: 300.0        # N
  pin_radius_a: 0.20             # linkage pin distance from the joint axis, m
  pin_radius_b: 0.60             # the other pin's distance, m
  phi_offset: 0.49497            # angle between the pin radii at theta = 0, rad (28.36 deg)
  theta_min: 0.50                # lowest joint angle the linkage must reach, rad
  theta_max: 1.65                # highest, rad
  pressure_guess: 10.35e6        # initial chamber pressures, Pa (a guess: the run solves the rest state)
inputs:
  current: [valve.i]             # coil current, A
  theta: [linkage.theta]         # joint angle, rad
  theta_dot: [linkage.theta_dot] # joint rate, rad/s
outputs:
  torque: linkage.torque         # joint torque, N m
  p1: cylinder.p1                # cap-side pressure, Pa
  p2: cylinder.p2                # rod-side pressure, Pa
  spool: valve.spool             # normalised spool position
  extension: linkage.x           # piston position from fully retracted, m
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
  cylinder:
    type: HydraulicCylinder
    cap_area: pi / 4 * bore**2
    rod_side_area: pi / 4 * (bore**2 - rod**2)
    stroke: stroke
    dead_volume_cap: dead_volume
    dead_volume_rod: dead_volume
    bulk_modulus: bulk_modulus
    leakage: cross_port_leakage
    viscous_friction: viscous_friction
    coulomb_friction: coulomb_friction
    p1_0: pressure_guess
    p2_0: pressure_guess
  linkage:
    type: CylinderLinkage
    pin_radius_a: pin_radius_a
    pin_radius_b: pin_radius_b
    phi_offset: phi_offset
    retracted_length: retracted_length
    stroke: stroke
    theta_min: theta_min
    theta_max: theta_max
connections:
  - valve.Q1 -> cylinder.Q1
  - valve.Q2 -> cylinder.Q2
  - cylinder.p1 -> valve.p1
  - cylinder.p2 -> valve.p2
  - linkage.x -> cylinder.x
  - linkage.v -> cylinder.v
  - cylinder.force -> linkage.force
