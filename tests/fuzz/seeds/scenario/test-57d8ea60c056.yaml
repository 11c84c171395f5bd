# every key given
name: full-test_1.0
seed: 18446744073709551615
duration_s: 123.5
physics_hz: 400
control_hz: 20
command_latency_ticks: 0
orbit: {model: cw, altitude_km: 450}
navigation: truth
vehicle:
  bus_mass_kg: 30
  ehs_mass_kg: 2.5
  thrust_max_N: 0.2
  torque_max_Nm: 0.3
  wheel_capacity_Nms: 0.75
  isp_s: 70
  j1_force_limit_N: 40
  joint_torque_limit_Nm: 0.25
timeouts: {startup_s: 30, tick_s: 5.5, liveliness_s: 0.5}
agents:
  - id: 7
    pose: [1, 2, 3, 0.1, -0.2, 0.3]
    velocity: [0.01, -0.02, 3e-3]
    angular_velocity: [0, 0, 1.5E-2]
    ehs_ports: 2
    free_drift: true
  - {id: 2, pose: [-5, 0, 0, 0, 0, 3.14159]}
  - {id: 40, pose: [0, 10, 0, 0, 0, 0], ehs_ports: 0}
tasks:
  - {t: 5, agent: 2, goto: {pose: [0, 0, 0, 0, 0, 0], duration_s: 50}}
  - t: 0
    agent: 7
    goto:
      pose: [25, 25, -10, 0.39269908169872414, -0.78539816339744828, 0.39269908169872414]
      duration_s: 500
      profile: triangular
      tolerance_m: 0.1
      tolerance_rad: 0.02
  - {t: 5, agent: 2, goto: {pose: [1, 1, 1, 0, 0, 0], duration_s: 10, profile: trapezoidal}}
formation: none
faults: []
success: {all_tasks_done: false}
