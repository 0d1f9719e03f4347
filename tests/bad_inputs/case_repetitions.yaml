solvers: [ipopt]
repetitions: 0
cases:
  - {name: a, model: sevenpoint, objective: rms}
