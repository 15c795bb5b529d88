# A permanent-magnet DC motor as a subsystem file (included by motor_pi.yaml):
#   L di/dt = V - R i - K w,    J dw/dt = K i - b w
# Parameters are defaults; the including file may pass others.
name: dc_motor
description: armature circuit and rotor of a DC motor
parameters:
  J: 0.01      # rotor inertia, kg m^2
  b: 0.1       # viscous friction, N m s/rad
  K: 0.01      # torque constant = back-emf constant, N m/A = V s/rad
  R: 1.0       # armature resistance, ohm
  L: 0.5       # armature inductance, H
inputs:
  V: [volts.in1]               # armature voltage, V
outputs:
  omega: speed                 # shaft speed, rad/s
  current: current             # armature current, A
blocks:
  volts:      {type: Sum, signs: "+--"}
  inv_L:      {type: Gain, gain: 1 / L}
  current:    {type: Integrator}
  resistance: {type: Gain, gain: R}
  back_emf:   {type: Gain, gain: K}
  torque:     {type: Gain, gain: K}
  net_torque: {type: Sum, signs: "+-"}
  inv_J:      {type: Gain, gain: 1 / J}
  speed:      {type: Integrator}
  friction:   {type: Gain, gain: b}
connections:
  - volts -> inv_L -> current -> resistance
  - resistance -> volts.in2
  - speed -> back_emf
  - back_emf -> volts.in3
  - current -> torque
  - torque -> net_torque.in1
  - speed -> friction
  - friction -> net_torque.in2
  - net_torque -> inv_J -> speed
