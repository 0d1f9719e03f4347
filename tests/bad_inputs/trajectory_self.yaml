type: tasks
tasks:
  - {name: self, trajectory: trajectory_self.yaml}
