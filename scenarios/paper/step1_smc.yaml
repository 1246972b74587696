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
name: step1_smc
description: Step 1 of section 7 - sliding mode control, eq. (36), Table 2 gains.
duration: 10.0
dt: 0.0005
controller:
  type: smc36
  K: [170.0, 150.0]        # N, Table 2
  lambda: [35.0, 70.0]     # 1/s, Table 2
  beta: [[80.0, 0.0], [0.0, 80.0]]   # N s/m, Table 2
trajectory: {type: circle, centre: [1.0, 0.5], radius: 0.3, period: 6.283185307179586}
initial: {tip_offset: [0.02, -0.02], qd: [0.0, 0.0]}
disturbance:
  - {type: sine, amplitude: [5.0, 5.0], omega: 1.0}
seed: 0
