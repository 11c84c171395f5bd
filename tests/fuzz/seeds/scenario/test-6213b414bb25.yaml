agents:
  - {id: 1, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 5}
