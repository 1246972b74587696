name: "bad name/with slash"
controller: {type: smc}
