agents:
  - {id: 1, pose: [0, 0, 0, 0, 0, 0], free_drift: yes}
