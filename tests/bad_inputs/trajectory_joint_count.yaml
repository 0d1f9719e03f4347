type: quintic
samples: 11
joints:
  - {end: 90}
  - {end: 45}
