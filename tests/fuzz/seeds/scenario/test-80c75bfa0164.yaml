name: d
seed: 0
duration_s: 1
agents: [{id: 3, pose: [0, 0, 0, 0, 0, 0]}]
