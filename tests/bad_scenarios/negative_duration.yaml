name: x
controller: {type: smc}
duration: -1
