# Robustness of the paper's controllers to mis-estimation and payload: every controller meets the
# same 40 random arms (common random numbers), 5 x 40 = 200 runs of 5 s on the paper's path.
# - nominal (controller's) parameters drawn uniformly within +-20 % of the TRUE values of Table 1
#   (L1 = 1, L2 = 0.8 m, m1 = 5, m2 = 4 kg), instead of Table 1's fixed hat column;
# - a payload of 0 to 2 kg held at the tip from t = 0 (unknown to the controller).
# Each controller keeps its paper-scenario gains (controller.type resets to the type's defaults,
# which are the shipped paper gains).
name: robustness
base: ../paper/step3_2_afsmc80.yaml
set:
  duration: 5.0
grid:
  controller.type: [smc36, fsmc, afsmc61, afsmc80, shahnazi]
random:
  nominal.L1: {uniform: [0.8, 1.2]}
  nominal.L2: {uniform: [0.64, 0.96]}
  nominal.m1: {uniform: [4.0, 6.0]}
  nominal.m2: {uniform: [3.2, 4.8]}
  plant.payload.mass: {uniform: [0.0, 2.0]}
samples: 40
seed: 2026
