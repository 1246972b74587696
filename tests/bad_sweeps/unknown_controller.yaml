base: paper/step1_smc.yaml
grid: {controller.type: [smc, pid]}
