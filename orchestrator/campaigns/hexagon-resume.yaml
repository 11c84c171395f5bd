# hexagon-resume — the hexagon assembly (hexagon-assembly.yaml, truth
# navigation) with agent 3 killed and restarted 30 s later in each phase of
# its role: in transit (300 s), deploying and capturing with the root level
# (791 s), latched (1000 s); the phase times are those of
# hexagon-faults-phases.yaml's comment.  The restarted agent rebuilds its
# role from what it measures (docs/guidance.md, "Resuming after a
# restart").  The dispersal assigns the roles anew per seed, so agent 3 is
# at a different place in the docking tree from seed to seed.  duration_s
# is cut to 1700 s (1.35x the nominal completion), as in hexagon-faults.
# The liveliness lease is raised to 10 s so that a loaded host does not
# lose an agent outside the schedule (it changes no digest).
name: hexagon-resume
scenario: ../scenarios/hexagon-assembly.yaml
seeds: 5
override: {duration_s: 1700, timeouts.liveliness_s: 10}
cases:
  - name: transit-kill-3-restart
    faults: [{t: 300, kind: kill, agent: 3, restart_after_s: 30, name: "agent 3 rebooted in transit"}]
  - name: capture-kill-3-restart
    faults: [{t: 791, kind: kill, agent: 3, restart_after_s: 30, name: "agent 3 rebooted capturing"}]
  - name: latched-kill-3-restart
    faults: [{t: 1000, kind: kill, agent: 3, restart_after_s: 30, name: "agent 3 rebooted while latched"}]
