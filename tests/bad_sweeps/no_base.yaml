grid: {nominal.m1: [4, 5]}
