# Payload experiment (the paper's motivation): mid-run the arm grasps a 2 kg object whose contact
# point sits 0.1 m beyond the link-2 tip, and releases it 3 s later. The plant changes (mass and
# tool point; the tip sensor follows the contact point); the controller's nominal model does not
# (update_nominal: false), so AFSMC(80) must absorb a sudden jump in mass, gravity load and
# kinematics. Everything else as scenarios/paper/step3_2_afsmc80.yaml.
name: payload_grasp
description: AFSMC(80) grasps a 2 kg payload (contact point 0.1 m beyond the tip) at t = 4 s, releases it at t = 7 s.
duration: 10.0
dt: 0.0005
plant:
  events:
    - {t: 4.0, grasp: {mass: 2.0, offset: [0.1, 0.0]}}
    - {t: 7.0, release: true}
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
