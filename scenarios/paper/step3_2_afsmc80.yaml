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
# AFSMC(80) choices (the paper gives none of them):
# - rules: 5 terms NB, NS, ZE, PS, PB (Fig. 11), evenly spaced on s in [-0.2, 0.2] m/s, width 0.1 m/s
#   (the same spacing as step 3-1, two fewer rules).
# - eta0: linear prior from Table 2's K (as step 3-1); delta = 2000 N/m (as step 3-1, same rationale).
# - Gamma = 2 N per axis with sgn(s), as the proof (79) uses: a small margin for the approximation
#   error alpha of (69), about 1 % of K. gamma_mode: tanh is the smooth option.
name: step3_2_afsmc80
description: Step 3-2 - adaptive fuzzy SMC, eq. (80), 5 rules.
duration: 10.0
dt: 0.0005
controller:
  type: afsmc80
  lambda: [35.0, 70.0]
  beta: [[80.0, 0.0], [0.0, 80.0]]
  rules: {count: 5, half_range: 0.2}
  delta: [2000.0, 2000.0]
  eta0_gain: [170.0, 150.0]
  Gamma: [2.0, 2.0]
  gamma_mode: sign
trajectory: {type: circle, centre: [1.0, 0.5], radius: 0.3, period: 6.283185307179586}
initial: {tip_offset: [0.02, -0.02], qd: [0.0, 0.0]}
disturbance:
  - {type: sine, amplitude: [5.0, 5.0], omega: 1.0}
seed: 0
