type: cycloidal
end: 90
