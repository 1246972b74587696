base: paper/step1_smc.yaml
random: {nominal.m1: {uniform: [6, 4]}}
samples: 3
