name: one
angle_unit: deg
gravity: [0, 0, -1e300]
links:
  - name: arm
    joint: revolute
    a: 0.5
    b: 0.1
    alpha: 90
    theta: 0
    mass: 2
    com: [-0.25, 0, 0]
    inertia: {xx: 0.01, yy: 0.05, zz: 0.05}
