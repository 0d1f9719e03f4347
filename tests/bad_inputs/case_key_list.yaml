solvers: [ipopt]
cases:
  - name: a
    model: sevenpoint
    objective: rms
    model_options: {[nonnegative]: true}
