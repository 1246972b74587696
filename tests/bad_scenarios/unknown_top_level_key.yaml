name: x
controller: {type: smc}
controler_gains: 3
