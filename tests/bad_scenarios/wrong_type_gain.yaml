name: x
controller: {type: smc, K: "170"}
