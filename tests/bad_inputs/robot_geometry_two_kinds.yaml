name: one link, a shape of two kinds
links:
  - a: 0
    b: 0
    alpha: 0
    mass: 1
    com: [0, 0, 0]
    inertia: {xx: 0.01, yy: 0.01, zz: 0.01}
    geometry:
      - box: [0.1, 0.1, 0.1]
        sphere: 0.05
