name: x
controller: {type: smc}
plant: {L2: -0.8}
