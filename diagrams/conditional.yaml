# Conditional subsystems, one of each kind (docs/diagram-format.md, "Conditional
# subsystems"): an enabled integrator, a triggered sample-and-hold with an edge counter,
# a resettable integrator, and |u| from an If, two action subsystems and a Merge.
name: conditional
description: enabled, triggered, resettable and If/action subsystems on one sine
parameters:
  w: 1.0               # angular frequency of the input, rad/s
  period: 2.0          # period of the control pulses, s
blocks:
  u: {type: Sine, frequency: w}
  pulse: {type: PulseGenerator, period: period, pulse_width: 50}
  one: {type: Constant, value: 1.0}
  hold:                                   # integrates 1 while the pulse is high
    type: Subsystem
    enable: true
    states_when_enabling: held
    outputs_when_disabled: {y: held}
    initial_outputs: {y: 0.0}
    blocks:
      int: {type: Integrator}
    inputs: {u: [int.in]}
    outputs: {y: int}
  sample:                                 # u at each rising edge, and the edges counted
    type: Subsystem
    trigger: rising
    blocks:
      g: {type: Gain, gain: 1.0}
      plus: {type: Sum, signs: "++"}
      count: {type: UnitDelay}            # the count at the previous edge
    connections:
      - plus -> count -> plus.in2
    inputs: {u: [g.in], one: [plus.in1]}
    outputs: {y: g, n: plus}
  acc:                                    # integrates 1, reset to 0 at each rising edge
    type: Subsystem
    reset: rising
    blocks:
      int: {type: Integrator}
    inputs: {u: [int.in]}
    outputs: {y: int}
  sign: {type: If, conditions: ["u1 >= 0"]}
  pos:
    type: Subsystem
    action: true
    blocks:
      g: {type: Gain, gain: 1.0}
    inputs: {u: [g.in]}
    outputs: {y: g}
  neg:
    type: Subsystem
    action: true
    blocks:
      g: {type: Gain, gain: -1.0}
    inputs: {u: [g.in]}
    outputs: {y: g}
  abs: {type: Merge, inputs: 2}
connections:
  - one -> hold.u, sample.one, acc.u
  - pulse -> hold.enable, sample.trigger, acc.reset
  - u -> sample.u, sign.in1, pos.u, neg.u
  - sign.if1 -> pos.action
  - sign.else -> neg.action
  - pos.y -> abs.in1
  - neg.y -> abs.in2
simulation: {t_final: 10, solver: rk45}
log: [u.out, pulse.out, hold.y, sample.y, sample.n, acc.y, abs.out]
