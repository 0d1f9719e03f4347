cases:
  - {name: a, model: sevenpoint, objective: rms}
