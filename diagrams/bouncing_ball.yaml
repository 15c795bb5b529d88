# Simulink's classic bouncing ball: a ball dropped from rest at height h0 falls under
# gravity and rebounds from the ground with a coefficient of restitution e.
# The velocity integrator is reset when the position falls through 0; its new value
# (input x0) is −e times its own state port, the velocity just before the impact (the
# state port has no feedthrough, so this is no algebraic loop). The position integrator
# is limited below at 0, so the ball never sinks into the ground. At the start the
# velocity is its x0 input, −e·0 = 0: the ball is dropped from rest.
# Impacts at t1 = sqrt(2 h0 / g), then every 2 e^k sqrt(2 g h0) / g (tests/diagrams/
# test_bouncing_ball.py). They would crowd towards t1 (1 + 2e/(1 − e)) (12.85 s for
# e = 0.8, 4.28 s for 0.5): infinitely many impacts in finite time (Zeno). So, as
# Simulink's sldemo_bounce does, an impact slower than rest_speed leaves the ball at
# rest: `bounce` passes the rebound only while the impact speed is at least rest_speed,
# else 0, and `airborne` lets gravity act only while the ball is above the ground.
name: bouncing_ball
description: a ball dropped from 10 m rebounding with restitution 0.8, at rest once slow
parameters:
  g: 9.81              # gravitational acceleration, m/s^2
  h0: 10.0             # height it is dropped from, m
  restitution: 0.8     # coefficient of restitution (rebound speed / impact speed), 1
  rest_speed: 0.1      # an impact slower than this leaves the ball at rest, m/s
blocks:
  gravity: {type: Constant, value: -g}
  ground: {type: Constant, value: 0.0}
  airborne: {type: Switch, criterion: "u2 > threshold", threshold: 0.0}
  velocity: {type: Integrator, reset: falling, external_x0: true, state_port: true}
  position: {type: Integrator, x0: h0, lower: 0.0}
  rebound: {type: Gain, gain: -restitution}
  # read only at an impact: decided at every evaluation, no crossings of their own
  impact_speed: {type: Abs, detect_crossings: false, zero_crossings: off}
  bounce: {type: Switch, threshold: rest_speed, detect_crossings: false, zero_crossings: off}
connections:
  - gravity -> airborne.in1
  - position.out -> airborne.in2
  - ground -> airborne.in3
  - airborne -> velocity.in
  - velocity.out -> position.in
  - position.out -> velocity.reset
  - velocity.state -> rebound -> bounce.in1
  - velocity.state -> impact_speed -> bounce.in2
  - ground -> bounce.in3
  - bounce -> velocity.x0
simulation: {t_final: 10.0, rtol: 1.0e-8, atol: 1.0e-10, max_step: 0.02}   # smooth traces
log: [position.out, velocity.out]
plots:
  bounce:
    title: bouncing ball (h0 = 10 m, e = 0.8)
    panels:
      - {signals: [position.out], title: height above the ground, ylabel: h, unit: m}
      - {signals: [velocity.out], title: velocity (upwards), ylabel: v, unit: m/s}
