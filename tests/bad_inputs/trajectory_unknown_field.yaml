type: cycloidal
duration: 3
