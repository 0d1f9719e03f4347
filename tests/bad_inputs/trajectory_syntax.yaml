type: cycloidal
samples: [11
