# Two first-order lags in cascade: one inline subsystem, defined once and used twice
# (a YAML anchor `&lag` and a merge key `<<: *lag`; the copy overrides `parameters`).
name: two_lags
description: a unit step through two first-order lags, tau1 then tau2
parameters:
  tau1: 0.5            # time constant of the first lag, s
  tau2: 2.0            # time constant of the second lag, s
  t_step: 1.0          # time of the step, s
blocks:
  step: {type: Step, step_time: t_step, initial: 0.0, final: 1.0}
  lag1: &lag
    type: Subsystem
    description: first-order lag, y' = (u - y) / tau
    parameters: {tau: tau1}        # expressions over the enclosing parameters
    blocks:
      err:   {type: Sum, signs: "+-"}
      rate:  {type: Gain, gain: 1 / tau}
      state: {type: Integrator, x0: 0.0}
    connections:
      - err -> rate -> state
      - state -> err.in2
    inputs: {u: [err.in1]}
    outputs: {y: state}
  lag2:
    <<: *lag
    parameters: {tau: tau2}
  probe: {type: Scope, name: lag1_rate}
connections:
  - step -> lag1.u
  - lag1.y -> lag2.u
  - lag1/rate -> probe          # a path reads a signal inside a subsystem
simulation: {t_final: 12, solver: rk45, rtol: 1.0e-8, atol: 1.0e-10}
log: [step.out, lag1.y, lag2.y, lag2/state.out]
