# hexagon-assembly — the formation assembly: six cubesats with four EHS each,
# dispersed (from the seed) 15-40 m around the formation centre in a 500 km
# orbit, fly (each on its motion planner's plans, around the others) to the
# slots of a hexagonal ring of 10 m sides in the orbital plane (LVLH xy)
# that the orchestrator's formation planner assigns them (optimal on the CW
# two-impulse delta-v), deploy their booms toward their neighbours (+x-face
# ports to -x-face ports: the magnets' polarity) and capture, their
# guidance growing the structure from the docking tree's root level by
# level, the edge that closes the ring last.  The formation is complete
# when all six latches hold and every edge is within 5 cm of 10 m; the run
# ends there (success: all tasks done).
name: hexagon-assembly
seed: 1
duration_s: 2500
physics_hz: 100
control_hz: 10
orbit: {model: cw, altitude_km: 500}
navigation: truth
dispersal: {min_m: 15, max_m: 40}
formation: {kind: hexagon-ring, spacing_m: 10, plane: xy, centre: [0, 0, 0], transit_s: 500}
agents:
  - {id: 1, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 4}
  - {id: 2, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 4}
  - {id: 3, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 4}
  - {id: 4, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 4}
  - {id: 5, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 4}
  - {id: 6, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 4}
success: {all_tasks_done: true}
