# PI speed control of a DC motor; the motor comes from another file (dc_motor.yaml),
# with some of its parameters passed in. Try: blocksim run motor_pi.yaml --set motor.J=0.02
name: motor_pi
description: PI speed loop around an included DC-motor subsystem
parameters:
  Kp: 100.0          # proportional gain, V s/rad
  Ki: 200.0          # integral gain, V/rad
  w_ref: 1.0         # speed set-point, rad/s
  J_rotor: 0.01      # rotor inertia, kg m^2
blocks:
  ref:   {type: Step, step_time: 0.5, final: w_ref}
  err:   {type: Sum, signs: "+-"}
  p:     {type: Gain, gain: Kp}
  i_err: {type: Integrator}
  i:     {type: Gain, gain: Ki}
  u:     {type: Sum, signs: "++"}
  motor:
    include: dc_motor.yaml                 # resolved from this file's folder
    parameters: {J: J_rotor, b: 0.1}       # overrides of the file's defaults
connections:
  - ref -> err.in1
  - motor.omega -> err.in2
  - err -> p
  - err -> i_err -> i
  - p -> u.in1
  - i -> u.in2
  - u -> motor.V
simulation: {t_final: 3.0, solver: rk45, rtol: 1.0e-8, atol: 1.0e-10}
log: [ref.out, motor.omega, motor.current, u.out]
