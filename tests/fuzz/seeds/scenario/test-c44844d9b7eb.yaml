agents:
  - {id: 1, pose: [0, 0, 0, 0, 0, 0], bus_passive: 3}
