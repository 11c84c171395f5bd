name: r
seed: 1
duration_s: 100
agents:
  - {id: 1, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 4}
  - {id: 2, pose: [5, 0, 0, 0, 0, 0], ehs_ports: 4}
tasks:
  - {t: 0, agent: 1, slot: {pose: [1, 2, 3, 0, 0, 0.5], transit_s: 300, approach_dir: [0, 1, 0], root: true}}
  - {t: 0, agent: 1, dock: {port: 0, partner: 2, partner_port: 2, type: tree-parent, j2_deg: 10, extend_m: 2.0, deploy_s: 100}}
  - {t: 0, agent: 2, slot: {pose: [4, 2, 3, 0, 0, 0], transit_s: 300, keep: true, undock_t: 900}}
  - {t: 0, agent: 2, dock: {port: 2, partner: 1, partner_port: 0, type: tree-child, j2_deg: -10, extend_m: 2.0, deploy_s: 100, timeout_s: 80}}
