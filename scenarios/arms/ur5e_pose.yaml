# UR5e: AFSMC (80) on the whole pose: a vertical circle with the tool pointing down, then a
# slerp turn of 90 degrees about the vertical
name: ur5e_pose
description: "UR5e on a pose task (m = 6): AFSMC (80) tracks a vertical 3-D circle with the tool pointing down, turning it 90 degrees about the vertical by slerp from t = 1 s to 3 s; nominal masses 0.9 and lengths 1.03"
duration: 4.0
dt: 0.0005
task: pose
plant:
  arm: ur5e
nominal: {mass_scale: 0.9, length_scale: 1.03}
# The gains are forces (N) on the three position axes and torques (N m) on the three
# orientation axes, and the law adds them without M_x: on the UR5e the task-space inertia of
# the wrist's turns is 1e-3 kg m^2 and less against kilograms for the tool point, so the
# orientation axes get a thousandth of the position axes' gains (at 0.5 ms a step beta / m_x
# dt above one loops). A fifth of the defaults on the position axes, as ur5e_grasp.yaml.
controller:
  type: afsmc80
  lambda: 30
  beta: [20, 20, 20, 0.02, 0.02, 0.02]
  eta0_gain: [30, 30, 30, 0.03, 0.03, 0.03]
  Gamma: [0.5, 0.5, 0.5, 0.0005, 0.0005, 0.0005]
  delta: [400, 400, 400, 0.4, 0.4, 0.4]
trajectory:
  type: circle
  centre: [-0.5, -0.13, 0.3]
  normal: [0, 1, 0]
  radius: 0.1
  period: 4
  orientation:
    type: slerp
    start: {rpy: [180, 0, 90]}
    goal: {rpy: [180, 0, 180]}
    move_time: 2.0
    t0: 1.0
initial:
  q: [0.0, -1.2, 1.6, -1.9, -1.57, 0.0]
  tip_offset: [0.01, 0.0, -0.01]
