solvers: [ipopt]
cases:
  - {name: a, robot: robot_nan_mass.yaml, model: sevenpoint, objective: rms}
