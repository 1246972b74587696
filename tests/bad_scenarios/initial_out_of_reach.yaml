name: x
controller: {type: smc}
initial: {tip_offset: [3.0, 0.0]}
