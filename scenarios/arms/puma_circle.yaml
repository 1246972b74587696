# PUMA 560: AFSMC (80) on a 3-D circle with a mis-estimated model and a 1 kg payload
name: puma_circle
description: "PUMA 560 (Corke & Armstrong-Helouvry): AFSMC (80) on a horizontal 3-D circle, nominal masses 0.85 and lengths 1.05 of the true ones, an unknown 1 kg payload at the tool"
duration: 4.0
dt: 0.0005
plant:
  arm: puma560
  payload: {mass: 1.0, offset: [0.0, 0.0, 0.05]}
nominal: {mass_scale: 0.85, length_scale: 1.05}
controller: {type: afsmc80, lambda: 30, nullspace: {kp: 20, kd: 5}}
trajectory: {type: circle, centre: [0.55, -0.15, -0.12], normal: [0, 0, 1], radius: 0.1, period: 4}
initial:
  q: [0.0, 0.6, -2.8, 0.0, -0.6, 0.0]
  tip_offset: [0.01, 0.0, -0.01]
disturbance:
  - {type: sine, amplitude: [5.0, 5.0, 5.0], omega: 1.0}
