solvers: [ipopt]
cases:
  - {name: a, robot: nothere.yaml, model: sevenpoint, objective: rms}
