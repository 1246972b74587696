name: x
controller: {type: smc}
disturbance: [{type: sine, amplitude: [5, .inf]}]
