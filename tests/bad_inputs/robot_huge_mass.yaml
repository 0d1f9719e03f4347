name: one
angle_unit: deg
gravity: [0, 0, -9.81]
links:
  - name: arm
    joint: revolute
    a: 0.5
    b: 0.1
    alpha: 90
    theta: 0
    mass: 1e200
    com: [-0.25, 0, 0]
    inertia: {xx: 1e198, yy: 5e198, zz: 5e198}
