# honeycomb-24-estimated — honeycomb-24.yaml flown on the agents' own
# sensors and each other's broadcasts, as hexagon-assembly-estimated.yaml
# flies the ring (its comment says what changes).
name: honeycomb-24-estimated
seed: 1
duration_s: 4000
physics_hz: 100
control_hz: 10
orbit: {model: cw, altitude_km: 500}
navigation: estimated
timeouts: {startup_s: 120, tick_s: 30, liveliness_s: 10}
dispersal: {min_m: 15, max_m: 40}
formation: {kind: honeycomb, rings: 2, spacing_m: 10, plane: xy, centre: [0, 0, 0], transit_s: 500}
agents:
  - {id: 1, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 4}
  - {id: 2, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 4}
  - {id: 3, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 4}
  - {id: 4, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 4}
  - {id: 5, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 4}
  - {id: 6, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 4}
  - {id: 7, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 4}
  - {id: 8, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 4}
  - {id: 9, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 4}
  - {id: 10, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 4}
  - {id: 11, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 4}
  - {id: 12, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 4}
  - {id: 13, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 4}
  - {id: 14, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 4}
  - {id: 15, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 4}
  - {id: 16, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 4}
  - {id: 17, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 4}
  - {id: 18, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 4}
  - {id: 19, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 4}
  - {id: 20, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 4}
  - {id: 21, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 4}
  - {id: 22, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 4}
  - {id: 23, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 4}
  - {id: 24, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 4}
success: {all_tasks_done: true}
