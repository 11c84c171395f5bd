# hexagon-assembly-estimated — hexagon-assembly.yaml flown on the agents'
# own sensors (model/sensors/sensors.h: relative GNSS 0.5 m / 0.05 m/s at
# 1 Hz, gyro, star tracker, LED vision 1 cm (r / 5 m)^2 within 15 m and a
# 60 deg cone from the face and end-effector cameras, latch switches, joint
# encoders) and on each other's AgentStatus broadcasts, never on truth
# (agents/nav/nav.h): relative GNSS far out, vision of the neighbours close
# in, the capture pseudo-measurement once latched (docs/physics.md,
# "Navigation with partners"). The guidance's station and capture tests
# take the estimate's covariance (docs/guidance.md, "The mode machine").
# Otherwise the same: six cubesats dispersed 15-40 m, a ring of 10 m sides.
name: hexagon-assembly-estimated
seed: 1
duration_s: 2500
physics_hz: 100
control_hz: 10
orbit: {model: cw, altitude_km: 500}
navigation: estimated
dispersal: {min_m: 15, max_m: 40}
formation: {kind: hexagon-ring, spacing_m: 10, plane: xy, centre: [0, 0, 0], transit_s: 500}
agents:
  - {id: 1, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 4}
  - {id: 2, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 4}
  - {id: 3, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 4}
  - {id: 4, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 4}
  - {id: 5, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 4}
  - {id: 6, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 4}
success: {all_tasks_done: true}
