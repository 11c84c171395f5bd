name: ehs
seed: 2
duration_s: 400
navigation: truth
agents:
  - {id: 1, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 1}
  - {id: 2, pose: [3, 0, 0, 0, 0, 0], ehs_ports: 4, bus_passive: true}
tasks:
  # a deployment within the EHS limits
  - {t: 0, agent: 1, ehs: {port: 0, j2_deg: 135, extend_m: 4.5, duration_s: 120}}
  - t: 10
    agent: 2
    ehs:
      port: 3
      j2_deg: -45.5
      j3_deg: 90
      extend_m: 2.25
      duration_s: 30
      controller: mpc
      tolerance_m: 0.01
      tolerance_deg: 0.25
  - {t: 50, agent: 2, ehs: {port: 1, j3_deg: -180, duration_s: 5, controller: pid}}
  - {t: 60, agent: 2, goto: {pose: [3, 1, 0, 0, 0, 0], duration_s: 20}}
  - {t: 90, agent: 1, ehs: {port: 0, extend_m: 0.19, j2_deg: 170, duration_s: 100, controller: gain-scheduled}}
  - {t: 200, agent: 1, ehs: {port: 0, extend_m: 5.026, duration_s: 1}}
