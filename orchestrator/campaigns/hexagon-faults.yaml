# hexagon-faults — the hexagon assembly (hexagon-assembly.yaml, truth
# navigation) under each fault kind once, at a time where it matters, 10
# seeds each, beside a nominal case (docs/campaign.md).  The same kinds at
# every phase (transit, capture, latched; 24 cases): hexagon-faults-phases.yaml,
# whose comment has the phase times of the truth runs (transit 0-500 s,
# deployment 640-790 s, the root level's captures at 793.4 s, the closing
# edge at 1254.3 s, complete at 1254.4 s for seeds 1-3).
#
# duration_s is cut to 1700 s (1.35x the nominal completion): a run that has
# not completed by then will not (a partner of an agent killed for good waits
# for it), and the campaign's time stays bounded (about 35 min at --jobs 2 on
# two cores).  The dispersal assigns the roles anew per seed, so a fault on
# agent 3 (or its port 0) hits a different stage from seed to seed.
name: hexagon-faults
scenario: ../scenarios/hexagon-assembly.yaml
seeds: 10
override: {duration_s: 1700}
cases:
  - {name: nominal, faults: []}
  - name: transit-kill-3-restart
    faults: [{t: 300, kind: kill, agent: 3, restart_after_s: 30, name: "agent 3 rebooted in transit"}]
  - name: latched-kill-3
    faults: [{t: 1000, kind: kill, agent: 3, name: "agent 3 lost while latched"}]
  - name: capture-hang-5
    faults: [{t: 791, kind: hang, agent: 5, duration_s: 5}]
  - name: transit-drop-command-3
    faults: [{t: 300, kind: drop, agent: 3, topic: command, rate: 0.5, duration_s: 60}]
  - name: capture-delay-sensors-5
    faults: [{t: 780, kind: delay, agent: 5, topic: sensors, ticks: 3, duration_s: 30}]
  - name: transit-gnss-bias-3
    override: {navigation: estimated}
    faults: [{t: 300, kind: sensor, agent: 3, sensor: gnss, mode: bias, value: [2, 0, 0], duration_s: 100}]
  - name: transit-thruster-x-dead-3
    faults: [{t: 300, kind: actuator, agent: 3, actuator: thruster, axis: x, mode: dead, duration_s: 100}]
  - name: capture-magnet-dead-3-0
    faults: [{t: 780, kind: magnet, agent: 3, port: 0, mode: dead}]
  - name: latched-release-3-0
    faults: [{t: 1000, kind: release, agent: 3, port: 0, inhibit_s: 10}]
