layouts:
  - {name: a, tags1: [[0.2, 0], [-0.2, 0]]}
  - {name: a, tags1: [[0, 0.2]], tags1: [[1, 1]]}
