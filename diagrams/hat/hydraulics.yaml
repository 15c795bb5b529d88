# The HAT arm's hydraulics (the "Hydraulics" block of Figure 21.15): joint 1 a rotary
# vane actuator, joints 2 and 3 cylinders through "theta to L" linkages, each behind
# its own servo valve. Joint-specific numbers: HAT_MODEL.md's feasible design point.
name: hydraulics
description: three hydraulic joints, valve currents and joint motion in, joint torques out
parameters:
  supply_pressure: 20.7e6        # Ps, Pa
  return_pressure: 0.2e6         # Pr, Pa
  bulk_modulus: 1.0e9            # effective, Pa
  phi_offset_2: 28.36 * pi / 180   # joint 2 linkage: pin radii at 90 deg in the home pose, rad
  phi_offset_3: 173.97 * pi / 180  # joint 3 linkage, rad (hat.yaml passes both unrounded)
inputs:
  current: [currents.in]         # valve coil currents, A (3)
  theta: [angles.in]             # joint angles, rad (3)
  theta_dot: [rates.in]          # joint rates, rad/s (3)
outputs:
  torque: torques.out            # joint torques, N m (3)
blocks:
  currents: {type: Demux, split: 3}
  angles:   {type: Demux, split: 3}
  rates:    {type: Demux, split: 3}
  j1:
    include: rotary_joint.yaml
    parameters:
      supply_pressure: supply_pressure
      return_pressure: return_pressure
      bulk_modulus: bulk_modulus
      rated_flow: 10 / 60000     # m^3/s (10 L/min at 70 bar)
      cross_port_leakage: 6.0e-12
  j2:
    include: cylinder_joint.yaml
    parameters:
      supply_pressure: supply_pressure
      return_pressure: return_pressure
      bulk_modulus: bulk_modulus
      rated_flow: 38 / 60000     # m^3/s (38 L/min at 70 bar)
      cross_port_leakage: 1.2e-11
      phi_offset: phi_offset_2
      theta_min: 0.50            # rad (29 deg)
      theta_max: 1.65            # rad (95 deg)
  j3:
    include: cylinder_joint.yaml
    parameters:
      supply_pressure: supply_pressure
      return_pressure: return_pressure
      bulk_modulus: bulk_modulus
      rated_flow: 38 / 60000     # m^3/s
      cross_port_leakage: 1.8e-11
      phi_offset: phi_offset_3
      theta_min: -2.05           # rad (-117 deg)
      theta_max: -0.90           # rad (-52 deg)
  torques: {type: Mux, inputs: 3}
connections:
  - currents.out1 -> j1.current
  - currents.out2 -> j2.current
  - currents.out3 -> j3.current
  - angles.out1 -> j1.theta
  - angles.out2 -> j2.theta
  - angles.out3 -> j3.theta
  - rates.out1 -> j1.theta_dot
  - rates.out2 -> j2.theta_dot
  - rates.out3 -> j3.theta_dot
  - j1.torque -> torques.in1
  - j2.torque -> torques.in2
  - j3.torque -> torques.in3
