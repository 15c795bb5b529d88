# The sea's share: hat_sea_states.yaml with the hand held still (5 headings x 50 seeds of
# sea state 5), so only the ship's motion moves the tip and the operator's force.
# Run: blocksim sweep studies/hat_sea_states_hand_still.yaml --out out/hat_sea_states_hand_still   (make study)
description: HAT tip spans and operator force over the wave heading and seed, hand still
diagram: ../diagrams/hat.yaml
grid:
  heading: {values: "0:3.141592653589793:5", unit: rad}   # wave direction from the bow: 0, pi/4, pi/2, 3pi/4, pi rad (pi: head seas)
  seed: "1:50:50"                             # the sea's random phases: seeds 1..50
  hand_motion_on: [0]                         # the hand holds still
metrics:
  x_span: {expression: "ptp(arm.tip[:, 0])", unit: m}
  y_span: {expression: "ptp(arm.tip[:, 1])", unit: m}
  z_span: {expression: "ptp(arm.tip[:, 2])", unit: m}
  force_range: {expression: "ptp(human.force[:, 2])", unit: N}    # the operator's vertical force
simulation: {t_final: 120}
