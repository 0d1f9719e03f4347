solvers: [ipopt]
cases:
  - {name: a, model: sevenpoint, objective: rms}
  - {name: a, model: sevenpoint, objective: rms}
