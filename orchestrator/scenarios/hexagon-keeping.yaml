# hexagon-keeping — formation keeping, the EHS case: hexagon-assembly, then
# one orbit (5676 s at 500 km) of formation keeping with the ring latched:
# once the structure is complete every cubesat holds its attitude and the
# thrusters only hold the structure's centre of mass (guid.h keep,
# ctrl.h ctrl_keep_accel) -- the latches hold the shape.  Compared by
# deploy/keeping.sh with hexagon-unlatched-keeping.yaml (the same slots
# held by thrusters alone).  Runs to duration_s (no early success).
name: hexagon-keeping
seed: 1
duration_s: 7300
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
success: {all_tasks_done: false}
