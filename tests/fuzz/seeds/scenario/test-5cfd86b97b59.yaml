name: d
seed: 0
duration_s: 1
orbit: {model: cw}
success: {}
agents: [{id: 3, pose: [0, 0, 0, 0, 0, 0]}]
tasks: [{agent: 3, goto: {pose: [1, 0, 0, 0, 0, 0], duration_s: 2}}]
