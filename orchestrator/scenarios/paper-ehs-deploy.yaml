# paper-ehs-deploy — the source paper's second experiment (section IV
# "Simulation results", subsection IV-B "Extensible Hook System Deployment";
# docs/validation.md, "The paper's experiment 2"): one cubesat carrying one
# EHS holds its initial pose (it has no goto task, so its bus controller keeps
# (0, 0, 0, 0, 0, 0)) while the EHS is rotated 135 degrees on J2 and deployed
# to 4.5 m.  The paper reports holding forces of at most 5.527 mN on X and Y
# and 2.942 mN on Z, impulses of (40, 6.8, 39.9) mN s, holding torques of
# (-7.553, 5.806, 0.1389) mN m, and a peak J2 torque of 194.1 mN m.
name: paper-ehs-deploy
seed: 1
duration_s: 300
physics_hz: 200
control_hz: 10
command_latency_ticks: 1
orbit: none
navigation: truth
# The paper's own run limited the J1 actuator at 40 N (section IV-B), not
# the 20 N of its Table I.
vehicle: {j1_force_limit_N: 40}
agents:
  - {id: 1, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 1}
tasks:
  # Absolute joint targets of port 0, reached together on trapezoidal
  # profiles.  The paper gives no duration for the motion; 120 s is ours:
  # slow enough that the J2 torque and the bus holding effort stay well
  # inside their limits; see docs/validation.md.
  - t: 0
    agent: 1
    ehs:
      port: 0
      j2_deg: 135
      j3_deg: 0
      extend_m: 4.5
      duration_s: 120
      controller: gain-scheduled
success: {all_tasks_done: true}
