# The default case set of `cfw bench` (format: README.md, "cfw bench"): the paper's problem
# (PUMA 560, eq. (28), seven point masses, RMS reactions), signed and realizable, then every
# shipped robot, the other objectives and models. Paths are relative to this file.
#
# NLopt's first-order and derivative-free methods (MMA, CCSAQ, COBYLA) approach these optima
# slowly, so every NLopt run gets an evaluation budget (maxeval), smaller where an evaluation is
# expensive. A budget, unlike a time limit (maxtime), stops at the same point on any machine and
# under any load, so the results do not depend on --jobs or the number of MPI ranks.
description: paper problem, shipped robots, objectives and models; ipopt against NLopt
repetitions: 3
tolerance: 1e-6
solvers: [ipopt, "nlopt:slsqp", "nlopt:mma", "nlopt:ccsaq", "nlopt:cobyla"]
solver_options:
  nlopt: {maxeval: 500}

cases:
  # --- the paper's problem -------------------------------------------------------------------
  - name: puma-paper
    description: Chaudhary & Saha's problem as published, signed point masses (z = 394.5971)
    robot: default
    trajectory: default
    model: sevenpoint
    objective: rms
    solver_options:
      # on the signed problem an MMA/CCSAQ evaluation costs milliseconds (NLopt's inner dual solve)
      "nlopt:mma": {maxeval: 100}
      "nlopt:ccsaq": {maxeval: 100}
  - name: puma-paper-nonnegative
    description: the paper's problem with every point mass >= 0, always realizable (z = 411.3465)
    model: sevenpoint
    model_options: {nonnegative: true}
    objective: rms
  - name: puma-paper-constraint
    description: the bearings' part of the moment only (the drive torque left out)
    model: sevenpoint
    model_options: {nonnegative: true}
    objective: rms
    objective_options: {moment: constraint}

  # --- the other shipped robots --------------------------------------------------------------
  - name: puma-urdf-nonnegative
    description: the same arm read from URDF (point-mass boxes in the URDF link frames)
    robot: ../../data/robots/puma560.urdf
    model: sevenpoint
    model_options: {nonnegative: true}
    objective: rms
  - name: ur5-nonnegative
    robot: ../../data/robots/ur5.yaml
    model: sevenpoint
    model_options: {nonnegative: true}
    objective: rms
  - name: ur5-signed
    robot: ../../data/robots/ur5.yaml
    model: sevenpoint
    objective: rms
    solver_options:
      "nlopt:mma": {maxeval: 1000}     # converges after 665 evaluations
      "nlopt:ccsaq": {maxeval: 100}
  - name: kr16-nonnegative
    robot: ../../data/robots/kr16_2.yaml
    model: sevenpoint
    model_options: {nonnegative: true}
    objective: rms
  - name: planar2r-nonnegative
    robot: ../../data/robots/planar2r.yaml
    model: sevenpoint
    model_options: {nonnegative: true}
    objective: rms
    solver_options:
      "nlopt:cobyla": {maxeval: 2000}  # converges after 1646 evaluations
  - name: puma-shift-nonnegative
    description: a duty cycle of two tasks (quintic 3x, via points 1x) instead of eq. (28)
    trajectory: ../../data/trajectories/shift.yaml
    model: sevenpoint
    model_options: {nonnegative: true}
    objective: rms

  # --- other objectives ----------------------------------------------------------------------
  - name: puma-torque
    description: RMS drive torques
    model: sevenpoint
    model_options: {nonnegative: true}
    objective: torque
  - name: puma-rms-torque
    description: RMS reactions plus 0.01 x RMS drive torques
    model: sevenpoint
    model_options: {nonnegative: true}
    objective: sum
    objective_options: {terms: "rms:1,torque:0.01"}

  - name: puma-harmonic
    description: weighted amplitudes of the first three harmonics of the reactions (epigraph form)
    model: sevenpoint
    model_options: {nonnegative: true}
    objective: harmonic
    solver_options:
      # Ipopt's default relaxation of the bounds (bound_relax_factor 1e-8) leaves the point 3e-6
      # outside the mass bounds, over the bench's feasibility limit (1e-6); unrelaxed it is certified.
      ipopt: {ipopt.bound_relax_factor: 0}
      # MMA and CCSAQ solve a dual subproblem per iteration, by default to ftol_rel 1e-14 with up
      # to 100000 evaluations that maxeval does not count: 500 evaluations took 55 s (CCSAQ) and
      # over 120 s (MMA) here. A budget for the dual keeps them to about a second.
      # Even so they, and COBYLA, end near the start (z 337-343 against 144.67): a small budget.
      "nlopt:mma": {maxeval: 100, nlopt.dual_ftol_rel: 1e-10, nlopt.dual_maxeval: 2000}
      "nlopt:ccsaq": {maxeval: 100, nlopt.dual_ftol_rel: 1e-10, nlopt.dual_maxeval: 2000}
      "nlopt:cobyla": {maxeval: 100}
  - name: puma-max
    description: weighted peak reactions, screened epigraph (101 samples; the README has 10^3 to 10^5)
    trajectory: inputs/cycloidal_101.yaml
    model: sevenpoint
    objective: max
    solver_options:
      ipopt: {mu_strategy: monotone, ipopt.mu_init: 1e-4}
      # one dual variable per working-set row (~300): each MMA/CCSAQ evaluation costs ~10-30 ms
      "nlopt:mma": {maxeval: 100, nlopt.dual_ftol_rel: 1e-10, nlopt.dual_maxeval: 200}
      "nlopt:ccsaq": {maxeval: 100, nlopt.dual_ftol_rel: 1e-10, nlopt.dual_maxeval: 200}
      "nlopt:cobyla": {maxeval: 100}

  # --- other models --------------------------------------------------------------------------
  - name: puma-eightpoint
    model: eightpoint
    model_options: {nonnegative: true}
    objective: rms
  - name: puma-fourpoint
    model: fourpoint
    model_options: {nonnegative: true}
    objective: rms
  - name: puma-cloud
    description: 14 candidate points per link (corners and face centres of the seven-point box)
    model: cloud
    model_options: {points: {file: inputs/puma560_corners_faces.yaml}, nonnegative: true}
    objective: rms
    solver_options:
      nlopt: {maxeval: 200}          # 84 variables: NLopt's own linear algebra dominates
      "nlopt:slsqp": {maxeval: 500}
  - name: puma-counterweight
    description: the links as built plus up to 5 kg of counterweights per link, moments only
    model: counterweight
    model_options: {mounts: {file: inputs/puma560_mounts.yaml}, budget: 5}
    objective: rms
    objective_options: {force_weight: 0, moment_weight: 1}
