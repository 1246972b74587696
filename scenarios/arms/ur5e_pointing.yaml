# UR5e: the partial task (m = 5): the tool point and the direction of the tool's z axis, its
# roll about that axis left free (the wrist's last joint is the null space)
name: ur5e_pointing
description: "UR5e on a partial task (m = 5): AFSMC (80) tracks a vertical 3-D circle with the tool's z axis pointing down, tilting it 30 degrees about the world x axis by slerp from t = 1 s to 3 s, its roll free; nominal masses 0.9 and lengths 1.03"
duration: 4.0
dt: 0.0005
task: {position: true, axis: [0, 0, 1]}
plant:
  arm: ur5e
nominal: {mass_scale: 0.9, length_scale: 1.03}
# Gains left to the law's defaults on the position axes are scaled on the two turns by the
# nominal task inertia there (as on a pose): only lambda is set here.
controller:
  type: afsmc80
  lambda: 30
trajectory:
  type: circle
  centre: [-0.5, -0.13, 0.3]
  normal: [0, 1, 0]
  radius: 0.1
  period: 4
  orientation:
    type: slerp
    start: {rpy: [180, 0, 90]}
    goal: {rpy: [150, 0, 90]}
    move_time: 2.0
    t0: 1.0
initial:
  q: [0.0, -1.2, 1.6, -1.9, -1.57, 0.0]
  tip_offset: [0.01, 0.0, -0.01]
