name: x
controller: {type: smc, beta: [[80, 0], [0, -80]]}
