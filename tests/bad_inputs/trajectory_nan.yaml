type: cycloidal
end: .nan
