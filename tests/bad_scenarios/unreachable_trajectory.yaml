name: x
controller: {type: smc}
trajectory: {type: circle, centre: [2.5, 0.0], radius: 0.3}
