# hexagon-replan-nospare — the estimated hexagon (hexagon-assembly-estimated
# .yaml) with one agent killed for good in transit (300 s) and no spare:
# after formation.grace_s (60 s) the orchestrator re-plans on the five
# survivors, which complete the open chain of five (the lost slot and its
# two edges given up); the run is a degraded success, "success (degraded:
# slot S missing)" (docs/scenario.md, "Re-planning").  With a spare:
# hexagon-replan.yaml.
name: hexagon-replan-nospare
scenario: ../scenarios/hexagon-assembly-estimated.yaml
seeds: 20
override: {timeouts.liveliness_s: 10}
cases:
  - name: transit-kill-3
    faults: [{t: 300, kind: kill, agent: 3, name: "agent 3 lost for good in transit"}]
