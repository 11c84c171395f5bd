#!/usr/bin/env bash
# system.sh CASE — multi-process tests of world, agents and orchestrator.
#                 system.sh --list prints "case timeout_s" for CMake
# Environment: BIN (built executables), DOMAIN (this test's DDS domain),
# SCENARIOS (the shipped scenarios directory).

run_ok() { # run_ok SCENARIO OUT: a spawned run that must succeed (else its reason)
  "$SD" run "$1" --out "$2" --domain "$DOMAIN" --quiet > /dev/null
  local got=$?
  [ "$got" -eq 0 ] || fail "$2: exited $got, reason: $(summary .reason "$2" 2> /dev/null || echo 'no summary')"
  [ "$(summary .completed "$2")" = true ] || fail "$2: not completed"
  [ "$(summary .reason "$2")" = success ] || fail "$2: reason $(summary .reason "$2")"
}

# The shipped scenarios' state digests at their own seeds.  A change of any
# is a change of behaviour: made on purpose, in its own commit, and named.
# The values and the commit that set them: docs/validation.md, "Reference
# digests".
declare -A golden_digest=([paper-trajectory]=c74eb5bc8c2c80a5 [paper-ehs-deploy]=d5be1a8277a4259d
  [dock-pair]=82af238db46737de [hexagon-assembly]=747970097eb160c3 [honeycomb-24]=d0e286aa5164c9b3
  [hexagon-assembly-estimated]=c8c96fb4d31a8562)
expect_digest() { # expect_digest SCENARIO_NAME RUN_DIR
  local d; d=$(summary .state_digest "$2")
  [ "$d" = "${golden_digest[$1]}" ] || fail "$1: state digest $d, expected ${golden_digest[$1]}"
}

# Start world and agents by hand for a --no-spawn run (so tests can kill,
# restart or replace agents).  Agent ids in $@; "test:K:ARGS" starts the
# scripted test_agent instead.
start_processes() {
  "$BIN/swarmdock-world" --domain "$DOMAIN" 2>> "$WORK/world.log" &
  WORLD=$!; PIDS+=("$WORLD")
  for a in "$@"; do
    case $a in
      test:*) IFS=: read -r _ id args <<< "$a"
              # shellcheck disable=SC2086
              "$BIN/test_agent" --id "$id" --domain "$DOMAIN" $args 2>> "$WORK/agents.log" & ;;
      *)      "$BIN/swarmdock-agent" --id "$a" --domain "$DOMAIN" 2>> "$WORK/agents.log" & ;;
    esac
    PIDS+=("$!"); eval "AGENT_$(echo "$a" | tr -c '0-9\n' _ | cut -c1-12)=$!"
  done
}

case_one_agent() {
  run_ok "$(scenario one 1 40)" "$WORK/r"
  [ "$(summary .ticks "$WORK/r")" -gt 100 ] || fail "too few ticks"
  [ "$(count_events agent_joined "$WORK/r")" -eq 1 ] || fail "agent_joined count"
  # one Truth row per tick and agent, nothing lost or duplicated
  local rows; rows=$(($(wc -l < "$WORK/r/telemetry/truth.csv") - 1))
  [ "$rows" -eq $(($(summary .ticks "$WORK/r") + 1)) ] || fail "truth rows $rows"
  # the build block: the identity --version prints, the host, the scenario's SHA-256
  local id; id=$({ echo "version=$("$SD" --version | head -1 | cut -d' ' -f2)"
                   "$SD" --version | tail -n +2 | awk '$1 != "flags_text" { print $1 "=" $2 }'; } | paste -sd' ')
  [ "$(summary .build.id "$WORK/r")" = "$id" ] || fail "build.id $(summary .build.id "$WORK/r"), --version $id"
  [ "$(summary .build.commit "$WORK/r")" = "$("$SD" --version | awk '$1 == "commit" { print $2 }')" ] || fail "build.commit"
  [ "$(summary .build.host "$WORK/r")" = "$(uname -n)" ] || fail "build.host $(summary .build.host "$WORK/r")"
  [ "$(summary .build.cores "$WORK/r")" -ge 1 ] || fail "build.cores"
  [ "$(summary .build.scenario_sha256 "$WORK/r")" = "$(sha256sum < "$WORK/r/scenario.yaml" | cut -d' ' -f1)" ] ||
    fail "build.scenario_sha256 is not scenario.yaml's"
  for f in summary.json scenario.yaml log.txt telemetry/truth.csv telemetry/actuators.csv \
           telemetry/events.csv plots/forces.png plots/torques.png plots/trajectory.png; do
    [ -s "$WORK/r/$f" ] || fail "missing output $f"
  done
  # --no-plots: the same outputs without figures
  expect_exit 0 "$SD" run "$(scenario one 1 40)" --out "$WORK/np" --domain "$DOMAIN" --quiet --no-plots > /dev/null
  [ -s "$WORK/np/summary.json" ] && [ -s "$WORK/np/telemetry/truth.csv" ] || fail "--no-plots: outputs missing"
  ls "$WORK/np/plots/"*.png > /dev/null 2>&1 && fail "--no-plots drew figures"
  return 0
}

case_six_agents() {
  run_ok "$(scenario six 6 40)" "$WORK/r"
  [ "$(count_events agent_joined "$WORK/r")" -eq 6 ] || fail "agent_joined count"
  [ "$(count_events task_done "$WORK/r")" -eq 6 ] || fail "task_done count"
  local rows; rows=$(($(wc -l < "$WORK/r/telemetry/truth.csv") - 1))
  [ "$rows" -eq $((6 * ($(summary .ticks "$WORK/r") + 1))) ] || fail "truth rows $rows"
  for i in 1 2 3 4 5 6; do
    local e; e=$(jq ".agents[] | select(.id == $i) | .final_position_error_m" "$WORK/r/summary.json")
    awk -v e="$e" 'BEGIN { exit !(e < 0.05) }' || fail "agent $i final error $e"
  done
}

digest_twice() { # digest_twice LATENCY
  local f; f=$(scenario "det$1" 3 40 "$1")
  run_ok "$f" "$WORK/a"
  run_ok "$f" "$WORK/b"
  local da db; da=$(summary .state_digest "$WORK/a"); db=$(summary .state_digest "$WORK/b")
  [ "$da" = "$db" ] || fail "digests differ: $da vs $db"
  [ "$(summary .command_latency_ticks "$WORK/a")" -eq "$1" ] || fail "latency not applied"
  cmp -s "$WORK/a/telemetry/truth.csv" "$WORK/b/telemetry/truth.csv" || fail "truth.csv differs"
  cmp -s "$WORK/a/telemetry/events.csv" "$WORK/b/telemetry/events.csv" || fail "events.csv differs"
  echo "digest $da (latency $1)"
}
case_digest_latency0() { digest_twice 0; }
case_digest_latency1() {
  digest_twice 1
  # the latency changes the dynamics: a different digest than latency 0
  run_ok "$(scenario det0 3 40 0)" "$WORK/c"
  [ "$(summary .state_digest "$WORK/c")" != "$(summary .state_digest "$WORK/a")" ] ||
    fail "latency 0 and 1 give the same digest"
}

# A paced lockstep run (a test agent sleeps 1 ms per tick) with agents 1, 2.
paced_run() { # paced_run DURATION [NAV]: starts the orchestrator in the background
  local f; f=$(scenario paced 2 "$1")
  [ -n "${2:-}" ] && sed -i "s/^navigation: truth/navigation: $2/" "$f"
  # agent 3 has no task: the run lasts duration_s, paced by agent 3
  sed -i '/^tasks:/,$d' "$f"; echo "  - {id: 3, pose: [0, 5, 0, 0, 0, 0], ehs_ports: 0}" >> "$f"
  "$SD" run "$f" --no-spawn --out "$WORK/r" --domain "$DOMAIN" --quiet > /dev/null &
  ORCH=$!
  start_processes 1 2 "test:3:--sleep-ms 1"
}

case_agent_killed() {
  paced_run 400          # 4000 ticks, >= 4 s of wall time
  sleep 1.5
  kill -9 "$AGENT_2"
  wait "$ORCH"; local code=$?
  [ "$code" -eq 1 ] || fail "orchestrator exited $code, expected 1"
  wait "$WORLD" || fail "world exited $?"
  [ "$(count_events agent_lost "$WORK/r" 2)" -eq 1 ] || fail "agent 2 not declared lost once"
  [ "$(count_events agent_lost "$WORK/r" 1)" -eq 0 ] || fail "agent 1 declared lost"
  [ "$(count_events agent_rejoined "$WORK/r")" -eq 0 ] || fail "a dead agent rejoined"
  [ "$(summary .reason "$WORK/r")" = "agent 2 lost" ] || fail "reason $(summary .reason "$WORK/r")"
  [ "$(summary .sim_time_s "$WORK/r")" = 400 ] || fail "world did not run to the end"
  grep -q "liveliness lost\|tick timeout" "$WORK/r/telemetry/events.csv" || fail "no loss reason"
}

