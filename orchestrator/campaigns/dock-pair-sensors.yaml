# dock-pair-sensors — the dock pair on estimated navigation
# (dock-pair-estimated.yaml) under sensor faults, 10 seeds each, beside a
# nominal case (docs/campaign.md).
#
# The times come from the run of seed 1 (telemetry/events.csv): both booms
# deploy 0-150 s (navigation in the vision tier from 0.1 s), the capture
# tier from 151.7 s, the capture at 152.1 s, latched until the undock at
# 340.1 s, retraction 380-500 s, cubesat 1's goto 520-670 s (run end
# 670.1 s).  So: faults in the approach (100-150 s), across the capture
# (140-200 s), in the latched hold (200-340 s) and over the final goto.
name: dock-pair-sensors
scenario: ../scenarios/dock-pair-estimated.yaml
seeds: 10
cases:
  - {name: nominal, faults: []}
  - name: gnss-bias-1-goto
    faults: [{t: 400, kind: sensor, agent: 1, sensor: gnss, mode: bias, value: [1, 0, 0]}]
  - name: gnss-dropout-1
    faults: [{t: 100, kind: sensor, agent: 1, sensor: gnss, mode: dropout, duration_s: 200}]
  - name: gnss-noise-2
    faults: [{t: 100, kind: sensor, agent: 2, sensor: gnss, mode: noise, value: 5, duration_s: 200}]
  - name: star-tracker-dropout-1-capture
    faults: [{t: 120, kind: sensor, agent: 1, sensor: star_tracker, mode: dropout, duration_s: 100}]
  - name: star-tracker-bias-2
    faults: [{t: 100, kind: sensor, agent: 2, sensor: star_tracker, mode: bias, value: [0.01, 0, 0], duration_s: 200}]
  - name: vision-noise-1-approach
    faults: [{t: 100, kind: sensor, agent: 1, sensor: vision, mode: noise, value: 10, duration_s: 100}]
  - name: vision-bias-1-approach
    faults: [{t: 100, kind: sensor, agent: 1, sensor: vision, mode: bias, value: [0, 0.02, 0], duration_s: 100}]
  - name: vision-dropout-2-capture
    faults: [{t: 140, kind: sensor, agent: 2, sensor: vision, mode: dropout, duration_s: 30}]
  - name: gyro-stuck-1-capture
    faults: [{t: 145, kind: sensor, agent: 1, sensor: gyro, mode: stuck, duration_s: 20}]
  - name: gyro-bias-2
    faults: [{t: 100, kind: sensor, agent: 2, sensor: gyro, mode: bias, value: [0, 0, 1e-4], duration_s: 200}]
  - name: latches-stuck-1-capture
    faults: [{t: 140, kind: sensor, agent: 1, sensor: latches, port: 0, mode: stuck, duration_s: 40}]
  - name: latches-dropout-2-capture
    faults: [{t: 150, kind: sensor, agent: 2, sensor: latches, port: 2, mode: dropout, duration_s: 60}]
  - name: magnetometer-noise-1-latched
    faults: [{t: 200, kind: sensor, agent: 1, sensor: magnetometer, mode: noise, value: 10, duration_s: 100}]
