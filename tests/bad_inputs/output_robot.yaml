# PUMA 560: Chaudhary & Saha, "Minimization of Constraint Forces in Industrial Manipulators",
# Table 1 (data from their ref. [11]). Two values are blank in the paper's table; the ones here
# (link2 com x = -0.292 m, link4 com y = 0.06 m) reproduce its Table 2 (see docs/conventions.md).
#
# Standard DH (the paper's appendix): T_i = Rz(theta_i) Tz(b_i) Tx(a_i) Rx(alpha_i) maps F_i to
# F_{i+1}, which is fixed to link i. com is the vector from O_{i+1} to the mass centre in F_{i+1};
# inertia is about the mass centre in F_{i+1}'s axes (tensor entries; xy = -sum m x y).
name: PUMA 560 (Chaudhary & Saha, Table 1)
angle_unit: deg          # a, b, com in metres; alpha, theta in degrees
gravity: [0, 0, -9.81]   # m/s^2, in the base frame F_1
links:
  - name: link1
    joint: revolute
    a: 0
    b: 0
    alpha: -90
    theta: 0
    mass: 10.521
    com: [0, 0, -0.054]
    inertia: {xx: 1.612, yy: 1.612, zz: 0.5091, xy: 0, yz: 0, xz: 0}
  - name: link2
    joint: revolute
    a: 0.432
    b: 0.149
    alpha: 0
    theta: 0
    mass: 15.761
    com: [-0.292, 0, 0]
    inertia: {xx: 0.4898, yy: 8.0783, zz: 8.2672, xy: 0, yz: 0, xz: 0}
  - name: link3
    joint: revolute
    a: 0.02
    b: 0
    alpha: 90
    theta: 0
    mass: 8.767
    com: [-0.02, 0, 0.197]
    inertia: {xx: 3.3768, yy: 3.3768, zz: 0.3009, xy: 0, yz: 0, xz: 0}
  - name: link4
    joint: revolute
    a: 0
    b: 0.432
    alpha: -90
    theta: 0
    mass: 1.052
    com: [0, 0.06, 0]
    inertia: {xx: 0.181, yy: 0.1273, zz: 0.181, xy: 0, yz: 0, xz: 0}
  - name: link5
    joint: revolute
    a: 0
    b: 0
    alpha: 90
    theta: 0
    mass: 1.052
    com: [0, 0, 0.007]
    inertia: {xx: 0.0735, yy: 0.1273, zz: 0.0735, xy: 0, yz: 0, xz: 0}
  - name: link6
    joint: revolute
    a: 0
    b: 0.056
    alpha: 0
    theta: 0
    mass: 0.351
    com: [0, 0, -0.019]
    inertia: {xx: 0.0071, yy: 0.0071, zz: 0.0141, xy: 0, yz: 0, xz: 0}
