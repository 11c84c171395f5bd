# honeycomb-54 — the largest formation: 54 cubesats with four EHS
# each, dispersed (from the seed) 20-60 m around the formation centre in a
# 500 km orbit, assemble the three-ring honeycomb of 10 m edges in the
# orbital plane (LVLH xy): 54 slots, 72 edges, the docking tree grown from
# slot 0, then the edges that close its cycles.  Complete when all 72
# latches hold and every edge is within 5 cm of 10 m.  54 agent processes
# and the world share this machine's cores: the real-time factor target is
# 2x (deploy/bench.sh).
#
# physics_hz 100, as hexagon-assembly (whose 100 Hz run deploy/rate-compare.sh
# checks against 1 kHz: docs/validation.md, "Physics rate against 1 kHz"; not
# run at 1 kHz for this one).  timeouts: with 55 processes on two cores a 1 s
# liveliness lease can lapse while the machine is loaded (an agent lost for a
# tick changes the result); 10 s still finds a dead agent.
name: honeycomb-54
seed: 1
duration_s: 6000
physics_hz: 100
control_hz: 10
orbit: {model: cw, altitude_km: 500}
navigation: truth
timeouts: {startup_s: 180, tick_s: 30, liveliness_s: 10}
dispersal: {min_m: 20, max_m: 60}
formation: {kind: honeycomb, rings: 3, spacing_m: 10, plane: xy, centre: [0, 0, 0], transit_s: 500}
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
  - {id: 25, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 4}
  - {id: 26, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 4}
  - {id: 27, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 4}
  - {id: 28, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 4}
  - {id: 29, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 4}
  - {id: 30, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 4}
  - {id: 31, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 4}
  - {id: 32, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 4}
  - {id: 33, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 4}
  - {id: 34, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 4}
  - {id: 35, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 4}
  - {id: 36, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 4}
  - {id: 37, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 4}
  - {id: 38, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 4}
  - {id: 39, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 4}
  - {id: 40, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 4}
  - {id: 41, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 4}
  - {id: 42, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 4}
  - {id: 43, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 4}
  - {id: 44, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 4}
  - {id: 45, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 4}
  - {id: 46, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 4}
  - {id: 47, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 4}
  - {id: 48, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 4}
  - {id: 49, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 4}
  - {id: 50, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 4}
  - {id: 51, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 4}
  - {id: 52, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 4}
  - {id: 53, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 4}
  - {id: 54, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 4}
success: {all_tasks_done: true}
