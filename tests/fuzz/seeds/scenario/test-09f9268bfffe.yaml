agents:
  - &a {id: 1, pose: [0, 0, 0, 0, 0, 0]}
  - {<<: *a, id: 2}
