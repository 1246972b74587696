name: x
controller: {type: smc}
dt: 0
