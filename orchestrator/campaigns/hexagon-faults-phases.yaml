# hexagon-faults-phases — the hexagon assembly (hexagon-assembly.yaml, truth
# navigation) under each fault kind at a time where it matters, 10 seeds
# each, beside a nominal case (docs/campaign.md).
#
# The times come from the truth run of seed 1 (telemetry/events.csv): every
# agent transits 0-500 s (formation.transit_s), approaches its station until
# 640 s, deploys its booms 640-790 s; the first captures (the root level:
# agent 3's ports 0 and 2 with agents 5 and 6) come at 793.4 s, the second
# level at 947.3 s, the third at 1100.6 s, the closing edge at 1254.3 s, and
# the formation is complete at 1254.4 s.  So: "transit" faults at 300 s,
# "capture" faults in the deployment and capture window of the root level
# (700-793 s), "latched" faults at 1000 s (the root's two latches and the
# second level's two held).  Seeds 2 and 3 give the same phase times to
# the tenth of a second (the formation's schedule is timed), but the
# dispersal assigns the roles anew: agent 3 is the root of seed 1, a
# root-level partner (its port 2) in seed 2, second level in seed 3.  So a
# fault on agent 3 (or on its port 0) hits a different stage, or nothing,
# from seed to seed: the campaign samples that too.
#
# Sensor faults of the GNSS, gyro, star tracker and vision change nothing
# under truth navigation (the parser refuses them), so those cases run on
# estimated navigation (their own override); the latch switches reach the
# agents under truth too.  (No encoder faults: the parser refuses them, the
# joint states on the wire being the world's.)
name: hexagon-faults-phases
scenario: ../scenarios/hexagon-assembly.yaml
seeds: 10
cases:
  - {name: nominal, faults: []}
  # -- during transit (t = 300 s) --
  - name: transit-kill-3-restart
    faults: [{t: 300, kind: kill, agent: 3, restart_after_s: 30, name: "agent 3 rebooted in transit"}]
  - name: transit-kill-3
    faults: [{t: 300, kind: kill, agent: 3, name: "agent 3 lost in transit"}]
  - name: transit-hang-3
    faults: [{t: 300, kind: hang, agent: 3, duration_s: 20}]
  - name: transit-drop-command-3
    faults: [{t: 300, kind: drop, agent: 3, topic: command, rate: 0.5, duration_s: 60}]
  - name: transit-drop-sensors-3
    faults: [{t: 300, kind: drop, agent: 3, topic: sensors, rate: 0.5, duration_s: 60}]
  - name: transit-drop-status-3
    faults: [{t: 300, kind: drop, agent: 3, topic: status, rate: 0.5, duration_s: 60}]
  - name: transit-delay-command-3
    faults: [{t: 300, kind: delay, agent: 3, topic: command, ticks: 5, duration_s: 60}]
  - name: transit-thruster-x-dead-3
    faults: [{t: 300, kind: actuator, agent: 3, actuator: thruster, axis: x, mode: dead, duration_s: 100}]
  - name: transit-gnss-bias-3
    override: {navigation: estimated}
    faults: [{t: 300, kind: sensor, agent: 3, sensor: gnss, mode: bias, value: [2, 0, 0], duration_s: 100}]
  # -- deployment and capture of the root level (700-793 s) --
  - name: capture-kill-3-restart
    faults: [{t: 791, kind: kill, agent: 3, restart_after_s: 30}]
  - name: capture-hang-5
    faults: [{t: 791, kind: hang, agent: 5, duration_s: 5}]
  - name: capture-delay-sensors-5
    faults: [{t: 780, kind: delay, agent: 5, topic: sensors, ticks: 3, duration_s: 30}]
  - name: capture-j1-dead-3-0
    faults: [{t: 700, kind: actuator, agent: 3, actuator: ehs_j1, port: 0, mode: dead, duration_s: 60}]
  - name: capture-magnet-dead-3-0
    faults: [{t: 780, kind: magnet, agent: 3, port: 0, mode: dead}]
  - name: capture-magnet-weak-3-0
    faults: [{t: 780, kind: magnet, agent: 3, port: 0, mode: weak, value: 0.3}]
  - name: capture-latch-switch-stuck-3-0
    faults: [{t: 780, kind: sensor, agent: 3, sensor: latches, port: 0, mode: stuck, duration_s: 30}]
  - name: capture-vision-noise-5
    override: {navigation: estimated}
    faults: [{t: 760, kind: sensor, agent: 5, sensor: vision, mode: noise, value: 10, duration_s: 60}]
  # -- while latched (t = 1000 s) --
  - name: latched-kill-3-restart
    faults: [{t: 1000, kind: kill, agent: 3, restart_after_s: 30}]
  - name: latched-kill-3
    faults: [{t: 1000, kind: kill, agent: 3}]
  - name: latched-hang-3
    faults: [{t: 1000, kind: hang, agent: 3, duration_s: 30}]
  - name: latched-release-3-0
    faults: [{t: 1000, kind: release, agent: 3, port: 0, inhibit_s: 10}]
  - name: latched-magnet-stuck-on-5-0
    faults: [{t: 1000, kind: magnet, agent: 5, port: 0, mode: stuck_on, duration_s: 60}]
  - name: latched-latch-switch-dropout-3-0
    faults: [{t: 1000, kind: sensor, agent: 3, sensor: latches, port: 0, mode: dropout, duration_s: 60}]
