name: dock
seed: 4
duration_s: 300
navigation: truth
agents:
  - {id: 1, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 1}
  - {id: 2, pose: [3, 0, 0, 0, 0, 3.14159], ehs_ports: 3}
  - {id: 5, pose: [0, 3, 0, 0, 0, 0], ehs_ports: 2}
tasks:
  - {t: 0, agent: 1, magnet: {port: 0, current_A: -1.6}}
  - t: 5
    agent: 1
    capture:
      port: 0
      partner: 2
      partner_port: 2
      current_A: 1.6
      timeout_s: 120.5
  - {t: 5, agent: 2, capture: {port: 2, partner: 1}}
  - {t: 200, agent: 1, release: {port: 0}}
  - {t: 200, agent: 2, release: {port: 2, timeout_s: 1e-3}}
  - {t: 210, agent: 5, magnet: {port: 1, current_A: 0.30000000000000004}}
  # just above the cancel current -1.27388...: allowed
  - {t: 210, agent: 5, capture: {port: 1, partner: 2, current_A: -1.2738}}