# rejoin_run [NAV]: agent 2 killed mid-run, restarted, and live again at the
# end; agent 1 never lost; the world runs to the end.
rejoin_run() {
  paced_run 600 "${1:-}"
  sleep 1.5
  kill -9 "$AGENT_2"
  # wait for the loss (1 s lease), then restart agent 2
  sleep 2
  "$BIN/swarmdock-agent" --id 2 --domain "$DOMAIN" 2>> "$WORK/agents.log" & PIDS+=("$!")
  wait "$ORCH"; local code=$?
  [ "$code" -eq 1 ] || fail "orchestrator exited $code, expected 1 (an agent was lost)"
  [ "$(count_events agent_lost "$WORK/r" 2)" -eq 1 ] || fail "agent 2 not lost once"
  [ "$(count_events agent_lost "$WORK/r" 1)" -eq 0 ] || fail "agent 1 lost"
  [ "$(count_events agent_rejoined "$WORK/r" 2)" -eq 1 ] || fail "agent 2 did not rejoin"
  [ "$(summary .sim_time_s "$WORK/r")" = 600 ] || fail "world did not run to the end"
  # after rejoining it is live again in the last Truth rows
  local live; live=$(awk -F, '$3 == 2 { l = $20 } END { print l }' "$WORK/r/telemetry/truth.csv")
  [ "$live" = 1 ] || fail "agent 2 not live at the end"
}

case_agent_rejoins() { rejoin_run; }

# The same with estimated navigation, so the world relays the Link (the
# partners' statuses): the lost agent drops out of it, the run goes on at
# every tick (no status wait stalls it), and it rejoins, its statuses back.
case_agent_rejoins_link() {
  rejoin_run estimated
  grep -q "no Link of tick" "$WORK/agents.log" && fail "an agent waited out a Link"
  grep -q "no AgentStatus" "$WORK/r/telemetry/events.csv" && fail "a status missed its tick"
  return 0
}

case_nan_rejected() {
  local f; f=$(scenario rogue 1 30)
  sed -i '/^tasks:/,$d' "$f"; echo "  - {id: 2, pose: [0, 5, 0, 0, 0, 0], ehs_ports: 0}" >> "$f"
  "$SD" run "$f" --no-spawn --out "$WORK/r" --domain "$DOMAIN" --quiet > /dev/null &
  ORCH=$!
  start_processes 1 "test:2:--nan-at-tick 10 --big-at-tick 20"
  wait "$ORCH"; local code=$?
  [ "$code" -eq 0 ] || fail "orchestrator exited $code (a rejected command must not lose the agent)"
  [ "$(count_events command_rejected "$WORK/r" 2)" -eq 2 ] || fail "expected 2 rejections"
  grep -q "command_rejected,2,.*tick 10: force_B\[1\] is NaN" "$WORK/r/telemetry/events.csv" ||
    fail "NaN rejection not reported for tick 10"
  grep -q "command_rejected,2,.*tick 20: torque_B\[2\]" "$WORK/r/telemetry/events.csv" ||
    fail "20x torque rejection not reported for tick 20"
  [ "$(count_events agent_lost "$WORK/r")" -eq 0 ] || fail "an agent was lost"
  # the rogue commands were never applied: agent 2 never moved
  awk -F, 'NR > 1 && $3 == 2 && ($4 != 0 || $5 != 5 || $6 != 0) { bad = 1 } END { exit bad }' \
    "$WORK/r/telemetry/truth.csv" || fail "agent 2 moved"
}

# Orbit cw (docs/physics.md, "Orbit and gravity gradient"): a free-drifting
# cubesat without EHS (COM at the bus origin) against the analytic Clohessy-Wiltshire solution over
# 600 s, and a cubesat holding its pose 30 m along-track (a natural
# equilibrium: it needs no thrust to speak of).
case_cw_free_drift() {
  cat > "$WORK/cw.yaml" <<'YAML'
name: cw-free-drift
seed: 1
duration_s: 600
orbit: {model: cw, altitude_km: 500}
navigation: truth
agents:
  - {id: 1, pose: [10, -20, 5, 0, 0, 0], velocity: [0.01, -0.02, 0.005], ehs_ports: 0, free_drift: true}
  - {id: 2, pose: [0, 30, 0, 0, 0, 0], ehs_ports: 2}
YAML
  expect_exit 0 "$SD" run "$WORK/cw.yaml" --out "$WORK/r" --domain "$DOMAIN" --quiet > /dev/null
  [ "$(summary .completed "$WORK/r")" = true ] || fail "not completed"
  awk -F, 'NR > 1 && $3 == 1 && $1 + 0 == 600 {
      n = sqrt(3.986004418e14 / (6378137 + 500e3)^3); t = 600
      x0 = 10; y0 = -20; z0 = 5; vx = 0.01; vy = -0.02; vz = 0.005; s = sin(n * t); c = cos(n * t)
      x = (4 - 3 * c) * x0 + s / n * vx + 2 / n * (1 - c) * vy
      y = 6 * (s - n * t) * x0 + y0 - 2 / n * (1 - c) * vx + (4 * s - 3 * n * t) / n * vy
      z = z0 * c + vz / n * s
      e = sqrt(($4 - x)^2 + ($5 - y)^2 + ($6 - z)^2); printf "free drift vs CW at 600 s: %.3g m\n", e
      found = 1; if (e > 1e-6) exit 1 }
    END { if (!found) exit 1 }' "$WORK/r/telemetry/truth.csv" || fail "free drift does not follow CW"
  local err; err=$(jq '.agents[1].final_position_error_m' "$WORK/r/summary.json")
  awk -v e="$err" 'BEGIN { exit !(e < 1e-3) }' || fail "along-track hold error $err m"
}

# Docking: the docking scenario end to end, twice: capture, latch, hold,
# undock by the electromagnet, no collision, the same state digest.
case_dock_pair() {
  run_ok "$SCENARIOS/dock-pair.yaml" "$WORK/a"
  expect_digest dock-pair "$WORK/a"
  run_ok "$SCENARIOS/dock-pair.yaml" "$WORK/b"
  for k in capture latch unlatch; do
    [ "$(count_events "$k" "$WORK/a")" -eq 1 ] || fail "expected one $k event"
  done
  [ "$(count_events collision "$WORK/a")" -eq 0 ] || fail "a collision"
  [ "$(count_events breakaway "$WORK/a")" -eq 0 ] || fail "a breakaway"
  [ "$(summary '.latches | length' "$WORK/a")" -eq 1 ] || fail "latches in summary"
  [ "$(summary '.latches[0].ended' "$WORK/a")" = unlatch ] || fail "latch did not end by unlatch"
  awk -v v="$(summary '.latches[0].capture_relative_speed_mps' "$WORK/a")" 'BEGIN { exit !(v <= 0.05) }' ||
    fail "capture faster than the 5 cm/s tolerance"
  local da db; da=$(summary .state_digest "$WORK/a"); db=$(summary .state_digest "$WORK/b")
  [ "$da" = "$db" ] || fail "digests differ: $da vs $db"
  echo "dock-pair: capture at $(summary '.latches[0].capture_t_s' "$WORK/a") s, $(summary '.latches[0].capture_relative_speed_mps' "$WORK/a") m/s, peak load $(summary '.latches[0].peak_load_N' "$WORK/a") N, digest $da"
}

# A collision (two buses drifting into each other) is an event and fails
# the run.
case_collision_fails() {
  cat > "$WORK/col.yaml" <<'YAML'
name: collision
seed: 1
duration_s: 30
navigation: truth
agents:
  - {id: 1, pose: [0, 0, 0, 0, 0, 0], velocity: [0.05, 0, 0], ehs_ports: 0, free_drift: true}
  - {id: 2, pose: [1, 0, 0, 0, 0, 0], ehs_ports: 0, free_drift: true}
YAML
  "$SD" run "$WORK/col.yaml" --out "$WORK/r" --domain "$DOMAIN" --quiet > /dev/null; local code=$?
  [ "$code" -ne 0 ] || fail "a run with a collision exited 0"
  [ "$(count_events collision "$WORK/r")" -ge 1 ] || fail "no collision event"
  [ "$(summary .completed "$WORK/r")" = false ] || fail "completed despite a collision"
  summary .reason "$WORK/r" | grep -q "^collision: agent 1 with agent 2" || fail "reason $(summary .reason "$WORK/r")"
}

