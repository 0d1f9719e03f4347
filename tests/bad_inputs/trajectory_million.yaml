type: cycloidal
samples: 1000000
