# honeycomb-24-replan — the two-ring honeycomb on truth navigation
# (honeycomb-24.yaml: 24 cubesats, 30 edges) with one agent killed for good
# in transit (300 s) and no spare: after formation.grace_s (60 s) the
# orchestrator re-plans, the 23 survivors complete the largest connected
# part without the lost slot (the honeycomb is 2-connected: all 23, with
# the 27 or 28 edges that avoid it); a degraded success.  The nominal case
# is honeycomb-24 itself.
name: honeycomb-24-replan
scenario: ../scenarios/honeycomb-24.yaml
seeds: 20
cases:
  - {name: nominal, faults: []}
  - name: transit-kill-5
    faults: [{t: 300, kind: kill, agent: 5, name: "agent 5 lost for good in transit"}]