# Formation assembly: six dispersed cubesats assemble the hexagonal ring: every
# planned latch made (the five tree latches, then the closing one), the
# edges within 5 cm, no collision.
case_hexagon_assembly() {
  run_ok "$SCENARIOS/hexagon-assembly.yaml" "$WORK/r"
  expect_digest hexagon-assembly "$WORK/r"
  [ "$(summary .formation.complete "$WORK/r")" = true ] || fail "formation not complete"
  [ "$(summary .formation.edges_latched "$WORK/r")" -eq 6 ] || fail "latches"
  [ "$(count_events latch "$WORK/r")" -eq 6 ] || fail "expected 6 latch events"
  [ "$(count_events collision "$WORK/r")" -eq 0 ] || fail "a collision"
  awk -v e="$(summary .formation.max_edge_error_m "$WORK/r")" 'BEGIN { exit !(e < 0.05) }' ||
    fail "edge error"
  # the closing latch comes after the five tree latches
  local last; last=$(awk -F, '$3 == "latch" { t = $1 } END { print t }' "$WORK/r/telemetry/events.csv")
  local fifth; fifth=$(awk -F, '$3 == "latch" { n++; if (n == 5) print $1 }' "$WORK/r/telemetry/events.csv")
  awk -v a="$fifth" -v b="$last" 'BEGIN { exit !(b > a + 100) }' || fail "ring closed with the tree ($fifth, $last)"
  # the structure grows connected: every latch has an end already in it
  # (the first joins two), the last one closes the ring (both ends in)
  awk -F, '$3 == "latch" { n++; a = $4; b = $6
      if (n > 1 && !(a in s) && !(b in s)) { print "latch " n " joins two free cubesats " a ", " b; bad = 1 }
      closing = (a in s) && (b in s); s[a] = 1; s[b] = 1 }
    END { if (!closing) { print "the last latch does not close a cycle"; bad = 1 } exit bad }' \
    "$WORK/r/telemetry/events.csv" || fail "docking order"
  # the guidance: every cubesat through transit, approach, station; each
  # transit on a plan of the three-stage planner, no fallback
  for m in "idle -> transit" "transit -> approach" "approach -> station"; do
    [ "$(grep -c ",mode_change,.*,$m\$" "$WORK/r/telemetry/events.csv")" -eq 6 ] || fail "6 x '$m'"
  done
  grep -q ',plan,.*fallback' "$WORK/r/telemetry/events.csv" && fail "a transit flew a fallback"
  [ "$(grep -c ',plan,.*planned: three-stage' "$WORK/r/telemetry/events.csv")" -ge 6 ] || fail "plans"
  # deterministic: the same digest again
  run_ok "$SCENARIOS/hexagon-assembly.yaml" "$WORK/r2"
  [ "$(summary .state_digest "$WORK/r")" = "$(summary .state_digest "$WORK/r2")" ] || fail "digest differs"
  echo "hexagon: complete at $(summary .formation.complete_at_s "$WORK/r") s, edge error $(summary .formation.max_edge_error_m "$WORK/r") m, digest $(summary .state_digest "$WORK/r")"
}

# The two-ring honeycomb: 24 agent processes assemble 30 edges, the
# structure growing connected from the root (every latch has an end already
# in it), every cubesat through transit, approach and station on plans of
# the three-stage planner, no collision.  One run (about two minutes).
case_honeycomb_24() {
  run_ok "$SCENARIOS/honeycomb-24.yaml" "$WORK/r"
  expect_digest honeycomb-24 "$WORK/r"
  [ "$(summary .formation.complete "$WORK/r")" = true ] || fail "formation not complete"
  [ "$(summary .formation.edges_latched "$WORK/r")" -eq 30 ] || fail "latches"
  [ "$(count_events latch "$WORK/r")" -eq 30 ] || fail "expected 30 latch events"
  [ "$(count_events collision "$WORK/r")" -eq 0 ] || fail "a collision"
  [ "$(count_events agent_lost "$WORK/r")" -eq 0 ] || fail "an agent lost"
  awk -v e="$(summary .formation.max_edge_error_m "$WORK/r")" 'BEGIN { exit !(e < 0.05) }' ||
    fail "edge error"
  awk -F, '$3 == "latch" { n++; a = $4; b = $6
      if (n > 1 && !(a in s) && !(b in s)) { print "latch " n " joins two free cubesats " a ", " b; bad = 1 }
      s[a] = 1; s[b] = 1 }
    END { exit bad }' "$WORK/r/telemetry/events.csv" || fail "docking order"
  for m in "idle -> transit" "transit -> approach" "approach -> station"; do
    [ "$(grep -c ",mode_change,.*,$m\$" "$WORK/r/telemetry/events.csv")" -eq 24 ] || fail "24 x '$m'"
  done
  grep -q ',plan,.*fallback' "$WORK/r/telemetry/events.csv" && fail "a transit flew a fallback"
  echo "honeycomb-24: complete at $(summary .formation.complete_at_s "$WORK/r") s, edge error $(summary .formation.max_edge_error_m "$WORK/r") m, real time x$(summary .real_time_factor "$WORK/r")"
}

# An infeasible formation is refused at load with its one line, exit 2.
case_formation_refused() {
  sed 's/spacing_m: 10,/spacing_m: 11,/' "$SCENARIOS/hexagon-assembly.yaml" > "$WORK/far.yaml"
  local out code
  out=$("$SD" run "$WORK/far.yaml" --out "$WORK/r" --domain "$DOMAIN" 2>&1 >/dev/null); code=$?
  [ "$code" -eq 2 ] || fail "spacing 11: exit $code"
  [ "$(echo "$out" | wc -l)" -eq 1 ] || fail "expected one line: $out"
  echo "$out" | grep -q "^$WORK/far.yaml:[0-9]*: formation.spacing_m: 11 m cannot be bridged" || fail "line: $out"
  [ ! -e "$WORK/r" ] || fail "a run directory for invalid input"
  sed 's/ehs_ports: 4}/ehs_ports: 2}/' "$SCENARIOS/hexagon-assembly.yaml" > "$WORK/few.yaml"
  out=$("$SD" check "$WORK/few.yaml" 2>&1 >/dev/null); code=$?
  [ "$code" -eq 2 ] || fail "ports: exit $code"
  echo "$out" | grep -q "formation: more links than EHS" || fail "ports line: $out"
  sed '/id: 6,/d' "$SCENARIOS/hexagon-assembly.yaml" > "$WORK/five.yaml"
  out=$("$SD" check "$WORK/five.yaml" 2>&1 >/dev/null); code=$?
  [ "$code" -eq 2 ] || fail "five agents: exit $code"
  echo "$out" | grep -q "the formation has 6 slots but the scenario has 5 agents" || fail "count line: $out"
}

# One build per run: an agent whose hello is of another build (test_agent
# says hello as its own build of version 9.9.9) is refused at the join:
# exit 3 (startup failed), one line naming it and what differs, from the
# orchestrator and the world, and a build_refused event; nobody joined.
# Then the orchestrator refused by a world of another commit.
case_build_refused() {
  local f v line code
  f=$(scenario mixed 2 40)
  v=$("$SD" --version | head -1 | cut -d' ' -f2)
  "$SD" run "$f" --no-spawn --out "$WORK/r" --domain "$DOMAIN" --quiet > /dev/null 2> "$WORK/err.txt" &
  ORCH=$!
  start_processes 1 "test:2:--build-version 9.9.9"
  wait "$ORCH"; code=$?
  [ "$code" -eq 3 ] || fail "orchestrator exited $code, expected 3"
  wait "$WORLD"; code=$?
  [ "$code" -eq 3 ] || fail "world exited $code, expected 3"
  line="agent 2 is of another build than the world (version $v vs 9.9.9): one build per run"
  grep -qxF "swarmdock: $line" "$WORK/err.txt" || fail "orchestrator's line: $(cat "$WORK/err.txt")"
  grep -qxF "swarmdock-world: refused: $line" "$WORK/world.log" || fail "world's line: $(cat "$WORK/world.log")"
  [ "$(count_events build_refused "$WORK/r" 2)" -eq 1 ] || fail "no build_refused event of agent 2"
  [ "$(summary .reason "$WORK/r")" = "startup failed" ] || fail "reason $(summary .reason "$WORK/r")"
  [ "$(count_events agent_joined "$WORK/r")" -eq 0 ] || fail "an agent joined"
  echo "refused: $line"
  # a world of another build (a copy of ours with another commit in its
  # identity) refuses the orchestrator before any agent is awaited
  local commit fake
  commit=$("$SD" --version | awk '$1 == "commit" { print $2 }')
  [[ $commit =~ ^[0-9a-f]{40}$ ]] || { echo "no git commit in this build: the orchestrator's refusal not tried"; return 0; }
  fake=$(echo "$commit" | tr '0-9a-f' '1-9a-f0')
  LC_ALL=C sed "s/$commit/$fake/" "$BIN/swarmdock-world" > "$WORK/world-other" && chmod +x "$WORK/world-other"
  "$WORK/world-other" --version | grep -q "^commit  *$fake\$" || fail "the world's copy is not of commit $fake"
  "$SD" run "$f" --no-spawn --out "$WORK/r2" --domain "$DOMAIN" --quiet > /dev/null 2> "$WORK/err2.txt" &
  ORCH=$!
  "$WORK/world-other" --domain "$DOMAIN" 2> "$WORK/world2.log" &
  WORLD=$!; PIDS+=("$WORLD")
  wait "$ORCH"; code=$?
  [ "$code" -eq 3 ] || fail "orchestrator exited $code with a world of another build, expected 3"
  line="the orchestrator is of another build than the world (commit ${fake:0:12} vs ${commit:0:12}): one build per run"
  grep -qxF "swarmdock: $line" "$WORK/err2.txt" || fail "orchestrator's line: $(cat "$WORK/err2.txt")"
  [ "$(count_events build_refused "$WORK/r2" 0)" -eq 1 ] || fail "no build_refused event of the orchestrator"
  echo "refused: $line"
}

