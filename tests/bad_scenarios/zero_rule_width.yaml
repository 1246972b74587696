name: x
controller: {type: afsmc80, rules: {centres: [0.0, 0.1], widths: [0.0, 0.1]}}
