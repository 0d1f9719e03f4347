type: cycloidal
end: 90
period: 10
end: 180
