name: x
controller: {type: smc}
plant:
  events:
    - {t: 2.0}