case_malformed() {
  printf 'name: bad\nseed: 1\nduration_s: 10\nagents:\n  - {id: 1, pose: [0, 0, 0, 0, 0]}\n' > "$WORK/bad.yaml"
  local out; out=$("$SD" run "$WORK/bad.yaml" --out "$WORK/r" --domain "$DOMAIN" 2>&1 >/dev/null)
  local code=$?
  [ "$code" -eq 2 ] || fail "exit $code, expected 2"
  [ "$(echo "$out" | wc -l)" -eq 1 ] || fail "expected one line, got: $out"
  echo "$out" | grep -q "^$WORK/bad.yaml:5: agents\[0\].pose: " || fail "unexpected error line: $out"
  [ ! -e "$WORK/r" ] || fail "a run directory was made for invalid input"
  out=$("$SD" check "$WORK/missing.yaml" 2>&1); code=$?
  [ "$code" -eq 2 ] || fail "missing file: exit $code"
  echo "$out" | grep -q "^$WORK/missing.yaml:0: file: " || fail "missing file: $out"
  out=$("$SD" run "$WORK/bad.yaml" --domain 999 2>&1); code=$?
  [ "$code" -eq 2 ] || fail "bad --domain: exit $code"
  echo "$out" | grep -q -- "--domain: expected an integer 0..232" || fail "bad --domain: $out"
}

case_parallel_runs() {
  # same domain, two runs at once: each must see only its own processes,
  # so each gives the digest it gives alone.
  local a b
  a=$(scenario para 2 40); b=$(scenario parb 2 40)
  sed -i 's/pose: \[\([0-9]*\), 0.1,/pose: [\1, -0.08,/' "$b"
  run_ok "$a" "$WORK/solo"
  "$SD" run "$a" --out "$WORK/ra" --domain "$DOMAIN" --quiet > /dev/null & local pa=$!
  "$SD" run "$b" --out "$WORK/rb" --domain "$DOMAIN" --quiet > /dev/null & local pb=$!
  wait "$pa" || fail "run a exited $?"
  wait "$pb" || fail "run b exited $?"
  [ "$(summary .state_digest "$WORK/ra")" = "$(summary .state_digest "$WORK/solo")" ] ||
    fail "run a was disturbed by run b"
  [ "$(summary .state_digest "$WORK/rb")" != "$(summary .state_digest "$WORK/ra")" ] ||
    fail "runs a and b are not different scenarios"
  [ "$(count_events agent_joined "$WORK/ra")" -eq 2 ] || fail "run a saw foreign agents"
}

case_paper_trajectory() {
  # The paper's experiment 1 on the shipped scenario (docs/validation.md).
  run_ok "$SCENARIOS/paper-trajectory.yaml" "$WORK/r"
  expect_digest paper-trajectory "$WORK/r"
  local s="$WORK/r/summary.json"
  jq -e '.agents[0].final_position_error_m < 0.05' "$s" > /dev/null || fail "position error"
  jq -e '.agents[0].final_attitude_error_rad < 0.01' "$s" > /dev/null || fail "attitude error"
  jq -e '[.agents[0].max_force_body_N[] <= 0.1] | all' "$s" > /dev/null || fail "thrust over limit"
  jq -e '[.agents[0].max_torque_body_Nm[] <= 0.2] | all' "$s" > /dev/null || fail "torque over limit"
  jq -e '.agents[0].saturated_s == 0' "$s" > /dev/null || fail "actuators saturated"
  # impulse per LVLH axis in proportion to the displacement 25 : 25 : 10 (1 %)
  jq -e '.agents[0].impulse_Ns as $i | (($i[0] / $i[1] - 1) | fabs) < 0.01 and
         (($i[2] / $i[1] - 0.4) | fabs) < 0.004' "$s" > /dev/null || fail "impulse ratio"
  # rest-to-rest over a 1/3-1/3-1/3 trapezoid: impulse per axis = 2 m v_peak,
  # v_peak = 1.5 d / T, m = 27.7 + 2.41 kg (within 2 %)
  jq -e '.agents[0].impulse_Ns[0] as $i | (($i / (2 * 30.11 * 1.5 * 25 / 500) - 1) | fabs) < 0.02' \
    "$s" > /dev/null || fail "impulse against 2 m v_peak"
}

case_interrupted() {
  # Ctrl-C in the middle: every process stops, the run directory is written
  local f; f=$(scenario intr 2 4000)
  "$SD" run "$f" --out "$WORK/r" --domain "$DOMAIN" --realtime --quiet > /dev/null &
  local orch=$!
  sleep 3
  kill -INT "$orch"
  wait "$orch"; local code=$?
  [ "$code" -eq 1 ] || fail "interrupted run exited $code, expected 1"
  [ "$(summary .reason "$WORK/r")" = interrupted ] || fail "reason $(summary .reason "$WORK/r")"
  [ "$(summary .completed "$WORK/r")" = false ] || fail "completed"
  [ -s "$WORK/r/telemetry/truth.csv" ] && [ -s "$WORK/r/plots/forces.png" ] || fail "outputs missing"
  # realtime pacing: about 1 s of sim time per second of wall time
  local t; t=$(summary .sim_time_s "$WORK/r")
  awk -v t="$t" 'BEGIN { exit !(t > 1.5 && t < 4.5) }' || fail "realtime: $t s of sim time in ~3 s"
  sleep 0.5
  ! pgrep -f -- "--domain $DOMAIN --tag" > /dev/null || fail "processes left behind: $(pgrep -af -- "--domain $DOMAIN --tag")"
}

case_realtime() {
  # --realtime paces to the wall clock and still completes the task
  local f; f=$(scenario rt 1 40)
  sed -i 's/duration_s: 20}}/duration_s: 3}}/; s/pose: \[2, 0.1, 0, 0, 0, 0.05\]/pose: [2, 0.003, 0, 0, 0, 0.002]/' "$f"
  local t0; t0=$(date +%s.%N)
  expect_exit 0 "$SD" run "$f" --out "$WORK/r" --domain "$DOMAIN" --realtime --quiet > /dev/null
  local wall; wall=$(echo "$(date +%s.%N) $t0" | awk '{ print $1 - $2 }')
  local sim; sim=$(summary .sim_time_s "$WORK/r")
  awk -v w="$wall" -v s="$sim" 'BEGIN { exit !(w >= s) }' || fail "realtime: $sim s of sim time in $wall s"
  [ "$(summary .reason "$WORK/r")" = success ] || fail "reason $(summary .reason "$WORK/r")"
}

case_paper_ehs_deploy() {
  # The paper's experiment 2: extension 4.5 m +- 2 cm, J2 135 +- 0.5 deg,
  # efforts within their limits, the bus held, and the same digest twice.
  run_ok "$SCENARIOS/paper-ehs-deploy.yaml" "$WORK/r"
  expect_digest paper-ehs-deploy "$WORK/r"
  local s="$WORK/r/summary.json"
  jq -e '.agents[0].ehs[0] | (.extension_m - 4.5 | fabs) <= 0.02' "$s" > /dev/null ||
    fail "extension $(jq '.agents[0].ehs[0].extension_m' "$s")"
  jq -e '.agents[0].ehs[0] | (.j2_deg - 135 | fabs) <= 0.5' "$s" > /dev/null ||
    fail "J2 $(jq '.agents[0].ehs[0].j2_deg' "$s")"
  jq -e '.agents[0].ehs[0] | .max_j1_force_N <= 40 and .max_j2_torque_Nm <= 0.2 and
         .max_j3_torque_Nm <= 0.2' "$s" > /dev/null || fail "EHS effort over its limit"
  jq -e '[.agents[0].max_force_body_N[] <= 0.1] + [.agents[0].max_torque_body_Nm[] <= 0.2] | all' \
    "$s" > /dev/null || fail "bus actuator over its limit"
  jq -e '.agents[0].final_position_error_m < 0.05 and .agents[0].final_attitude_error_rad < 0.01' \
    "$s" > /dev/null || fail "the bus did not hold its pose"
  [ -s "$WORK/r/telemetry/ehs.csv" ] && [ -s "$WORK/r/plots/ehs.png" ] || fail "EHS outputs missing"
  run_ok "$SCENARIOS/paper-ehs-deploy.yaml" "$WORK/r2"
  [ "$(summary .state_digest "$WORK/r")" = "$(summary .state_digest "$WORK/r2")" ] || fail "digests differ"
}

