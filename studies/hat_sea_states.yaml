# The flagship over the sea: 5 headings x 50 seeds of sea state 5, the hand's sine waves on.
# How far does the tip move (published, Figure 21.19: 14/9/40 mm in X/Y/Z) and how much
# does the operator's force vary, and how much of it is the sea's particular seed?
# Run: blocksim sweep studies/hat_sea_states.yaml --out out/hat_sea_states   (make study)
description: HAT tip spans and operator force over the wave heading and seed, hand moving
diagram: ../diagrams/hat.yaml
grid:
  heading: {values: "0:3.141592653589793:5", unit: rad}   # wave direction from the bow: 0, pi/4, pi/2, 3pi/4, pi rad (pi: head seas)
  seed: "1:50:50"                             # the sea's random phases: seeds 1..50
metrics:
  x_span: {expression: "ptp(arm.tip[:, 0])", unit: m}
  y_span: {expression: "ptp(arm.tip[:, 1])", unit: m}
  z_span: {expression: "ptp(arm.tip[:, 2])", unit: m}
  force_range: {expression: "ptp(human.force[:, 2])", unit: N}    # the operator's vertical force
simulation: {t_final: 120}
