# The HAT force-amplification manipulator (Robotics and Automation Handbook, ch. 21,
# section 21.4.2, Figures 21.14-21.20): a 3-joint hydraulic arm on the deck of a
# destroyer at 20 knots in sea state 5, used by a human as a 100:1 strength amplifier.
# The human pushes the tool handle; an admittance ("accommodation") law turns the
# human's force and the payload's load into a tip velocity, resolved-rate kinematics
# into desired joint angles, PID joint controllers into valve currents, and the
# hydraulics into joint torques on Lagrange dynamics of the arm on the moving deck.
# Numbers: ../shared/reference/HAT_MODEL.md (unpublished ones are proposals there);
# results against the chapter's: docs/validation/hat.md.
name: hat
description: HAT strength amplifier (100:1) on a destroyer at 20 kn in sea state 5
parameters:
  # --- switches (blocksim run hat.yaml --set sea_state_on=0 --set hand_motion_on=0)
  seed: 1                       # seed of the sea's random wave phases
  heading: 3 * pi / 4           # wave direction from the bow, rad: pi head seas, 3pi/4 45 deg off the bow
  sea_state_on: 1               # 1: sea state 5 moves the ship; 0: calm water
  hand_motion_on: 1             # 1: the hand's three sine waves; 0: the hand holds still
  # --- gravity and payload
  g: 9.81                       # m/s^2
  payload_mass: 226.7           # kg (2224 N)
  # --- arm (standard DH; base yaw, shoulder pitch, elbow pitch; links as slender rods)
  d1: 0.6                       # m
  a1: 0.2                       # m
  a2: 1.2                       # m
  a3: 1.2                       # m
  m1: 80.0                      # kg
  m2: 60.0                      # kg
  m3: 40.0                      # kg
  mount: [5.0, 0.0, 3.0]        # arm base from the ship's centre of motion (fwd, port, up), m
  # --- regulation point, human and accommodation
  tip_home: [1.88, 0.0, 1.20]   # the point the human holds the tip at, arm base frame, m
  tip_offset: [0.0, 0.0, 0.0]   # start the tip this far from it, m (the hand stays)
  q_guess: [0.0, 1.0, -1.5]     # picks the elbow-up inverse-kinematics branch, rad
  # the home pose in closed form (elbow up), for the linkages: their pin radii are at
  # 90 deg there (phi_offset = pi/2 - q), exactly, not rounded
  home_reach: sqrt(tip_home[0]**2 + tip_home[1]**2) - a1   # m, in the arm's plane
  home_height: tip_home[2] - d1                            # m
  q3_home: -acos((home_reach**2 + home_height**2 - a2**2 - a3**2) / (2 * a2 * a3))  # rad
  q2_home: atan2(home_height, home_reach) - atan2(a3 * sin(q3_home), a2 + a3 * cos(q3_home))
  amplification: 100.0          # force amplification alpha
  admittance: 3.0e-5            # accommodation gain K_a, m/(N s)
  human_stiffness: 500.0        # K_h, N/m
  human_damping: 15.0           # B_h, N s/m
  hand_point: tip_home + [0, 0, payload_mass * g / (amplification * human_stiffness)]  # m
  hand_amplitude: [0.006, 0.004, 0.018]  # the three hand sine waves X, Y, Z, m
  hand_frequency: [0.21, 0.33, 0.13]     # rad/s
  # --- sea
  sea_state_code: 5             # 2.5-4 m significant height, 9.7 s modal period
  ship_speed: 20 * 1852 / 3600  # 20 knots, m/s
  sea_ramp_time: 10.0           # the sea fades in over this time, s
  # --- joint controllers Gc1..Gc3: i = Kp e + Ki int(e) + Kd de/dt, saturated
  Kp: [0.40, 0.25, 0.25]        # A/rad
  Ki: [1.20, 0.75, 0.75]        # A/(rad s)
  Kd: [0.020, 0.005, 0.005]     # A s/rad
  derivative_filter: 200.0      # N of the filtered derivative, 1/s
  max_current: 0.015            # valve rated current, A
  # --- hydraulic supply (the rest of the hydraulics: hat/hydraulics.yaml)
  supply_pressure: 20.7e6       # Pa
  return_pressure: 0.2e6        # Pa
  # --- system identification input (added to the desired joint angles)
  id_time: 1.0e9                # time of the identification step, s (never, by default)
  id_amplitude: [0.0, 0.0, 0.0] # its size per joint, rad
objects:
  hat_arm:
    type: SerialArm
    gravity: [0, 0, -g]
    mount: {translation: mount}
    payload: payload_mass
    method: symbolic
    links:
      - {d: d1, a: a1, alpha: pi / 2, mass: m1, model: rod}
      - {d: 0, a: a2, alpha: 0, mass: m2, model: rod}
      - {d: 0, a: a3, alpha: 0, mass: m3, model: rod}
