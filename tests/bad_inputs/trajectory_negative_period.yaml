type: cycloidal
period: -1
