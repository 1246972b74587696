base: paper/step1_smc.yaml
grid: {nominal.L3: [1, 2]}
