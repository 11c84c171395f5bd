# lib.sh — helpers of the multi-process tests (sourced by each test script).
# Usage in a test: . lib.sh; BIN=... DOMAIN=... set by the caller.
set -u
BIN=${BIN:?BIN (directory of the built executables) required}
DOMAIN=${DOMAIN:?DOMAIN (the DDS domain of this test) required}
WORK=$(mktemp -d "${TMPDIR:-/tmp}/swarmdock-test.XXXXXX")
PIDS=()
cleanup() {
  for p in "${PIDS[@]}"; do kill -9 "$p" 2>/dev/null; done
  rm -rf "$WORK"
}
trap cleanup EXIT

fail() { echo "FAIL: $*" >&2; exit 1; }

# summary FIELD DIR: a top-level or jq path of summary.json
summary() { jq -r "$1" "$2/summary.json"; }

# count_events KIND DIR [AGENT]
count_events() {
  if [ $# -ge 3 ]; then
    awk -F, -v k="$1" -v a="$3" 'NR > 1 && $3 == k && $4 == a' "$2/telemetry/events.csv" | wc -l
  else
    awk -F, -v k="$1" 'NR > 1 && $3 == k' "$2/telemetry/events.csv" | wc -l
  fi
}

# expect_exit CODE CMD...: run CMD, check its exit code
expect_exit() {
  local want=$1; shift
  "$@"; local got=$?
  [ "$got" -eq "$want" ] || fail "'$*' exited $got, expected $want"
}

# scenario NAME AGENTS DURATION [LATENCY] [EXTRA-YAML]: a file with AGENTS
# cubesats on a line 2 m apart, each with a 0.1 m, 0.05 rad goto of
# DURATION/2 s (at least 20 s keeps it within the 0.1 N thrusters).
scenario() {
  local name=$1 n=$2 dur=$3 lat=${4:-1} extra=${5:-}
  local f="$WORK/$name.yaml"
  {
    echo "name: $name"
    echo "seed: 7"
    echo "duration_s: $dur"
    echo "command_latency_ticks: $lat"
    echo "navigation: truth"
    echo "agents:"
    for i in $(seq 1 "$n"); do
      echo "  - {id: $i, pose: [$((2 * i)), 0, 0, 0, 0, 0], ehs_ports: 1}"
    done
    echo "tasks:"
    for i in $(seq 1 "$n"); do
      echo "  - {t: 0, agent: $i, goto: {pose: [$((2 * i)), 0.1, 0, 0, 0, 0.05], duration_s: $((dur / 2))}}"
    done
    [ -n "$extra" ] && echo "$extra"
  } > "$f"
  echo "$f"
}
