# L1 is the paper arm's own parameter: an MJCF arm's lengths come from its file
name: paper_key_on_puma
plant: {arm: puma560, L1: 1.2}
controller: {type: afsmc80}
trajectory: {type: circle, centre: [0.55, -0.15, -0.12], radius: 0.1, period: 4}
