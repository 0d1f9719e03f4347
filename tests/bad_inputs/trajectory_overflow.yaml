type: cycloidal
period: 1e-100
