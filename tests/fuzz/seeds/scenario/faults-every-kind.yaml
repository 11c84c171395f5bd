name: faults
seed: 3
duration_s: 100
navigation: estimated
agents:
  - {id: 1, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 2}
  - {id: 2, pose: [3, 0, 0, 0, 0, 0], ehs_ports: 2}
faults:
  - {t: 10, kind: kill, agent: 1, restart_after_s: 5, name: "kill one"}
  - {t: 20, kind: hang, agent: 2, duration_s: 3}
  - {t: 30, kind: drop, agent: 1, topic: sensors, rate: 0.5, duration_s: 4}
  - {t: 31, kind: delay, agent: 2, topic: command, ticks: 3, duration_s: 2}
  - {t: 40, kind: sensor, agent: 1, sensor: gnss, mode: bias, value: [0.5, -0.2, 0.1], duration_s: 10}
  - {t: 41, kind: sensor, agent: 2, sensor: latches, port: 1, mode: stuck}
  - {t: 50, kind: actuator, agent: 1, actuator: thruster, axis: y, mode: dead, duration_s: 5}
  - {t: 51, kind: actuator, agent: 2, actuator: ehs_j2, port: 0, mode: stuck, value: 0.1}
  - {t: 60, kind: magnet, agent: 1, port: 1, mode: weak, value: 0.5}
  - {t: 70, kind: release, agent: 2, port: 0, inhibit_s: 4}