case_ehs_refused() {
  # a task beyond reach, or on a port the cubesat lacks, is refused at load
  local f="$WORK/far.yaml" out code
  sed 's/extend_m: 4.5/extend_m: 5.2/' "$SCENARIOS/paper-ehs-deploy.yaml" > "$f"
  out=$("$SD" run "$f" --out "$WORK/r" --domain "$DOMAIN" 2>&1 >/dev/null); code=$?
  [ "$code" -eq 2 ] || fail "beyond reach: exit $code"
  [ "$(echo "$out" | wc -l)" -eq 1 ] || fail "beyond reach: not one line: $out"
  echo "$out" | grep -q "^$f:[0-9]*: tasks\[0\].ehs.extend_m: " || fail "beyond reach: $out"
  sed 's/port: 0/port: 1/' "$SCENARIOS/paper-ehs-deploy.yaml" > "$f"
  out=$("$SD" check "$f" 2>&1 >/dev/null); code=$?
  [ "$code" -eq 2 ] || fail "missing port: exit $code"
  echo "$out" | grep -q "^$f:[0-9]*: tasks\[0\].ehs.port: " || fail "missing port: $out"
  [ ! -e "$WORK/r" ] || fail "a run directory was made for invalid input"
}

# Navigation estimated: the docking scenario flown on the
# agents' sensors and each other's AgentStatus, twice: capture, latch, hold,
# undock, separate, no collision, the same state digest (the agents use the
# partners' status of tick k - 1 only, so scheduling cannot change it), and
# the final positions against truth within GNSS-level accuracy (a drift of
# the pair's common estimate would put them metres off).
case_dock_pair_estimated() {
  run_ok "$SCENARIOS/dock-pair-estimated.yaml" "$WORK/a"
  run_ok "$SCENARIOS/dock-pair-estimated.yaml" "$WORK/b"
  for k in capture latch unlatch; do
    [ "$(count_events "$k" "$WORK/a")" -eq 1 ] || fail "expected one $k event"
  done
  [ "$(count_events collision "$WORK/a")" -eq 0 ] || fail "a collision"
  [ "$(count_events breakaway "$WORK/a")" -eq 0 ] || fail "a breakaway"
  [ "$(count_events task_failed "$WORK/a")" -eq 0 ] || fail "a task failed"
  [ "$(summary '.latches | length' "$WORK/a")" -eq 1 ] || fail "latches in summary"
  [ "$(summary '.latches[0].ended' "$WORK/a")" = unlatch ] || fail "latch did not end by unlatch"
  awk -v v="$(summary '.latches[0].capture_relative_speed_mps' "$WORK/a")" 'BEGIN { exit !(v <= 0.05) }' ||
    fail "capture faster than the 5 cm/s tolerance"
  jq -e '[.agents[].final_position_error_m < 0.5] | all' "$WORK/a/summary.json" > /dev/null ||
    fail "final position errors $(jq -c '[.agents[].final_position_error_m]' "$WORK/a/summary.json") m (truth vs target)"
  local da db; da=$(summary .state_digest "$WORK/a"); db=$(summary .state_digest "$WORK/b")
  [ "$da" = "$db" ] || fail "digests differ: $da vs $db"
  echo "dock-pair-estimated: capture at $(summary '.latches[0].capture_t_s' "$WORK/a") s, $(summary '.latches[0].capture_relative_speed_mps' "$WORK/a") m/s, misalignment $(summary '.latches[0].capture_misalignment_deg' "$WORK/a") deg; final position errors $(jq -c '[.agents[].final_position_error_m]' "$WORK/a/summary.json") m; digest $da"
}

# The cases are the case_* functions above (the one list): --list prints
# them with their timeouts for CMake to register one ctest each.
# The hexagon on estimated navigation: complete, no collision, inside the
# capture envelope, every agent through the tiers in order (gnss, then
# vision, then capture once latched), a consistent filter (mean position
# NEES per agent near 3, not the 10^3 of a filter that lost its star
# tracker), the nav block and nav.png written, the same digest twice.
case_hexagon_assembly_estimated() {
  run_ok "$SCENARIOS/hexagon-assembly-estimated.yaml" "$WORK/a"
  run_ok "$SCENARIOS/hexagon-assembly-estimated.yaml" "$WORK/b"
  local da db
  da=$(summary .state_digest "$WORK/a"); db=$(summary .state_digest "$WORK/b")
  [ "$da" = "$db" ] || fail "digests differ: $da $db"
  expect_digest hexagon-assembly-estimated "$WORK/a"
  [ "$(summary .formation.complete "$WORK/a")" = true ] || fail "formation not complete"
  [ "$(count_events collision "$WORK/a")" -eq 0 ] || fail "a collision"
  jq -e '.latches | length == 6 and all(.capture_distance_m <= 0.015 and .capture_misalignment_deg <= 20
          and .capture_relative_speed_mps <= 0.05)' "$WORK/a/summary.json" > /dev/null ||
    fail "a capture outside the envelope (15 mm, 20 deg, 5 cm/s)"
  jq -e '.agents | all(.nav.mode == "estimated" and .nav.nees_pos_mean < 6)' "$WORK/a/summary.json" > /dev/null ||
    fail "nav block missing or the filter inconsistent: $(jq -c '[.agents[].nav.nees_pos_mean]' "$WORK/a/summary.json")"
  [ -s "$WORK/a/plots/nav.png" ] || fail "no plots/nav.png"
  # per agent, its nav_tier hand-overs in order: gnss -> vision, then
  # vision -> capture (its first latch)
  local ids; ids=$(jq -r '[.agents[].id] | join(" ")' "$WORK/a/summary.json")
  awk -F, -v ids="$ids" '$3 == "nav_tier" { d = $0; sub(/^[^"]*"/, "", d); split(d, w, " ")
      seq[$4] = seq[$4] " " w[1] ">" w[3] }
    END { n = split(ids, id, " ")
      for (i = 1; i <= n; i++) { a = id[i]
        if (seq[a] !~ /^ gnss>vision: vision>capture:/) { print "agent " a ": hand-overs" seq[a]; bad = 1 } }
      exit bad }' "$WORK/a/telemetry/events.csv" || fail "tiers out of order"
  echo "hexagon-assembly-estimated: complete at $(summary .formation.complete_at_s "$WORK/a") s," \
    "NEES $(jq -c '[.agents[].nav.nees_pos_mean | . * 100 | round / 100]' "$WORK/a/summary.json")," \
    "$(count_events nav_reseed "$WORK/a") attitude/position re-seeds, digest $da"
}

