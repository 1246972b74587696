# UR5e: AFSMC (80) on a vertical 3-D circle, grasping a 1.5 kg payload at 2 s and releasing it at 3 s
name: ur5e_grasp
description: "UR5e (Universal Robots' DH, masses, centres of mass): AFSMC (80) on a vertical 3-D circle, nominal masses 0.9 and lengths 1.03, grasping an unknown 1.5 kg payload at t = 2 s and releasing it at 3 s"
duration: 4.0
dt: 0.0005
plant:
  arm: ur5e
  events:
    - {t: 2.0, grasp: {mass: 1.5, offset: [0.0, 0.0, 0.05]}}
    - {t: 3.0, release: true}
nominal: {mass_scale: 0.9, length_scale: 1.03}
# The gains in N (beta, eta0_gain, Gamma, delta) act on the task-space inertia, whose smallest
# eigenvalue is 0.23 kg on the bare UR5e (2.8 kg on the PUMA, with its motor inertia): the
# defaults' fuzzy slope of 750 N s/m then loops at 1.6 per control step, and chatters. A fifth
# of them here.
controller: {type: afsmc80, lambda: 30, beta: 20, eta0_gain: 30, Gamma: 0.5, delta: 400,
             nullspace: {kp: 20, kd: 5}}
trajectory: {type: circle, centre: [-0.5, -0.13, 0.3], normal: [0, 1, 0], radius: 0.1, period: 4}
initial:
  q: [0.0, -1.2, 1.6, -1.9, -1.57, 0.0]
  tip_offset: [0.01, 0.0, -0.01]
disturbance:
  - {type: sine, amplitude: [5.0, 5.0, 5.0], omega: 1.0}
