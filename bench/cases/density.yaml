# The density model's performance targets (issue 13, "Performance"; docs/density.md): the UR5
# with its per-link cylinders (data/robots/ur5.yaml `geometry:`), eq. (28)'s trajectory (1001
# samples), RMS reactions, Ipopt; voxels of 2 cm (about 1 800 variables) and 1 cm (about 14 500).
# Targets: 1 cm under 10 s wall, 1 GB peak RSS, certified to gap 1e-6; 2 cm under 2 s. cfw bench
# reports the solve times; the certificate and the peak RSS come from `cfw run` (docs/density.md):
#   cfw bench bench/cases/density.yaml --jobs 1
description: density model on the UR5's link cylinders at 2 cm and 1 cm voxels
repetitions: 3
solvers: [ipopt]
cases:
  - name: ur5-density-2cm
    robot: ../../data/robots/ur5.yaml
    model: density
    model_options: {resolution: 0.02}
    objective: rms
  - name: ur5-density-1cm
    robot: ../../data/robots/ur5.yaml
    model: density
    model_options: {resolution: 0.01}
    objective: rms
