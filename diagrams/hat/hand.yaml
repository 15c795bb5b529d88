# The human's hand (the "Human Hand Position" of Figure 21.14): a point fixed to the deck
# plus the chapter's three sine-wave inputs, one per axis, switched on and off together.
name: hand
description: hand position and velocity in the arm's base frame
parameters:
  point: [1.88, 0.0, 1.2445]     # rest position, m (base frame)
  amplitude: [0.006, 0.004, 0.018]   # sine amplitudes X, Y, Z, m
  frequency: [0.21, 0.33, 0.13]      # angular frequencies X, Y, Z, rad/s
  phase: [0.0, 0.0, 0.0]             # rad
  motion_on: 1                   # 1: the sines move the hand, 0: the hand holds still
outputs:
  position: position.out         # m (3)
  velocity: sine_rates.out       # m/s (3)
blocks:
  rest: {type: Constant, value: point}
  sine_waves:                    # the three Sine Wave blocks of Fig. 21.14, as one vector
    type: Sine
    amplitude: motion_on * amplitude
    frequency: frequency
    phase: phase
  sine_rates:                    # their exact time derivative
    type: Sine
    amplitude: motion_on * amplitude * frequency
    frequency: frequency
    phase: phase + pi / 2
  position: {type: Sum, signs: "++"}
connections:
  - rest -> position.in1
  - sine_waves -> position.in2
