#!/usr/bin/env bash
# campaign.sh CASE — real `swarmdock campaign` runs (world and agent
# processes on DDS).  Environment: BIN (built executables), DOMAIN (this
# test's DDS domain), SCENARIOS and CAMPAIGNS (the shipped files).
set -u
BIN=${BIN:?BIN required}
DOMAIN=${DOMAIN:?DOMAIN required}
SD="$BIN/swarmdock"
WORK=$(mktemp -d "${TMPDIR:-/tmp}/swarmdock-campaign.XXXXXX")
trap 'rm -rf "$WORK"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

# A one-cubesat scenario: a 0.1 m goto of 10 s in a 20 s run (orbit none).
base() {
  cat > "$WORK/base.yaml" <<YAML
name: camp-base
seed: 1
duration_s: ${1:-20}
physics_hz: 100
control_hz: 10
orbit: none
navigation: truth
agents:
  - {id: 1, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 1}
tasks:
  - {t: 0, agent: 1, goto: {pose: [0.1, 0, 0, 0, 0, 0], duration_s: 10}}
success: {all_tasks_done: true}
YAML
}

# 2 cases x 2 seeds, --jobs 2: the nominal case completes, the short one
# (5 s: the goto cannot end) does not; every run ran, so exit 0.
case_small() {
  base
  cat > "$WORK/c.yaml" <<YAML
name: small
scenario: base.yaml
seeds: 2
cases:
  - {name: nominal, faults: []}
  - {name: short, faults: [], override: {duration_s: 5}}
YAML
  "$SD" campaign "$WORK/c.yaml" --out "$WORK/out" --jobs 2 --domain "$DOMAIN" > "$WORK/stdout" 2> "$WORK/stderr"
  local rc=$?
  [ "$rc" -eq 0 ] || { cat "$WORK/stderr" >&2; fail "campaign exited $rc"; }
  [ "$(cat "$WORK/stdout")" = "$WORK/out" ] || fail "stdout: $(cat "$WORK/stdout")"
  local o="$WORK/out"
  [ "$(wc -l < "$o/campaign.csv")" -eq 5 ] || fail "campaign.csv: $(wc -l < "$o/campaign.csv") lines"
  # one row per (case, seed) in case then seed order, the verdicts as the runs' own
  awk -F, 'NR > 1 {print $1, $2, $3, $4}' "$o/campaign.csv" > "$WORK/rows"
  printf 'nominal 1 0 true\nnominal 2 0 true\nshort 1 1 false\nshort 2 1 false\n' | diff - "$WORK/rows" ||
    fail "campaign.csv rows"
  for r in nominal/seed-1 nominal/seed-2 short/seed-1 short/seed-2; do
    [ -s "$o/$r/summary.json" ] && [ -s "$o/$r/input.yaml" ] || fail "$r: run directory incomplete"
    local d; d=$(jq -r .state_digest "$o/$r/summary.json")
    grep -q "$d" "$o/campaign.csv" || fail "$r: digest $d not in campaign.csv"
  done
  [ "$(jq -r .seed "$o/nominal/seed-2/summary.json")" = 2 ] || fail "seed 2 not run as seed 2"
  [ "$(jq -r .sim_time_s "$o/short/seed-1/summary.json")" = 5 ] || fail "the short case's override"
  [ "$(jq -r '.cases[0].success_rate' "$o/campaign.json")" = 1 ] || fail "nominal success rate"
  [ "$(jq -r '.cases[1].success_rate' "$o/campaign.json")" = 0 ] || fail "short success rate"
  [ "$(jq -r '.cases[0].completion_time_s.n' "$o/campaign.json")" = 2 ] || fail "completion times"
  [ "$(jq -r '.interrupted' "$o/campaign.json")" = false ] || fail "interrupted"
  grep -q '^| nominal | 2 | 0 | 2 | 1.00 \[0.34, 1.00\]' "$o/campaign.md" || fail "campaign.md: $(cat "$o/campaign.md")"
  [ -s "$o/plots/nominal.png" ] && [ -s "$o/plots/short.png" ] || fail "plots missing"
  grep -q '2/4 runs done' "$WORK/stderr" || fail "no progress on stderr"
  # not empty: refused without --force (exit 2), nothing started
  "$SD" campaign "$WORK/c.yaml" --out "$WORK/out" --domain "$DOMAIN" --quiet > /dev/null 2>&1
  [ $? -eq 2 ] || fail "a non-empty --out without --force"
  # an invalid campaign file: one line, exit 2, no directory
  printf 'name: bad\nscenario: base.yaml\nseeds: 2\ncases:\n  - {name: a, faults: [], override: {duration_s: -1}}\n' \
    > "$WORK/bad.yaml"
  "$SD" campaign "$WORK/bad.yaml" --out "$WORK/bad" --domain "$DOMAIN" 2> "$WORK/err"
  [ $? -eq 2 ] || fail "invalid campaign: exit"
  [ "$(wc -l < "$WORK/err")" -eq 1 ] && grep -q "^$WORK/bad.yaml:5: cases\[0\].override.duration_s: " "$WORK/err" ||
    fail "invalid campaign: $(cat "$WORK/err")"
  [ ! -e "$WORK/bad" ] || fail "invalid campaign made its directory"
}

# Ctrl-C: SIGINT after the first run has ended stops the running one, the
# tables hold what finished, exit 1, no process left behind.
case_interrupt() {
  base 4000
  cat > "$WORK/c.yaml" <<YAML
name: stop
scenario: base.yaml
seeds: 3
cases:
  - {name: quick, faults: [], override: {duration_s: 20}}
  - {name: long, faults: [], override: {success: {}}}
YAML
  "$SD" campaign "$WORK/c.yaml" --out "$WORK/out" --jobs 1 --domain "$DOMAIN" --quiet > /dev/null 2> "$WORK/stderr" &
  local pid=$!
  for _ in $(seq 600); do
    grep -q '^end quick seed 1' "$WORK/out/campaign.log" 2> /dev/null && break
    sleep 0.1
  done
  grep -q '^start long seed 1' "$WORK/out/campaign.log" || fail "the long run did not start"
  sleep 1
  kill -INT "$pid"
  wait "$pid"
  local rc=$?
  [ "$rc" -eq 1 ] || fail "interrupted campaign exited $rc"
  [ "$(wc -l < "$WORK/out/campaign.csv")" -eq 2 ] || fail "campaign.csv: $(cat "$WORK/out/campaign.csv")"
  grep -q '^quick,1,0,true,' "$WORK/out/campaign.csv" || fail "the finished run's row"
  [ "$(jq -r .interrupted "$WORK/out/campaign.json")" = true ] || fail "campaign.json interrupted"
  [ "$(jq -r .runs_done "$WORK/out/campaign.json")" = 1 ] || fail "campaign.json runs_done"
  grep -q 'start quick seed 2' "$WORK/out/campaign.log" && fail "a run started after Ctrl-C"
  sleep 1
  pgrep -f -- "--domain $DOMAIN( |$)" > /dev/null && fail "processes left: $(pgrep -af -- "--domain $DOMAIN")"
  return 0
}

# The shipped campaigns are valid: every run's scenario checks (nothing runs).
case_shipped() {
  local n=0
  for f in "${CAMPAIGNS:?}"/*.yaml; do
    "$SD" campaign "$f" --check > "$WORK/check" 2> "$WORK/err" || fail "$f: $(cat "$WORK/err")"
    n=$((n + 1))
  done
  [ "$n" -ge 2 ] || fail "fewer than two shipped campaigns"
}

"case_$1"
