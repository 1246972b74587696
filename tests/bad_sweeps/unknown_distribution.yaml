base: paper/step1_smc.yaml
random: {nominal.m1: {gamma: [1, 2]}}
