agents:
  - {id: 1, pose: [0, 0, 0, 0, 0, 0]}
  - id: 2
    pose: [1, 2, 3, 4, 5]
