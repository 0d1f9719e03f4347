type: tasks
tasks:
  - {name: a, trajectory: trajectory_unknown_field.yaml, weight: -1}
