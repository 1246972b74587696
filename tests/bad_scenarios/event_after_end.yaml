name: x
controller: {type: smc}
plant:
  events:
    - {t: 12.0, release: true}
