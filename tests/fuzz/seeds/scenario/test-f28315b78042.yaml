name: f
seed: 3
duration_s: 100
navigation: truth
formation: {kind: hexagon-ring, spacing_m: 9.5, plane: yz, centre: [1, 2, 3]}
dispersal: {min_m: 15, max_m: 40}
sensors:
  gnss: {sigma_r_m: 0.3, period_s: 2}
  vision: {range_max_m: 12, max_targets: 8}
agents:
  - {id: 1, pose: [0, 0, 0, 0, 0, 0]}
  - {id: 2, pose: [0, 0, 0, 0, 0, 0]}
  - {id: 3, pose: [0, 0, 0, 0, 0, 0]}
