agents:
  - {id: 1, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 0}
tasks:
  - {t: 0, agent: 1, release: {port: 0}}
