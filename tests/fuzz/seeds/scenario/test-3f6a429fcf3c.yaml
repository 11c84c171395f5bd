name: e
seed: 3
duration_s: 10
agents: [{id: 9, pose: [0, 0, 0, 0, 0, 0], bus_passive: true, free_drift: true}]
tasks:
  - {agent: 9, ehs: {port: 3, j2_deg: -170, j3_deg: 180, extend_m: 5.026, duration_s: 1e-3}}
  - {agent: 9, ehs: {port: 0, j3_deg: -0.0, duration_s: 0.30000000000000004, tolerance_deg: 0.123456789012345678}}
  - {agent: 9, ehs: {port: 2, extend_m: 0.19, duration_s: 7, controller: mpc}}
