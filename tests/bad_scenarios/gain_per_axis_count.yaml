name: x
controller: {type: smc, K: [1, 2, 3]}
