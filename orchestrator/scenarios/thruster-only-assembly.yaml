# thruster-only-assembly — the comparison case of the propellant study
# (docs/validation.md, "Propellant: EHS-assisted against thruster-only
# assembly"): the same dispersed cubesats (same seed, same dispersal, same
# optimal assignment) as hexagon-assembly.yaml fly with their booms folded to
# the same ring drawn in to (nearly) bus-to-bus contact -- 1.0 m spacing, the
# closest the folded cubesats hold without touching (at 0.75 m two neighbours'
# folded EHS boxes touched) -- by thrusters alone.  deploy/propellant.sh
# compares the two.
name: thruster-only-assembly
seed: 1
duration_s: 700
physics_hz: 100
control_hz: 10
orbit: {model: cw, altitude_km: 500}
navigation: truth
dispersal: {min_m: 15, max_m: 40}
formation: {kind: hexagon-ring, spacing_m: 10, plane: xy, centre: [0, 0, 0], transit_s: 500, thruster_only: true}
agents:
  - {id: 1, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 4}
  - {id: 2, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 4}
  - {id: 3, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 4}
  - {id: 4, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 4}
  - {id: 5, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 4}
  - {id: 6, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 4}
success: {all_tasks_done: true}
