type: cycloidal
period: 1e-300
samples: 11
