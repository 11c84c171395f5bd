agents:
  - {id: 1, pose: [0, 0, .nan, 0, 0, 0]}
