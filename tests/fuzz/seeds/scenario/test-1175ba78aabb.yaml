agents:
  - {id: 1, pose: {x: 1}}
