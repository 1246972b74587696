# Robustness of AFSMC (80) on the PUMA 560 to its mis-estimated model: 2 x 3 = 6 runs of 2 s.
# - the controller's model (nominal) with every mass, every inertia and every length scaled by a
#   factor drawn uniformly within +-20 % of the truth, instead of puma_circle's fixed 0.85 and 1.05;
# - an unknown payload of 0 to 2 kg at the tool from t = 0 (plant.payload.mass);
# - the forearm (link3) believed 1 or 1.5 times as heavy again (a per-body error on top).
# The random section is arm-independent: `afsmc study tune --arm NAME` draws its training and
# held-out arms from it, for any arm (the grid's body names are the PUMA's).
name: arm_robustness
base: ../arms/puma_circle.yaml
set:
  duration: 2.0
grid:
  nominal.bodies.link3.mass_scale: [1.0, 1.5]
random:
  nominal.mass_scale: {uniform: [0.8, 1.2]}
  nominal.inertia_scale: {uniform: [0.8, 1.2]}
  nominal.length_scale: {uniform: [0.8, 1.2]}
  plant.payload.mass: {uniform: [0.0, 2.0]}
samples: 3
seed: 2026
