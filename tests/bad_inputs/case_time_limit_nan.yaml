solvers: [ipopt]
cases:
  - name: a
    model: sevenpoint
    objective: rms
    time_limit: .nan
