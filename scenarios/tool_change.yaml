# Tool change: at t = 3 s the arm picks up a 0.5 kg tool whose working point is 0.15 m beyond the
# link-2 tip and keeps it. The measured point jumps 0.15 m along link 2, so the effective link
# length becomes 0.95 m while the controller still believes L2_hat = 0.9 m and no tool: a pure
# kinematic (Jacobian) uncertainty step, the case the paper's title is about.
name: tool_change
description: AFSMC(80) with a tool whose contact point sits 0.15 m beyond the tip from t = 3 s.
duration: 10.0
dt: 0.0005
plant:
  events:
    - {t: 3.0, grasp: {mass: 0.5, offset: [0.15, 0.0]}}
controller:
  type: afsmc80
  lambda: [35.0, 70.0]
  beta: [[80.0, 0.0], [0.0, 80.0]]
  rules: {count: 5, half_range: 0.2}
  delta: [2000.0, 2000.0]
  eta0_gain: [170.0, 150.0]
  Gamma: [2.0, 2.0]
trajectory: {type: circle, centre: [1.0, 0.5], radius: 0.3, period: 6.283185307179586}
initial: {tip_offset: [0.02, -0.02], qd: [0.0, 0.0]}
disturbance:
  - {type: sine, amplitude: [5.0, 5.0], omega: 1.0}
seed: 0
