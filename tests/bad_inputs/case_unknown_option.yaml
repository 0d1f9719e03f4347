solvers: [ipopt]
cases:
  - name: a
    model: sevenpoint
    model_options: {nonnegativ: true}
    objective: rms