# swarmdock diff on real runs: a short paper trajectory on estimated
# navigation (so the seed matters: it draws the sensor noise) run twice
# with one seed is identical (exit 0); with another seed the runs part
# (exit 1) at the first tick whose truth rows differ (found here from the
# rows alone), and the report names the seed; bad input exits 2 with one
# FILE:LINE: line.  The verdicts of the runs do not matter here.
case_diff_runs() {
  local f="$WORK/pt.yaml" r
  sed -e 's/^duration_s: 600/duration_s: 30/' -e 's/^      duration_s: 500/      duration_s: 20/' \
      -e 's/^navigation: truth/navigation: estimated/' "$SCENARIOS/paper-trajectory.yaml" > "$f"
  for r in a:1 b:1 c:2; do
    "$SD" run "$f" --seed "${r#*:}" --out "$WORK/${r%%:*}" --domain "$DOMAIN" --quiet --no-plots > /dev/null
    [ -s "$WORK/${r%%:*}/telemetry/truth.csv" ] || fail "run ${r%%:*}: no truth.csv"
  done
  expect_exit 0 "$SD" diff "$WORK/a" "$WORK/b" > "$WORK/ab.txt"
  grep -q "^truth:    identical: $(($(summary .ticks "$WORK/a") + 1)) ticks" "$WORK/ab.txt" ||
    fail "a, b: $(cat "$WORK/ab.txt")"
  expect_exit 1 "$SD" diff "$WORK/a" "$WORK/c" > "$WORK/ac.txt"
  grep -q "scenario.yaml differs in: seed (1 vs 2)" "$WORK/ac.txt" || fail "seed not named: $(cat "$WORK/ac.txt")"
  # the first tick whose state_digests differ (the last column), and the
  # first whose rows differ, read from the files themselves
  local want got rows
  want=$(paste -d'|' "$WORK/a/telemetry/truth.csv" "$WORK/c/telemetry/truth.csv" |
    awk -F'|' 'NR > 1 { na = split($1, a, ","); nc = split($2, c, ",")
                        if (a[na] != c[nc]) { print a[2]; exit } }')
  rows=$(paste -d'|' "$WORK/a/telemetry/truth.csv" "$WORK/c/telemetry/truth.csv" |
    awk -F'|' 'NR > 1 { a = $1; c = $2; sub(/,[^,]*$/, "", a); sub(/,[^,]*$/, "", c)
                        if (a != c) { split(a, f, ","); print f[2]; exit } }')
  got=$(sed -n 's/.*first difference at tick \([0-9]*\) .*/\1/p' "$WORK/ac.txt")
  [ -n "$want" ] && [ "$got" = "$want" ] || fail "diff says tick '$got', the digests first differ at tick '$want': $(cat "$WORK/ac.txt")"
  [ -n "$rows" ] && [ "$rows" -ge "$want" ] || fail "rows differ at tick '$rows' before the digests at '$want'"
  if [ "$rows" = "$want" ]; then
    grep -q "^bodies:   agent 1 [0-9]* of [0-9]* quantities differ" "$WORK/ac.txt" || fail "body not named"
  else # the seeds' sensor streams part at once; the motion later
    grep -q "every row the same: the digests part on state truth.csv does not carry" "$WORK/ac.txt" ||
      fail "digest-only difference not said: $(cat "$WORK/ac.txt")"
  fi
  # bad input: exit 2, one line naming the file and line
  expect_exit 2 "$SD" diff "$WORK/a" "$WORK/none" 2> "$WORK/err.txt"
  [ "$(wc -l < "$WORK/err.txt")" -eq 1 ] && grep -q "^$WORK/none:0: expected a run directory" "$WORK/err.txt" ||
    fail "missing run: $(cat "$WORK/err.txt")"
  cp -r "$WORK/a" "$WORK/d"
  sed -i '7s/,[^,]*,[^,]*$//' "$WORK/d/telemetry/truth.csv"
  expect_exit 2 "$SD" diff "$WORK/a" "$WORK/d" 2> "$WORK/err.txt"
  grep -q "^$WORK/d/telemetry/truth.csv:7: expected [0-9]* fields" "$WORK/err.txt" || fail "short row: $(cat "$WORK/err.txt")"
  echo "diff: a = b; a, c part at tick $got"
}

# ---- faults (docs/architecture.md, "Faults in the tick protocol") ----------

# with_faults SCENARIO OUT FAULTS: the shipped scenario with its faults: line
# set to FAULTS (a YAML flow sequence).
with_faults() {
  sed '/^faults:/d' "$1" > "$2"
  echo "faults: $3" >> "$2"
}

# gaps_zero RUN: every (tick, body) row of truth.csv is there, counted by
# the summary and by this test from the file itself.
gaps_zero() {
  [ "$(summary .telemetry_gaps "$1")" = 0 ] || fail "$1: telemetry_gaps $(summary .telemetry_gaps "$1")"
  local want got
  want=$(( ($(summary .ticks "$1") + 1) * $(summary '.agents | length' "$1") ))
  got=$(($(wc -l < "$1/telemetry/truth.csv") - 1))
  [ "$got" -eq "$want" ] || fail "$1: truth.csv has $got rows, expected $want"
}

# A kill with restart and a hang in lockstep, each twice: the same digest,
# nothing missing from the telemetry, the process events at their ticks;
# on truth and on estimated navigation (the partners' statuses through the
# Link across the gap).
kill_hang_twice() { # kill_hang_twice SCENARIO_NAME
  with_faults "$SCENARIOS/$1.yaml" "$WORK/f.yaml" \
    '[{t: 60, kind: kill, agent: 2, restart_after_s: 10, name: reboot}, {t: 100, kind: hang, agent: 1, duration_s: 8}]'
  local r k
  for r in a b; do
    "$SD" run "$WORK/f.yaml" --out "$WORK/$r" --domain "$DOMAIN" --quiet > /dev/null
    [ -s "$WORK/$r/summary.json" ] || fail "run $r: no summary"
    gaps_zero "$WORK/$r"
    [ "$(summary '.faults | length' "$WORK/$r")" = 2 ] || fail "run $r: faults[]"
    [ "$(summary '.faults[0].cleared_t_s' "$WORK/$r")" = 70 ] ||
      fail "run $r: kill cleared at $(summary '.faults[0].cleared_t_s' "$WORK/$r")"
    [ "$(summary '.agents[] | select(.id == 2) | .out_s' "$WORK/$r")" = 10 ] || fail "run $r: out_s of agent 2"
    [ "$(summary '.agents[] | select(.id == 1) | .out_s' "$WORK/$r")" = 8 ] || fail "run $r: out_s of agent 1"
    for k in fault_injected:2 fault_cleared:2 agent_killed:1 agent_restarted:1 agent_stopped:1 agent_continued:1; do
      [ "$(count_events "${k%%:*}" "$WORK/$r")" -eq "${k#*:}" ] || fail "run $r: expected ${k#*:} ${k%%:*}"
    done
    # in step with the world: killed at tick 600, back at 700; stopped at 1000, back at 1080
    awk -F, '$3 == "agent_killed" && $2 != 600 || $3 == "agent_restarted" && $2 != 700 ||
             $3 == "agent_stopped" && $2 != 1000 || $3 == "agent_continued" && $2 != 1080 { bad = 1 }
             END { exit bad }' "$WORK/$r/telemetry/events.csv" || fail "run $r: process events off their ticks"
    # out: not live from the fault's tick until it is back
    awk -F, 'NR > 1 && $3 == 2 && $2 > 600 && $2 < 700 && $(NF-1) != 0 { bad = 1 }
             NR > 1 && $3 == 2 && ($2 < 600 || $2 > 702) && $(NF-1) != 1 { bad = 1 } END { exit bad }' \
      "$WORK/$r/telemetry/truth.csv" || fail "run $r: agent 2's live column"
  done
  local da db; da=$(summary .state_digest "$WORK/a"); db=$(summary .state_digest "$WORK/b")
  [ "$da" = "$db" ] || fail "digests differ: $da vs $db"
  expect_exit 0 "$SD" diff "$WORK/a" "$WORK/b" > /dev/null
  echo "$1 kill+hang: digest $da twice, completed $(summary .completed "$WORK/a"), telemetry_gaps 0"
}
case_fault_kill_hang_twice() {
  kill_hang_twice dock-pair
  rm -rf "$WORK/a" "$WORK/b"
  kill_hang_twice dock-pair-estimated
}

# The hexagon with one agent killed and restarted mid-assembly, twice: the
# same digest, no gap, its faults[] and events.
case_fault_hexagon_kill_restart() {
  with_faults "$SCENARIOS/hexagon-assembly.yaml" "$WORK/f.yaml" \
    '[{t: 900, kind: kill, agent: 3, restart_after_s: 30, name: "agent 3 rebooted"}]'
  local r
  for r in a b; do
    # run_ok: a run that lost an agent it was not told to (the machine's
    # load can lapse a liveliness lease) says so, not "digests differ"
    run_ok "$WORK/f.yaml" "$WORK/$r"
    gaps_zero "$WORK/$r"
    [ "$(summary '.faults[0].name' "$WORK/$r")" = "agent 3 rebooted" ] || fail "run $r: faults[0]"
    [ "$(count_events agent_restarted "$WORK/$r" 3)" -eq 1 ] || fail "run $r: no agent_restarted"
  done
  local da db; da=$(summary .state_digest "$WORK/a"); db=$(summary .state_digest "$WORK/b")
  [ "$da" = "$db" ] || fail "digests differ: $da vs $db"
  echo "hexagon kill+restart: digest $da twice, completed $(summary .completed "$WORK/a") at $(summary .ticks "$WORK/a") ticks"
}

