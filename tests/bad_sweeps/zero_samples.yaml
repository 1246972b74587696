base: paper/step1_smc.yaml
samples: 0
