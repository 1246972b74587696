name: x
controller: {type: smc, Kgain: [1, 2]}
