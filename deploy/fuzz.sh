#!/usr/bin/env bash
# deploy/fuzz.sh — the libFuzzer targets (tests/fuzz, docs/testing.md
# "Fuzzing"): a clang build of their own with ASan and UBSan, then each
# target fuzzed from its seeds and its regression inputs.
#
#   deploy/fuzz.sh                 build, run each target for RUNS executions
#                                  (default 10^6): executions, coverage, crashes
#   deploy/fuzz.sh --build         build only (the ctest fixture fuzz.build)
#   deploy/fuzz.sh --smoke TARGET  replay tests/fuzz/regress/TARGET, then fuzz
#                                  for TIME s (default 20): the ctest cases
#   deploy/fuzz.sh [--runs N] [--time S] [TARGET...]
#                                  TARGET: scenario, command (default both)
# Environment: FUZZ_BUILD (default build/fuzz), JOBS (build, default 2).
# Exit 0 when no target crashed, 1 on a crash (its input kept under
# FUZZ_BUILD/artifacts/), 2 on bad usage, 3 when the build failed.
set -uo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
fb=${FUZZ_BUILD:-$top/build/fuzz}
runs=1000000 time_s="" mode=bench targets=()
while [ $# -gt 0 ]; do
  case $1 in
    --build) mode=build ;;
    --smoke) mode=smoke; time_s=${TIME:-20} ;;
    --runs) runs=${2:?}; shift ;;
    --time) time_s=${2:?}; shift ;;
    scenario|command) targets+=("$1") ;;
    *) echo "fuzz.sh: $1: unknown argument (see the header of $0)" >&2; exit 2 ;;
  esac
  shift
done
[ ${#targets[@]} -gt 0 ] || targets=(scenario command)

build() {
  local launcher=()
  command -v ccache > /dev/null && launcher=(-DCMAKE_C_COMPILER_LAUNCHER=ccache -DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
  # -O1 -g and no NDEBUG: the asserts stay armed
  if [ ! -f "$fb/CMakeCache.txt" ]; then
    cmake -S "$top" -B "$fb" -DSD_FUZZ=ON -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
      -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -g" \
      -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g" "${launcher[@]}" > "$fb.configure.log" 2>&1 ||
      { cat "$fb.configure.log" >&2; echo "fuzz.sh: configure failed" >&2; return 3; }
  fi
  cmake --build "$fb" --target fuzz_targets -j "${JOBS:-2}" > "$fb.build.log" 2>&1 ||
    { tail -40 "$fb.build.log" >&2; echo "fuzz.sh: build failed (see $fb.build.log)" >&2; return 3; }
  echo "[fuzz] built $fb/bin/fuzz_scenario, $fb/bin/fuzz_command"
}

# The options of each target: its dictionary, its largest input.
opts() {
  case $1 in
    scenario) echo "-dict=$top/tests/fuzz/scenario.dict -max_len=16384" ;;
    command) echo "-max_len=4096" ;;
  esac
}

# Seeds into a fresh corpus: the shipped scenarios for the parser, and
# every regression input.
corpus() { # corpus TARGET DIR
  rm -rf "$2"; mkdir -p "$2"
  [ "$1" = scenario ] && cp "$top"/orchestrator/scenarios/*.yaml "$2"/
  find "$top/tests/fuzz/seeds/$1" -type f -exec cp {} "$2"/ \; 2> /dev/null
  find "$top/tests/fuzz/regress/$1" -type f ! -name README.md -exec cp {} "$2"/ \; 2> /dev/null
  return 0
}

# Replay the regression inputs (each once): 0 when none crashes.
replay() { # replay TARGET
  local bin=$fb/bin/fuzz_$1 files
  files=$(find "$top/tests/fuzz/regress/$1" -type f ! -name README.md 2> /dev/null | sort)
  [ -n "$files" ] || { echo "[fuzz] $1: no regression inputs"; return 0; }
  # shellcheck disable=SC2086
  if "$bin" $files > "$fb/replay-$1.log" 2>&1; then
    echo "[fuzz] $1: $(echo "$files" | wc -l) regression inputs replayed, no crash"
  else
    tail -40 "$fb/replay-$1.log"; echo "[fuzz] $1: a regression input crashes (see above)"; return 1
  fi
}

# Fuzz one target; one report line from libFuzzer's final stats.
fuzz() { # fuzz TARGET
  local t=$1 bin=$fb/bin/fuzz_$1 log=$fb/fuzz-$1.log art=$fb/artifacts/$1/ limit
  rm -rf "$art"; mkdir -p "$art"
  corpus "$t" "$fb/corpus/$t"
  if [ -n "$time_s" ]; then limit=-max_total_time=$time_s; else limit=-runs=$runs; fi
  local t0; t0=$(date +%s.%N)
  # shellcheck disable=SC2046
  "$bin" $limit $(opts "$t") -timeout=10 -print_final_stats=1 -artifact_prefix="$art" \
    "$fb/corpus/$t" > "$log" 2>&1
  local rc=$? wall; wall=$(awk -v a="$t0" -v b="$(date +%s.%N)" 'BEGIN { print b - a }')
  local execs cov ft corp crashes
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1 | cut -d' ' -f2)
  ft=$(grep -o 'ft: [0-9]*' "$log" | tail -1 | cut -d' ' -f2)
  corp=$(grep -o 'corp: [0-9]*/[0-9a-zA-Z]*' "$log" | tail -1 | cut -d' ' -f2)
  # crash-, leak-, timeout-, oom- files are failures; a slow-unit- file is
  # an input that took over 10 s once (on a loaded host, often the host)
  crashes=$(find "$art" -type f ! -name 'slow-unit-*' | wc -l)
  slow=$(find "$art" -type f -name 'slow-unit-*' | wc -l)
  printf '[fuzz] %s: %s executions in %.0f s (%s/s), cov %s, ft %s, corpus %s, crashes %s, slow units %s, exit %s\n' \
    "$t" "${execs:-?}" "$wall" "$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)" \
    "${cov:-?}" "${ft:-?}" "${corp:-?}" "$crashes" "$slow" "$rc"
  if [ "$rc" -ne 0 ] || [ "$crashes" -ne 0 ]; then
    grep -m1 -B2 -A25 'ERROR\|deadly signal\|fuzz_[a-z]*: ' "$log" | head -60
    echo "[fuzz] $t: crash; input(s) in $art, log $log"
    return 1
  fi
}

mkdir -p "$(dirname "$fb")"
case $mode in
  build) build; exit $? ;;
  smoke)
    [ -x "$fb/bin/fuzz_${targets[0]}" ] || { echo "fuzz.sh: $fb/bin/fuzz_${targets[0]}: not built (fuzz.sh --build)" >&2; exit 3; }
    code=0
    for t in "${targets[@]}"; do replay "$t" || code=1; fuzz "$t" || code=1; done
    exit $code ;;
  bench)
    build || exit 3
    echo "[fuzz] commit $(git -C "$top" rev-parse --short HEAD 2> /dev/null || echo '?'), clang $(clang -dumpversion)"
    code=0
    for t in "${targets[@]}"; do replay "$t" || code=1; fuzz "$t" || code=1; done
    exit $code ;;
esac
