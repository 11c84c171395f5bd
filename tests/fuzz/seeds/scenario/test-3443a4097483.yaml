agents:
  - {id: 1, pose: [0, 0, x, 0, 0, 0]}
