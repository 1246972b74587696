name: x
controller: {type: smc}
plant:
  events:
    - {t: 2.0, grasp: {mass: -2, offset: [0, 0]}}
