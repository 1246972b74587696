name: x
controller: {type: pid}
