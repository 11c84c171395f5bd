# hexagon-assembly-spare — the hexagon assembly (hexagon-assembly.yaml) with
# a seventh cubesat, agent 7, as a spare (formation.spares): it starts
# without a slot, dispersed with the others, and holds its pose.  The six
# others get the same slots as in hexagon-assembly (the dispersal draws the
# agents in order, so their start positions are the same, and the spare
# takes no part in the assignment).  When an agent is out for grace_s
# (default 60 s: lost, or killed for good by a scheduled fault), the
# orchestrator re-plans the formation: the able spare of least delta-v
# takes the slot and docks where the lost one should have
# (docs/architecture.md, "Re-planning around an agent that is out").  The
# run with no fault is the nominal ring with the spare holding its pose;
# the campaigns and the system tests add a kill for good.
name: hexagon-assembly-spare
seed: 1
duration_s: 2500
physics_hz: 100
control_hz: 10
orbit: {model: cw, altitude_km: 500}
navigation: truth
dispersal: {min_m: 15, max_m: 40}
formation: {kind: hexagon-ring, spacing_m: 10, plane: xy, centre: [0, 0, 0], transit_s: 500, spares: [7]}
agents:
  - {id: 1, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 4}
  - {id: 2, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 4}
  - {id: 3, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 4}
  - {id: 4, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 4}
  - {id: 5, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 4}
  - {id: 6, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 4}
  - {id: 7, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 4}
success: {all_tasks_done: true}
