name: broken
controller: {type: smc
duration: 10
