agents:
  - {id: 0, pose: [0, 0, 0, 0, 0, 0]}
