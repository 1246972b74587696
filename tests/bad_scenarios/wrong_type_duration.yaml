name: x
duration: ten
controller: {type: smc}