# The hexagon with its root (agent 3 at seed 1: two latches held) killed at
# 1000 s and restarted 30 s later, twice: the restarted agent rebuilds its
# role from its latches (docs/guidance.md, "Resuming after a restart") and
# goes back to holding, no transit; the ring completes with every latch
# held (no breakaway), each latch's tick-mean load below half the 20 N
# holding limit, the restarted agent's actuators never saturated; the same
# digest both times.
case_fault_hexagon_resume_latched() {
  with_faults "$SCENARIOS/hexagon-assembly.yaml" "$WORK/f.yaml" \
    '[{t: 1000, kind: kill, agent: 3, restart_after_s: 30, name: "agent 3 rebooted while latched"}]'
  local r
  for r in a b; do
    run_ok "$WORK/f.yaml" "$WORK/$r"
    gaps_zero "$WORK/$r"
    [ "$(summary .formation.complete "$WORK/$r")" = true ] || fail "run $r: formation not complete"
    [ "$(summary .formation.edges_latched "$WORK/$r")" -eq 6 ] || fail "run $r: latches"
    [ "$(count_events breakaway "$WORK/$r")" -eq 0 ] || fail "run $r: a breakaway"
    [ "$(count_events collision "$WORK/$r")" -eq 0 ] || fail "run $r: a collision"
    [ "$(count_events agent_restarted "$WORK/$r" 3)" -eq 1 ] || fail "run $r: no agent_restarted"
    grep -q ',mode_change,3,.*resumed at tick 10300 (first sample tick 10300): latched ports 0 2, deployed ports 0 2: hold"$' \
      "$WORK/$r/telemetry/events.csv" || fail "run $r: agent 3 did not resume in hold"
    awk -F, '$3 == "mode_change" && $4 == 3 && $1 > 1000 && /-> (transit|approach)$/ { exit 1 }' \
      "$WORK/$r/telemetry/events.csv" || fail "run $r: the restarted agent flew a transit or an approach"
    [ "$(jq '.agents[] | select(.id == 3) | .saturated_s' "$WORK/$r/summary.json")" = 0 ] ||
      fail "run $r: agent 3 saturated"
    awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == "latch_load_N") c = i; next }
             $c + 0 > m { m = $c + 0 } END { exit !(c && m < 10) }' "$WORK/$r/telemetry/ehs.csv" ||
      fail "run $r: a latch load at half its holding limit"
  done
  local da db; da=$(summary .state_digest "$WORK/a"); db=$(summary .state_digest "$WORK/b")
  [ "$da" = "$db" ] || fail "digests differ: $da vs $db"
  echo "hexagon resume while latched: digest $da twice, complete at $(summary .formation.complete_at_s "$WORK/a") s, max internal load $(summary .formation.max_internal_load_N "$WORK/a") N"
}

# A restart that cannot join: the fresh process exits at once; the held
# tick gives up after startup_s with exit 3 and says which agent.
case_fault_restart_fails() {
  mkdir -p "$WORK/bin"
  cp "$SD" "$BIN/swarmdock-world" "$WORK/bin/"
  {
    echo '#!/bin/sh'
    echo '# the first start of each agent runs; its restart fails'
    echo "[ -e \"$WORK/started-\$2\" ] && exit 1"
    echo "touch \"$WORK/started-\$2\""
    echo "exec \"$BIN/swarmdock-agent\" \"\$@\""
  } > "$WORK/bin/swarmdock-agent"
  chmod +x "$WORK/bin/swarmdock-agent"
  with_faults "$SCENARIOS/dock-pair.yaml" "$WORK/f.yaml" '[{t: 20, kind: kill, agent: 2, restart_after_s: 5}]'
  echo "timeouts: {startup_s: 8}" >> "$WORK/f.yaml"
  expect_exit 3 "$WORK/bin/swarmdock" run "$WORK/f.yaml" --out "$WORK/a" --domain "$DOMAIN" --quiet \
    2> "$WORK/err.txt" > /dev/null
  [ "$(summary .reason "$WORK/a")" = "startup failed" ] || fail "reason $(summary .reason "$WORK/a")"
  grep -q "agent 2 not back" "$WORK/a/log.txt" "$WORK/err.txt" || fail "the agent is not named: $(tail -3 "$WORK/a/log.txt")"
  gaps_zero "$WORK/a"
  echo "restart fails: exit 3, $(grep -h 'agent 2 not back' "$WORK/a/log.txt" "$WORK/err.txt" | head -1)"
}

# Message and physical faults at their ticks, read back from the outputs:
# a command delay of 5 ticks repeats the 5 efforts before its start; a
# dead thruster axis applies nothing on that axis; a release opens the
# latch and nothing captures for inhibit_s.
case_fault_effects() {
  with_faults "$SCENARIOS/dock-pair.yaml" "$WORK/f.yaml" \
    '[{t: 50, kind: delay, agent: 1, topic: command, ticks: 5, duration_s: 10}, {t: 520, kind: actuator, agent: 1, actuator: thruster, axis: y, mode: dead, duration_s: 60}, {t: 250, kind: release, agent: 2, port: 2, inhibit_s: 20}]'
  "$SD" run "$WORK/f.yaml" --out "$WORK/a" --domain "$DOMAIN" --quiet > /dev/null
  [ -s "$WORK/a/summary.json" ] || fail "no summary"
  gaps_zero "$WORK/a"
  local A="$WORK/a/telemetry/actuators.csv"
  # delay of 5 from tick 500: the steps of ticks 500..504 apply the
  # commands of 494..498 (L = 1), which the steps of 495..499 applied
  # before; the row of tick k is the step of tick k - 1
  awk -F, 'NR > 1 && $3 == 1 { r[$2] = $4 "," $5 "," $6 "," $7 "," $8 "," $9 }
           END { for (j = 1; j <= 5; j++) if (r[500 + j] != r[495 + j]) exit 1
                 if (r[500] == r[495]) exit 1 }' "$A" ||
    fail "command delay: rows 501..505 are not those of 496..500"
  # thruster y dead over ticks 5200..5799: no y force there, some after
  awk -F, 'NR > 1 && $3 == 1 && $2 > 5200 && $2 <= 5800 && $5 != 0 { bad = 1 }
           NR > 1 && $3 == 1 && $2 > 5800 && $5 != 0 { after = 1 } END { exit bad || !after }' "$A" ||
    fail "thruster y: force while dead, or none after"
  # release at 250 s: an unlatch then, no capture before 270 s
  awk -F, '$3 == "unlatch" && $1 >= 250 && $1 < 250.2 { u = 1 }
           $3 == "capture" && $1 > 250 && $1 < 270 { bad = 1 } END { exit bad || !u }' \
    "$WORK/a/telemetry/events.csv" || fail "release: no unlatch at 250 s, or a capture within inhibit_s"
  echo "effects: delay, dead thruster, release read back; captures $(count_events capture "$WORK/a")"
}

# The hexagon with agent 3's port 0 end effector dead from 780 s (seed 1:
# agent 3 is the root, port 0 its edge to agent 5), before its first
# capture: the capture finds no attraction, both ends retract, agent 3's
# magnetometer check condemns its port 0 and agent 5's clears its port 2
# (docs/guidance.md, "Port failover"); the edge is made on agent 3's port 1
# and the ring completes, no collision, no breakaway.
case_fault_port_failover() {
  with_faults "$SCENARIOS/hexagon-assembly.yaml" "$WORK/f.yaml" \
    '[{t: 780, kind: magnet, agent: 3, port: 0, mode: dead, name: "agent 3 port 0 dead"}]'
  sed -i 's/^duration_s: .*/duration_s: 1700/' "$WORK/f.yaml"
  run_ok "$WORK/f.yaml" "$WORK/a"
  local E="$WORK/a/telemetry/events.csv"
  [ "$(summary .formation.complete "$WORK/a")" = true ] || fail "formation not complete"
  [ "$(summary .formation.edges_latched "$WORK/a")" -eq 6 ] || fail "latches"
  [ "$(count_events collision "$WORK/a")" -eq 0 ] || fail "a collision"
  [ "$(count_events breakaway "$WORK/a")" -eq 0 ] || fail "a breakaway"
  [ "$(count_events port_failed "$WORK/a")" -eq 1 ] || fail "expected one port_failed"
  grep -q ',port_failed,3,0,.*moment -\?0\.0' "$E" || fail "agent 3 port 0 not condemned by its magnetometer"
  grep -q ',mode_change,5,2,.*port 2: magnetometer check ok' "$E" || fail "agent 5's port 2 not cleared"
  grep -q ',mode_change,3,0,5,.*port 0 failed, the capture retried on port 1"\?$' "$E" || fail "no failover event"
  awk -F, '$3 == "latch" && $4 == 3 && $5 == 1 && $6 == 5 && $7 == 2 { ok = 1 } END { exit !ok }' "$E" ||
    fail "no latch of agent 3 port 1 to agent 5 port 2"
  echo "port failover: complete at $(summary .formation.complete_at_s "$WORK/a") s, $(grep ',port_failed,' "$E" | cut -d, -f1,8- | head -1), digest $(summary .state_digest "$WORK/a")"
}

