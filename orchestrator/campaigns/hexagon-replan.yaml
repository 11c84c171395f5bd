# hexagon-replan — the estimated hexagon with a seventh cubesat as a spare
# (hexagon-assembly-spare.yaml, navigation estimated) and one agent killed
# for good in transit (300 s): after formation.grace_s (60 s) the
# orchestrator re-plans, the spare of least delta-v takes the lost slot and
# docks where the lost one should have; the ring completes whole
# (docs/architecture.md, "Re-planning around an agent that is out").  The
# dispersal assigns the slots anew per seed, so agent 3 is somewhere else in
# the docking tree from seed to seed (at seed 1 the root).  The nominal
# case is the ring with the spare holding its pose.  Without a spare:
# hexagon-replan-nospare.yaml.  The liveliness lease is raised to 10 s so
# that a loaded host does not lose an agent outside the schedule (it
# changes no digest).
name: hexagon-replan
scenario: ../scenarios/hexagon-assembly-spare.yaml
seeds: 20
override: {navigation: estimated, timeouts.liveliness_s: 10}
cases:
  - {name: nominal-spare, faults: []}
  - name: transit-kill-3-spare
    faults: [{t: 300, kind: kill, agent: 3, name: "agent 3 lost for good in transit"}]
