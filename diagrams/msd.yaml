# A driven mass-spring-damper: m x'' + c x' + k x = u(t), u = sin(t).
name: mass_spring_damper
description: driven mass-spring-damper
parameters:            # numbers or expressions of earlier parameters
  m: 1.0               # mass, kg
  c: 0.5               # damping, N s/m
  k: 4.0               # stiffness, N/m
  wn: sqrt(k / m)      # natural frequency, rad/s
blocks:
  u:   {type: Sine, amplitude: 1.0, frequency: 1.0}
  sum: {type: Sum, signs: "+--"}
  acc: {type: Gain, gain: 1 / m}
  v:   {type: Integrator, x0: 0.0}
  x:   {type: Integrator, x0: 0.0}
  c:   {type: Gain, gain: c}
  k:   {type: Gain, gain: k}
connections:
  - u -> sum.in1
  - c -> sum.in2
  - k -> sum.in3
  - sum -> acc -> v -> x       # chains allowed
  - v -> c
  - x -> k
simulation: {t_final: 100, solver: rk45, rtol: 1.0e-6}
log: [x.out, v.out]
