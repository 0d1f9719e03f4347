solvers: [ipopt]
cases:
  - name: a
    model: sevenpoint
    model_options: {nonnegative: true}
    objective: rms
    model_options: {nonnegative: false}