blocks:
  sea:
    type: SeaState
    sea_state: sea_state_code
    speed: ship_speed
    heading: heading
    seed: seed
    ramp_time: sea_ramp_time
  sea_switch: {type: Gain, gain: sea_state_on}
  hand:
    include: hat/hand.yaml
    parameters:
      point: hand_point
      amplitude: hand_amplitude
      frequency: hand_frequency
      motion_on: hand_motion_on
  human:
    type: HumanOperator
    stiffness: human_stiffness
    damping: human_damping
    hand_velocity_input: true
  accommodation:
    type: Accommodation
    amplification: amplification
    admittance: admittance
  planner:                      # desired tip velocity -> desired joint angles
    type: ResolvedRate
    arm: hat_arm
    tip0: tip_home + tip_offset
    q_guess: q_guess
  id_command: {type: Step, step_time: id_time, initial: [0, 0, 0], final: id_amplitude}
  q_desired: {type: Sum, signs: "++"}
  joint_error: {type: Sum, signs: "+-"}
  errors: {type: Demux, split: 3}
  Gc1: {type: PID, Kp: "Kp[0]", Ki: "Ki[0]", Kd: "Kd[0]", N: derivative_filter, upper: max_current, lower: -max_current}
  Gc2: {type: PID, Kp: "Kp[1]", Ki: "Ki[1]", Kd: "Kd[1]", N: derivative_filter, upper: max_current, lower: -max_current}
  Gc3: {type: PID, Kp: "Kp[2]", Ki: "Ki[2]", Kd: "Kd[2]", N: derivative_filter, upper: max_current, lower: -max_current}
  currents: {type: Mux, inputs: 3}
  hydraulics:
    include: hat/hydraulics.yaml
    parameters: {supply_pressure: supply_pressure, return_pressure: return_pressure,
                 phi_offset_2: pi / 2 - q2_home, phi_offset_3: pi / 2 - q3_home}
  arm:                          # the chapter's S-function: Lagrange dynamics on the moving deck
    type: ManipulatorDynamics
    arm: hat_arm
    tip0: tip_home + tip_offset
    q_guess: q_guess
connections:
  - sea -> sea_switch -> arm.sea
  - hand.position -> human.hand
  - hand.velocity -> human.hand_velocity
  - arm.tip -> human.tip
  - arm.tip_velocity -> human.tip_velocity
  - human.force -> accommodation.human_force, arm.f_ext
  - arm.load_force -> accommodation.load_force
  - accommodation -> planner
  - planner.q -> q_desired.in1
  - id_command -> q_desired.in2
  - q_desired -> joint_error.in1
  - arm.q -> joint_error.in2, hydraulics.theta
  - arm.qd -> hydraulics.theta_dot
  - joint_error -> errors
  - errors.out1 -> Gc1 -> currents.in1
  - errors.out2 -> Gc2 -> currents.in2
  - errors.out3 -> Gc3 -> currents.in3
  - currents -> hydraulics.current
  - hydraulics.torque -> arm.tau
simulation:
  t_final: 120.0
  solver: radau                 # stiff (oil compliance, spool lag): see benchmarks/hat.py
  rtol: 1.0e-6
  atol: 1.0e-6
  output_step: 0.05             # record every 50 ms from the dense output: smooth traces, true extremes
  steady_state:                 # start at rest: hold the arm and the planner where they
    hold: [arm, planner]        # are, solve every other state for zero derivatives
    moving: [planner]           # (the planner may move from the start: a displaced tip)
    bounds:                     # pressures between return and supply: the physical rest state
      hydraulics/j1/actuator: [return_pressure, supply_pressure]
      hydraulics/j2/cylinder: [return_pressure, supply_pressure]
      hydraulics/j3/cylinder: [return_pressure, supply_pressure]
log: [human.force, arm.tip, arm.q, arm.qd, planner.q, currents.out, arm.load_force,
      hydraulics/j1.p1, hydraulics/j1.p2, hydraulics/j2.p1, hydraulics/j2.p2,
      hydraulics/j3.p1, hydraulics/j3.p2, sea_switch.out]
plots:                          # blocksim plot RESULTS --preset hat_force (or hat_tip)
  hat_force:                    # Figures 21.16-21.17: the force the human applies
    title: force the human applies to the handle (chapter Figs. 21.16-21.17)
    panels:
      - {signals: ["human.force[0]"], title: X-direction human force, ylabel: F_x, unit: N}
      - {signals: ["human.force[1]"], title: Y-direction human force, ylabel: F_y, unit: N}
      - {signals: ["human.force[2]"], title: Z-direction human force, ylabel: F_z, unit: N}
  hat_tip:                      # Figures 21.18-21.20: the tip in the arm's base frame
    title: tip position in the arm's base frame (chapter Figs. 21.18-21.20)
    panels:
      - {signals: ["arm.tip[0]"], title: X-direction tip position, ylabel: x, unit: m}
      - {signals: ["arm.tip[1]"], title: Y-direction tip position, ylabel: y, unit: m}
      - {signals: ["arm.tip[2]"], title: Z-direction tip position, ylabel: z, unit: m}
