solvers: [ipopt]
repetition: 2
cases:
  - {name: a, model: sevenpoint, objective: rms}
