type: via
times: [0, 1, 2]
positions: [0, 90]
