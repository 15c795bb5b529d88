# A relay thermostat: T' = loss·T + heater·r, with r the Relay's output of T (heating
# at 5 until T reaches 25 °C, off until T falls to 23 °C). Units: T in °C, t in s,
# loss in 1/s, heater in °C/s per unit of relay output. Each switch is a zero crossing
# and a mode change; from T = 0 it first reaches 25 at ln(a / (a − 25)) / 0.45 s with
# a = 2.5·5 / 0.45, then cools to 23 in ln(25/23) / 0.45 s and heats back in
# ln((a − 23) / (a − 25)) / 0.45 s (tests/blocksim/engine_helpers.py's thermostat, the
# same model through the Python API). Studies of it: benchmarks/sweep.py's Monte Carlo,
# tests/blocksim/test_study_batches.py.
name: thermostat
description: a relay thermostat
blocks:
  T:      {type: Integrator, x0: 0.0}
  loss:   {type: Gain, gain: -0.45}
  relay:  {type: Relay, on_point: 25.0, off_point: 23.0, on_value: 0.0, off_value: 5.0}
  heater: {type: Gain, gain: 2.5}
  sum:    {type: Sum, signs: "++"}
connections:
  - T -> loss
  - T -> relay -> heater
  - loss -> sum.in1
  - heater -> sum.in2
  - sum -> T
log: [T.out]
