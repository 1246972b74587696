# Paper: "Task-space Feedback Control of Robot Manipulator with Uncertain Jacobian Matrix ..."
# Plant = Table 1 true column; nominal = Table 1 hat column (L2_hat printed "0.9 kg" = 0.9 m).
# T_dX = 5 sin(t) N on both axes (eq. 12-13, Table 1): the plant feels -T_dX at the tip.
#
# Choices where the paper is silent (the same in every paper and baseline scenario):
# - trajectory: a circle of radius 0.3 m about (1.0, 0.5) m, one turn per 2 pi s (1 rad/s, the
#   disturbance's frequency). |X| stays in [0.82, 1.42] m, so |sin q2| >= 0.79 on the path: well
#   inside the workspace and far from the elbow singularity (margin 0.2 checked before the run).
# - initial state: at rest, tip 2 cm right of and 2 cm below X_d(0) (inverse kinematics on the
#   true arm, elbow sin q2 > 0), so each law shows its transient and then its steady state.
# - duration 10 s; dt = 0.5 ms control period = MuJoCo RK4 step (the model's default).
# AFSMC choices (the paper gives none of them):
# - rules: 7 Gaussian terms NB..PB (eq. 58) evenly spaced on s in [-0.3, 0.3] m/s, width = spacing
#   (0.1 m/s), so neighbours overlap at 78 % and Psi has no gaps.
# - eta0: the linear prior eta_j = K_i c_j / max|c| with K from Table 2, i.e. rho starts as the
#   smooth saturation K sat(s / 0.3) and adaptation refines it from there.
# - delta = 2000 N/m: near s = 0 the adaptation is an integral action on s. With the damping
#   b = beta + d rho/ds (about 80 + 570 N s/m) and M_x ~ 10 kg, M s'' + b s' + delta s = d(Delta f)/dt
#   is overdamped for delta < b^2 / (4 M_x) ~ 1e4; delta = 2000 keeps it so, with an integral corner
#   delta / b ~ 3 rad/s above the 1 rad/s disturbance. Chosen once, not tuned to a number.
name: step3_1_afsmc61
description: Step 3-1 - adaptive fuzzy SMC, eq. (61), 7 rules, eta adapted with eq. (77).
duration: 10.0
dt: 0.0005
controller:
  type: afsmc61
  lambda: [35.0, 70.0]
  beta: [[80.0, 0.0], [0.0, 80.0]]
  rules: {count: 7, half_range: 0.3}
  delta: [2000.0, 2000.0]
  eta0_gain: [170.0, 150.0]
trajectory: {type: circle, centre: [1.0, 0.5], radius: 0.3, period: 6.283185307179586}
initial: {tip_offset: [0.02, -0.02], qd: [0.0, 0.0]}
disturbance:
  - {type: sine, amplitude: [5.0, 5.0], omega: 1.0}
seed: 0
