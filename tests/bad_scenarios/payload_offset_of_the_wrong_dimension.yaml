# the paper arm's grasp frame is its link-2 tip's plane: two numbers, not three
name: offset_3d_on_paper_arm
plant: {payload: {mass: 1.0, offset: [0.1, 0.0, 0.0]}}
controller: {type: smc}
