# A sampled proportional controller on a first-order plant:
#   plant  tau y' = K_plant u - y (continuous),
#   control u = Kp (r - y(t_n)) held over each sample period Ts (zero-order hold).
# At the sample times the loop follows y[n+1] = a y[n] + (1 - a) K_plant Kp (r - y[n]),
# a = exp(-Ts / tau): the exact discretisation, which the tests check.
name: sampled_p
description: zero-order-hold P controller on a first-order plant
parameters:
  tau: 1.0          # plant time constant, s
  K_plant: 2.0      # plant gain, 1
  Kp: 1.5           # controller gain, 1
  Ts: 0.25          # sample period, s
  r: 1.0            # set-point
blocks:
  ref:    {type: Constant, value: r}
  err:    {type: Sum, signs: "+-"}
  sample: {type: ZeroOrderHold, sample_time: Ts}
  kp:     {type: Gain, gain: Kp}
  plant_in:  {type: Sum, signs: "+-"}
  k_plant:   {type: Gain, gain: K_plant}
  inv_tau:   {type: Gain, gain: 1 / tau}
  y:         {type: Integrator, x0: 0.0}
connections:
  - ref -> err.in1
  - y -> err.in2
  - err -> sample -> kp -> k_plant
  - k_plant -> plant_in.in1
  - y -> plant_in.in2
  - plant_in -> inv_tau -> y
simulation: {t_final: 5.0, solver: rk45, rtol: 1.0e-9, atol: 1.0e-12}
log: [y.out, kp.out, err.out]
