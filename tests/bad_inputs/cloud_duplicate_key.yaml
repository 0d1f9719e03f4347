links:
  - points: [[0, 0, 0]]
    points: [[1, 0, 0]]
