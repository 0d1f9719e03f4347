# Universal Robots UR5 (CB3, "series 3" kinematics).
#
# Standard DH, as Universal Robots publishes it: T_i = Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i)
# (cfw's b is UR's d). F_{i+1} is UR's frame i, fixed to link i; UR publishes each link's centre
# of mass in that frame, which is exactly cfw's `com` (from O_{i+1}, in F_{i+1}). q = 0 is UR's
# DH zero (arm stretched out horizontally along -x of the base), not the controller's home.
#
# Inertias: Universal Robots publishes none for the UR5, so each link is a solid cylinder, as
# ur_description does (ros-industrial/universal_robot, ur_description/config/ur5/
# physical_parameters.yaml, `links:`; the same tensors are in Universal_Robots_ROS2_Description
# config/ur5/physical_parameters.yaml, `tensor:`, which this file reproduces to 10 digits):
# about the cylinder's axis m r^2 / 2, about any axis across it m (3 r^2 + L^2) / 12, taken
# about the published COM. The axis of each cylinder is mapped from ur_description's URDF link
# frames to the DH frame F_{i+1} (it is stated per link below); products of inertia are zero.
# (The older ur5.urdf.xacro used other cylinders, among them radius 0.6 m for the three wrist
# links, presumably a typo for 0.06 m; those are not used here.)
#
# Geometry (for models that place material inside each link, `--model density`): each link's
# ur_description cylinder above (the same radius and length), centred on the published COM with
# the stated axis, so a uniform density in it has exactly this file's mass, COM and inertia.
# These are the link sizes ur_description gives for the real arm (physical_parameters.yaml,
# radius and length per link), not the exact shapes of its housings, which exist only as meshes.
name: UR5 (Universal Robots DH and masses, ur_description cylinder inertias)
source: >-
  DH (a, d, alpha) and masses and centres of mass: Universal Robots, "DH Parameters for
  calculations of kinematics and dynamics" (universal-robots.com support article, formerly
  FAQ 45257 "Parameters for calculations of kinematics and dynamics"), UR5 table; the same DH
  is Table C.3 "UR5 serie 3" of the CB3 user manual. Inertias: solid-cylinder approximation
  with ur_description's radii and lengths (ros-industrial/universal_robot
  ur_description/config/ur5/physical_parameters.yaml), axes mapped to the DH frames.
dh: standard
angle_unit: deg
gravity: [0, 0, -9.81]   # m/s^2, base frame z up
links:
  - name: shoulder       # link 1, joint 1 (shoulder pan)
    joint: revolute
    a: 0
    b: 0.089159          # d1
    alpha: 90
    mass: 3.7
    com: [0, -0.02561, 0.00193]
    # cylinder r = 0.075 m, L = 0.178 m, axis y (= the vertical joint-1 axis, z of the base)
    inertia: {xx: 0.01497235833, yy: 0.01040625, zz: 0.01497235833, xy: 0, yz: 0, xz: 0}
    geometry:
      - cylinder: {radius: 0.075, length: 0.178}
        xyz: [0, -0.02561, 0.00193]
        rpy: [90, 0, 0]        # axis y
  - name: upper_arm      # link 2, joint 2 (shoulder lift)
    joint: revolute
    a: -0.425            # a2
    b: 0
    alpha: 0
    mass: 8.393
    com: [0.2125, 0, 0.11336]
    # cylinder r = 0.06 m, L = 0.425 m (= |a2|), axis x (along the arm)
    inertia: {xx: 0.0151074, yy: 0.1338858354, zz: 0.1338858354, xy: 0, yz: 0, xz: 0}
    geometry:
      - cylinder: {radius: 0.06, length: 0.425}
        xyz: [0.2125, 0, 0.11336]
        rpy: [0, 90, 0]        # axis x
  - name: forearm        # link 3, joint 3 (elbow)
    joint: revolute
    a: -0.39225          # a3
    b: 0
    alpha: 0
    mass: 2.275
    # UR's article gives x = 0.15; the urcontrol.conf values quoted in the old ur5.urdf.xacro
    # give 0.11993. This file follows the article.
    com: [0.15, 0, 0.0265]
    # cylinder r = 0.06 m, L = 0.39225 m (= |a3|), axis x (along the forearm)
    inertia: {xx: 0.004095, yy: 0.03121680352, zz: 0.03121680352, xy: 0, yz: 0, xz: 0}
    geometry:
      - cylinder: {radius: 0.06, length: 0.39225}
        xyz: [0.15, 0, 0.0265]
        rpy: [0, 90, 0]        # axis x
  - name: wrist_1        # link 4, joint 4
    joint: revolute
    a: 0
    b: 0.10915           # d4
    alpha: 90
    mass: 1.219
    com: [0, -0.0018, 0.01634]
    # cylinder r = 0.06 m, L = 0.095 m, axis y (= the joint-4 axis)
    inertia: {xx: 0.002013889583, yy: 0.0021942, zz: 0.002013889583, xy: 0, yz: 0, xz: 0}
    geometry:
      - cylinder: {radius: 0.06, length: 0.095}
        xyz: [0, -0.0018, 0.01634]
        rpy: [90, 0, 0]        # axis y
  - name: wrist_2        # link 5, joint 5
    joint: revolute
    a: 0
    b: 0.09465           # d5
    alpha: -90
    mass: 1.219
    com: [0, 0.0018, 0.01634]
    # cylinder r = 0.06 m, L = 0.085 m, axis y (= the joint-5 axis)
    inertia: {xx: 0.001831039583, yy: 0.0021942, zz: 0.001831039583, xy: 0, yz: 0, xz: 0}
    geometry:
      - cylinder: {radius: 0.06, length: 0.085}
        xyz: [0, 0.0018, 0.01634]
        rpy: [90, 0, 0]        # axis y
  - name: wrist_3        # link 6, joint 6 (tool flange)
    joint: revolute
    a: 0
    b: 0.0823            # d6
    alpha: 0
    mass: 0.1879
    com: [0, 0, -0.001159]
    # cylinder r = 0.0375 m, L = 0.0305 m, axis z (= the joint-6 axis)
    inertia: {xx: 8.062475833e-05, yy: 8.062475833e-05, zz: 0.0001321171875, xy: 0, yz: 0, xz: 0}
    geometry:
      - cylinder: {radius: 0.0375, length: 0.0305}
        xyz: [0, 0, -0.001159]
