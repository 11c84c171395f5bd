name: faults-block
seed: 1
duration_s: 60
agents:
  - {id: 1, pose: [0, 0, 0, 0, 0, 0]}
faults:
  - t: 5
    kind: sensor
    agent: 1
    sensor: gyro
    mode: noise
    value: 2
    duration_s: 10
  - t: 20
    kind: actuator
    agent: 1
    actuator: wheel
    axis: z
    mode: stuck
    value: 0.001
