agents:
  - {id: 1, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 1}
tasks:
  - t: 0
    agent: 1
    ehs: {port: 2, j2_deg: 135, duration_s: 120}
