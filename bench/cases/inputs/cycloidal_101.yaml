# eq. (28) (every joint 0 -> 180 deg in 10 s) at 101 samples: the bench's max case
type: cycloidal
samples: 101