# Actuator faults found by the flight software from its commands against
# its gyro-free measurements (docs/guidance.md, "Actuator faults"): three
# free cubesats on 0.5 m gotos; at 5 s agent 1's y thruster pair dies and
# agent 2's z wheel sticks at 5 mN m.  Each says so once (actuator_fault,
# within 10 s, the right actuator and mode, "out": neither can finish),
# agent 1 applies no thrust from two ticks after its detection, agent 3
# (nominal) says nothing and finishes; the run fails (agent 2's goto is
# not done) with the same digest twice.
case_fault_actuator() {
  local f="$WORK/act.yaml" r
  {
    echo "name: actuator-faults"; echo "seed: 7"; echo "duration_s: 60"; echo "navigation: truth"
    echo "agents:"
    for i in 1 2 3; do echo "  - {id: $i, pose: [$((3 * i - 3)), 0, 0, 0, 0, 0], ehs_ports: 1}"; done
    echo "tasks:"
    for i in 1 2 3; do echo "  - {t: 0, agent: $i, goto: {pose: [$((3 * i - 3)), 0.5, 0, 0, 0, 0.05], duration_s: 30}}"; done
    echo "faults: [{t: 5, kind: actuator, agent: 1, actuator: thruster, axis: y, mode: dead},"
    echo "  {t: 5, kind: actuator, agent: 2, actuator: wheel, axis: z, mode: stuck, value: 0.005}]"
  } > "$f"
  for r in a b; do
    expect_exit 1 "$SD" run "$f" --out "$WORK/$r" --domain "$DOMAIN" --quiet --no-plots > /dev/null
    local E="$WORK/$r/telemetry/events.csv"
    [ "$(count_events actuator_fault "$WORK/$r")" -eq 2 ] || fail "run $r: expected 2 actuator_fault events"
    awk -F, '$3 == "actuator_fault" && $4 == 1 && $1 > 5 && $1 <= 15 &&
             /thruster y dead: .*out: tasks left without body y thrust/ { ok = 1 } END { exit !ok }' "$E" ||
      fail "run $r: agent 1's dead thruster: $(grep actuator_fault "$E")"
    awk -F, '$3 == "actuator_fault" && $4 == 2 && $1 > 5 && $1 <= 15 &&
             /wheel z stuck at 0.005 N m: .*out: free/ { ok = 1 } END { exit !ok }' "$E" ||
      fail "run $r: agent 2's stuck wheel: $(grep actuator_fault "$E")"
    [ "$(count_events task_done "$WORK/$r" 3)" -eq 1 ] || fail "run $r: agent 3 did not finish"
    # out: agent 1 commands no thrust from its detection's tick (applied L = 1 later)
    local k; k=$(awk -F, '$3 == "actuator_fault" && $4 == 1 { print $2 }' "$E")
    awk -F, -v k="$k" 'NR > 1 && $3 == 1 && $2 > k + 1 && ($4 != 0 || $5 != 0 || $6 != 0) { bad = 1 }
                       END { exit bad }' "$WORK/$r/telemetry/actuators.csv" || fail "run $r: agent 1 thrusts while out"
  done
  local da db; da=$(summary .state_digest "$WORK/a"); db=$(summary .state_digest "$WORK/b")
  [ "$da" = "$db" ] || fail "digests differ: $da vs $db"
  echo "actuator faults: $(awk -F, '$3 == "actuator_fault" { printf "agent %s at %s s; ", $4, $1 }' "$WORK/a/telemetry/events.csv")digest $da twice"
}

# A hexagon variant with agent 2 (slot 3 at seed 1) killed for good at
# 30 s, its re-plan due after grace_s 10 s (docs/architecture.md,
# "Re-planning around an agent that is out"); liveliness 10 s so that a
# loaded host loses no agent outside the schedule (no digest changes).
# replan_variant SCENARIO OUT
replan_variant() {
  sed 's/^formation: {\(.*\)}$/formation: {\1, grace_s: 10}/' "$1" > "$2"
  echo 'timeouts: {liveliness_s: 10}' >> "$2"
  echo 'faults: [{t: 30, kind: kill, agent: 2, name: "agent 2 lost for good"}]' >> "$2"
}

# With a spare (hexagon-assembly-spare: agent 7): the re-plan at 40 s gives
# slot 3 to agent 7, which docks where agent 2 should have: the whole ring,
# every latch, twice with the same digest.
case_replan_spare_ring() {
  replan_variant "$SCENARIOS/hexagon-assembly-spare.yaml" "$WORK/f.yaml"
  local r
  for r in a b; do
    run_ok "$WORK/f.yaml" "$WORK/$r"
    [ "$(summary .formation.complete "$WORK/$r")" = true ] || fail "run $r: ring not complete"
    [ "$(summary .formation.edges "$WORK/$r")" -eq 6 ] || fail "run $r: edges"
    [ "$(summary .formation.edges_latched "$WORK/$r")" -eq 6 ] || fail "run $r: latches"
    [ "$(summary .formation.degraded "$WORK/$r")" = false ] || fail "run $r: degraded"
    [ "$(summary '.formation.replans[0].filled[0].agent' "$WORK/$r")" = 7 ] || fail "run $r: slot not to the spare"
    [ "$(summary '.formation.replans[0].filled[0].slot' "$WORK/$r")" = 3 ] || fail "run $r: not slot 3"
    [ "$(summary '.formation.slots[] | select(.agent == 7) | .slot' "$WORK/$r")" = 3 ] || fail "run $r: slots"
    [ "$(count_events replan_due "$WORK/$r")" -eq 1 ] || fail "run $r: replan_due"
    grep -q ',400,replan_due,0,.*revision=1 state_tick=400 effect_tick=401 out=2' "$WORK/$r/telemetry/events.csv" ||
      fail "run $r: replan_due not at tick 400"
    [ "$(count_events replan_in_force "$WORK/$r")" -eq 1 ] || fail "run $r: replan_in_force"
    [ "$(awk -F, '$3 == "latch" && ($4 == 7 || $6 == 7)' "$WORK/$r/telemetry/events.csv" | wc -l)" -eq 2 ] ||
      fail "run $r: the spare made not 2 latches"
    [ "$(count_events collision "$WORK/$r")" -eq 0 ] || fail "run $r: a collision"
  done
  local da db; da=$(summary .state_digest "$WORK/a"); db=$(summary .state_digest "$WORK/b")
  [ "$da" = "$db" ] || fail "digests differ: $da vs $db"
  echo "re-plan with a spare: ring complete at $(summary .formation.complete_at_s "$WORK/a") s, spare dv $(summary '.formation.replans[0].filled[0].delta_v_mps' "$WORK/a") m/s, digest $da twice"
}

# Without a spare: the survivors complete the open chain of five (slot 3
# given up, its two edges dropped), the run a degraded success (exit 0),
# twice with the same digest.
case_replan_degraded_chain() {
  replan_variant "$SCENARIOS/hexagon-assembly.yaml" "$WORK/f.yaml"
  local r
  for r in a b; do
    expect_exit 0 "$SD" run "$WORK/f.yaml" --out "$WORK/$r" --domain "$DOMAIN" --quiet --no-plots > /dev/null
    [ "$(summary .completed "$WORK/$r")" = true ] || fail "run $r: not completed"
    [ "$(summary .reason "$WORK/$r")" = "success (degraded: slot 3 missing)" ] || fail "run $r: reason $(summary .reason "$WORK/$r")"
    [ "$(summary .formation.complete "$WORK/$r")" = true ] || fail "run $r: chain not complete"
    [ "$(summary .formation.degraded "$WORK/$r")" = true ] || fail "run $r: not degraded"
    [ "$(jq -c .formation.missing_slots "$WORK/$r/summary.json")" = "[3]" ] || fail "run $r: missing_slots"
    [ "$(summary .formation.edges "$WORK/$r")" -eq 4 ] || fail "run $r: edges"
    [ "$(summary .formation.edges_latched "$WORK/$r")" -eq 4 ] || fail "run $r: latches"
    [ "$(count_events latch "$WORK/$r")" -eq 4 ] || fail "run $r: expected 4 latch events"
    [ "$(count_events collision "$WORK/$r")" -eq 0 ] || fail "run $r: a collision"
  done
  local da db; da=$(summary .state_digest "$WORK/a"); db=$(summary .state_digest "$WORK/b")
  [ "$da" = "$db" ] || fail "digests differ: $da vs $db"
  echo "re-plan without a spare: chain of five complete at $(summary .formation.complete_at_s "$WORK/a") s, digest $da twice"
}

declare -A case_timeout_s=([fault_port_failover]=300 [replan_spare_ring]=300 [replan_degraded_chain]=300 [fault_hexagon_kill_restart]=400 [fault_hexagon_resume_latched]=400 [fault_kill_hang_twice]=200 [hexagon_assembly]=400 [honeycomb_24]=900 [hexagon_assembly_estimated]=600)
if [ "${1:-}" = --list ]; then
  declare -F | awk '$3 ~ /^case_/ { print substr($3, 6) }' |
    while read -r c; do echo "$c ${case_timeout_s[$c]:-120}"; done
  exit 0
fi
. "$(dirname "$0")/lib.sh"
SD="$BIN/swarmdock"
"case_$1"
