base: paper/step1_smc.yaml
set: {nominal.m1: -1}
