# The chapter's 1-DOF check case (Handbook ch. 21, section 21.4.2, Fig. 21.12): a
# massless link of length L with a mass M and rotary inertia Iz at its tip, one revolute
# joint, on a platform moving in surge, heave and pitch. The chapter's X-Y plane is our
# x-z plane (surge forward, heave up) with pitch about +y (bow down); the joint axis is
# the ship's +y axis, so q and pitch turn the link the same way. Its equation is derived
# by hand in tests/blocks/robotics/test_robotics_one_dof.py and checked against this file.
name: one_dof_platform
description: a point mass on a link, swinging on a platform in surge, heave and pitch
parameters:
  L: 1.3                  # link length, m
  M: 7.5                  # tip mass, kg
  Iz: 0.42                # rotary inertia of the tip mass about the joint axis, kg m^2
  g: 9.81                 # m/s^2
  pivot: [5.0, 0.0, 3.0]  # joint from the platform's centre of motion (fwd, -, up), m
  q0: 0.3                 # initial joint angle, rad
  torque: 0.0             # constant joint torque, N m
  pitch_amplitude: 0.05   # rad
  heave_amplitude: 0.4    # m
  surge_amplitude: 0.2    # m
  w_pitch: 0.9            # rad/s
  w_heave: 0.7            # rad/s
  w_surge: 0.5            # rad/s
  # the 18 sea-state signals [roll, pitch, yaw, heave, surge, sway], their rates and
  # accelerations, as one Sine: the rates and accelerations are its exact derivatives
  motion: [0, pitch_amplitude, 0, heave_amplitude, surge_amplitude, 0]
  w: [1, w_pitch, 1, w_heave, w_surge, 1]
objects:
  platform_arm:
    type: SerialArm
    gravity: [0, 0, -g]
    mount: {translation: pivot, rotation: [[1, 0, 0], [0, 0, 1], [0, -1, 0]]}   # Rx(-90 deg)
    method: symbolic
    links:
      - {a: L, alpha: 0, d: 0, mass: M, com: [0, 0, 0], inertia: [[0, 0, 0], [0, 0, 0], [0, 0, Iz]]}
blocks:
  sea:
    type: Sine
    amplitude: hstack([motion, motion * w, motion * w**2])
    frequency: hstack([w, w, w])
    phase: hstack([0 * w, 0 * w + pi / 2, 0 * w + pi])
  tau: {type: Constant, value: [torque]}
  no_force: {type: Constant, value: [0, 0, 0]}
  link: {type: ManipulatorDynamics, arm: platform_arm, q0: [q0]}
connections:
  - sea -> link.sea
  - tau -> link.tau
  - no_force -> link.f_ext
simulation: {t_final: 10.0, solver: dop853, rtol: 1.0e-10, atol: 1.0e-12}
log: [link.q, link.qd, link.tip, sea.out]
