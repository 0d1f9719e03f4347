type: cycloidal
samples: 1
