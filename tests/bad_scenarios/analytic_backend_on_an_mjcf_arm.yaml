# the analytic backend integrates the paper arm's closed forms: no other arm has them
name: analytic_puma
plant: {arm: puma560, backend: analytic}
controller: {type: afsmc80}
trajectory: {type: circle, centre: [0.55, -0.15, -0.12], radius: 0.1, period: 4}
