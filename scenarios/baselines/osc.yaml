# Operational-space control with robosuite's OSC defaults (stiffness 150 1/s^2, critical
# damping) on the paper's arm and path: the law that users of 6- and 7-joint arms compare
# robust laws against (F = M_x_hat (-kp e - kd edot) + H_x_hat, no acceleration feedforward,
# no robust term). The plant, nominal model, path, start and disturbance are the paper
# scenarios' (see computed_torque.yaml). Not part of the paper's reproduction.
name: osc
description: Baseline - operational-space control (robosuite's OSC) with its defaults.
duration: 10.0
dt: 0.0005
controller:
  type: osc
  lambda: [35.0, 70.0]
trajectory: {type: circle, centre: [1.0, 0.5], radius: 0.3, period: 6.283185307179586}
initial: {tip_offset: [0.02, -0.02], qd: [0.0, 0.0]}
disturbance:
  - {type: sine, amplitude: [5.0, 5.0], omega: 1.0}
seed: 0
