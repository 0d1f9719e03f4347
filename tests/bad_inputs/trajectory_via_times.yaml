type: via
times: [0, 2, 1]
positions: [0, 90, 0]
