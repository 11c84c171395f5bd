# honeycomb-24 — the larger formation: 24 cubesats with four EHS each,
# dispersed (from the seed) 15-40 m around the formation centre in a 500 km
# orbit, assemble the two-ring honeycomb of 10 m edges in the orbital plane
# (LVLH xy): 24 slots, 30 edges (the formation planner's lattice: inner
# vertices use three ports, boundary ones two, +x-face ports to -x-face
# ports), the docking tree grown from slot 0, then the edges that close its
# cycles.  Complete when all 30 latches hold and every edge is within 5 cm
# of 10 m.  24 agent processes and the world share this machine's cores:
# the real-time factor target is 10x (deploy/bench.sh).
#
# physics_hz 100, as hexagon-assembly (whose 100 Hz run deploy/rate-compare.sh
# checks against 1 kHz: docs/validation.md, "Physics rate against 1 kHz"; not
# run at 1 kHz for this one).  timeouts: with 25 processes on two cores a 1 s
# liveliness lease can lapse while the machine is loaded (an agent lost for a
# tick changes the result); 10 s still finds a dead agent.
name: honeycomb-24
seed: 1
duration_s: 4000
physics_hz: 100
control_hz: 10
orbit: {model: cw, altitude_km: 500}
navigation: truth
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
