# The mass-spring-damper with its force as an exported input (for export-fmu).
name: msd_export
parameters:
  m: 2.0     # mass, kg
  k: 40.0    # stiffness, N/m
  c: 0.8     # damping, N s/m
blocks:
  sum: {type: Sum, signs: "+--"}
  acc: {type: Gain, gain: 1 / m}
  v:   {type: Integrator, x0: 0.0}
  x:   {type: Integrator, x0: 1.0}
  c:   {type: Gain, gain: c}
  k:   {type: Gain, gain: k}
connections:
  - c -> sum.in2
  - k -> sum.in3
  - sum -> acc -> v -> x
  - v -> c
  - x -> k
inputs: {F: [sum.in1]}
outputs: {y: x, a: acc}
simulation: {t_final: 2.0, solver: rk4, dt: 1.0e-3}
