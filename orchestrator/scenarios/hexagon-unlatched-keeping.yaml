# hexagon-unlatched-keeping — formation keeping, the thruster case: the
# cubesats of hexagon-assembly (same seed, dispersal and assignment) fly to
# the same 10 m hexagon with their booms folded (thruster_only with
# contact_m = spacing_m: no docks) and hold their slots on thrusters for
# one orbit (5676 s at 500 km) -- the CW tides pull every slot off except
# the along-track ones.  Compared by deploy/keeping.sh with
# hexagon-keeping.yaml.  Runs to duration_s (no early success).
name: hexagon-unlatched-keeping
seed: 1
duration_s: 6500
physics_hz: 100
control_hz: 10
orbit: {model: cw, altitude_km: 500}
navigation: truth
dispersal: {min_m: 15, max_m: 40}
formation: {kind: hexagon-ring, spacing_m: 10, plane: xy, centre: [0, 0, 0], transit_s: 500, thruster_only: true, contact_m: 10}
agents:
  - {id: 1, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 4}
  - {id: 2, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 4}
  - {id: 3, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 4}
  - {id: 4, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 4}
  - {id: 5, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 4}
  - {id: 6, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 4}
success: {all_tasks_done: false}
