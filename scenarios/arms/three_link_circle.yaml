# Planar three-link arm (one redundant joint): AFSMC (80) on the paper's kind of circle, the posture held in the null space
name: three_link_circle
description: "Planar three-link arm, task space its x-z plane (m = 2, n = 3): AFSMC (80) on a circle, nominal masses 0.85 and lengths 1.05, the redundant joint held near the initial posture by the null-space term"
duration: 4.0
dt: 0.0005
plant:
  arm: three_link
nominal: {mass_scale: 0.85, length_scale: 1.05}
controller: {type: afsmc80, lambda: 30, nullspace: {kp: 50, kd: 10}}
trajectory: {type: circle, centre: [0.55, 0.95], radius: 0.15, period: 4}
initial:
  q: [0.6, 0.6, 0.6]
  tip_offset: [0.01, -0.01]
disturbance:
  - {type: sine, amplitude: [5.0, 5.0], omega: 1.0}
