ï»¿name: bom
seed: 1
duration_s: 1
agents: [{id: 1, pose: [0,0,0,0,0,0]}]
