# The paper's eq. (28) (every joint 0 -> 180 deg in 10 s), at 201 samples instead of the
# default 1001: the README's `max` example, which Ipopt certifies at this resolution.
type: cycloidal
angle_unit: deg
samples: 201
period: 10           # s
start: 0
end: 180
