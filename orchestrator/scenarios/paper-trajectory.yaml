# paper-trajectory — the source paper's first experiment (section IV
# "Simulation results", subsection "Cubesat trajectory tracking";
# docs/validation.md, "The paper's experiment 1"): one cubesat carrying one
# EHS moves from (0, 0, 0, 0, 0, 0) to (25 m, 25 m, -10 m, pi/8, -pi/4, pi/8)
# in 500 s on a trapezoidal profile, navigation replaced by truth as in the
# paper.  The paper quotes the distance as 36.7523 m; the straight line is
# 36.7423 m. It reports a peak force of 100 mN on Y and impulses of (4.3296,
# 4.3248, 1.7377) N s on X, Y, Z.
name: paper-trajectory
seed: 1
duration_s: 600
physics_hz: 200
control_hz: 10
command_latency_ticks: 1
orbit: none
navigation: truth
agents:
  - {id: 1, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 1}
tasks:
  # pose angles are roll, pitch, yaw in radians (the paper's alpha, beta,
  # gamma): pi/8, -pi/4, pi/8, written out because scenarios take plain
  # numbers only.
  - t: 0
    agent: 1
    goto:
      pose: [25, 25, -10, 0.39269908169872414, -0.78539816339744828, 0.39269908169872414]
      duration_s: 500
      profile: trapezoidal
success: {all_tasks_done: true}
