agents:
  - {id: 1, pose: [0, 0, 0, 0, 0, 0]}
  - {id: 2, pose: [0, 0, 0, 0, 0, 0]}
tasks:
  - {t: 10, agent: 1, goto: {pose: [0, 0, 0, 0, 0, 0], duration_s: 1}}
  - {t: 5, agent: 2, goto: {pose: [0, 0, 0, 0, 0, 0], duration_s: 1}}
  - {t: 9.5, agent: 1, goto: {pose: [0, 0, 0, 0, 0, 0], duration_s: 1}}
