agents:
  - {id: 1, pose: [0, 0, 0, 0, 0, 0]}
  - {id: 5, pose: [1, 0, 0, 0, 0, 0], ehs_ports: 0}
tasks:
  - {t: 0, agent: 1, ehs: {port: 3, j3_deg: 10, duration_s: 1}}
  - {t: 0, agent: 5, ehs: {port: 0, j3_deg: 10, duration_s: 1}}
