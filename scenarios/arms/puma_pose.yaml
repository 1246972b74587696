# PUMA 560: AFSMC (80) on the whole pose: a horizontal circle with the tool pointed at a point
# below its centre all the way round
name: puma_pose
description: "PUMA 560 on a pose task (m = 6): AFSMC (80) tracks a horizontal 3-D circle with the tool's z axis pointed at a point 0.4 m below the circle's centre (look_at); nominal masses 0.85 and lengths 1.05, an unknown 1 kg payload at the tool"
duration: 4.0
dt: 0.0005
task: pose
plant:
  arm: puma560
  payload: {mass: 1.0, offset: [0.0, 0.0, 0.05]}
nominal: {mass_scale: 0.85, length_scale: 1.05}
# The gains: forces (N) on the position axes, torques (N m) on the orientation axes, where the
# PUMA's wrist has a task inertia of about 1e-2 kg m^2 (its motors' armature) against kilograms
# for the tool point: the orientation axes get a hundredth of the position axes' gains.
controller:
  type: afsmc80
  lambda: 30
  beta: [80, 80, 80, 0.8, 0.8, 0.8]
  eta0_gain: [150, 150, 150, 1.5, 1.5, 1.5]
  Gamma: [2, 2, 2, 0.02, 0.02, 0.02]
  delta: [2000, 2000, 2000, 20, 20, 20]
  nullspace: {kp: 20, kd: 5}
trajectory:
  type: circle
  centre: [0.55, -0.15, -0.12]
  normal: [0, 0, 1]
  radius: 0.1
  period: 4
  orientation: {type: look_at, point: [0.55, -0.15, -0.52], up: [0, 1, 0]}
initial:
  q: [0.0, 0.6, -2.8, 0.0, -0.6, 0.0]
  tip_offset: [0.01, 0.0, -0.01]
disturbance:
  - {type: sine, amplitude: [5.0, 5.0, 5.0, 0.05, 0.05, 0.05], omega: 1.0}
