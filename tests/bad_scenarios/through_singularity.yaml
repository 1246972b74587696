name: x
controller: {type: smc}
trajectory: {type: hold, point: [1.799, 0.0]}
