# Franka Panda on a pose task (m = 6, n = 7): robosuite's model, which drives its joints with
# torque motors. plant.arm.mjcf is the path of robosuite's models/assets/robots/panda/robot.xml:
# afsmc run docs/examples/panda_pose.yaml --set plant.arm.mjcf=PATH (docs/pose.md finds PATH)
name: panda_pose
description: "Franka Panda (robosuite's model, torque motors) on a pose task: AFSMC (80) tracks a horizontal circle with the hand pointing down, turning it 45 degrees about the vertical by slerp from t = 1 s to 3 s; the seventh joint is the null space"
duration: 4.0
dt: 0.0005
task: pose
plant:
  arm: {mjcf: robot.xml, tool: right_hand}  # robosuite's Panda: give its path (docs/pose.md)
nominal: {mass_scale: 0.9, length_scale: 1.02}
controller: {type: afsmc80, lambda: 30}
trajectory:
  type: circle
  centre: [0.45, 0.0, 0.25]
  normal: [0, 0, 1]
  radius: 0.05
  period: 4
  orientation:
    type: slerp
    start: {rpy: [180, 0, 0]}
    goal: {rpy: [180, 0, 45]}
    move_time: 2.0
    t0: 1.0
initial:
  q: [0.0, 0.196, 0.0, -2.618, 0.0, 2.94, 0.785]
  tip_offset: [0.0, 0.0, 0.0]
