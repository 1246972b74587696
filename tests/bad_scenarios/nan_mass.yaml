name: x
controller: {type: smc}
plant: {m2: .nan}
