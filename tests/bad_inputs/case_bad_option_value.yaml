solvers: [ipopt]
cases:
  - {name: a, model: sevenpoint, objective: rms, solver_options: {ipopt: {tol: -1}}}
