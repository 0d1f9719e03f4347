type: cycloidal
samples: 100000000000
