name: x
controller: {type: smc}
nominal: {m1: 0}
