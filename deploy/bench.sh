#!/usr/bin/env bash
# deploy/bench.sh — benchmarks, not tests: timing on a shared machine is
# noisy, so every figure is the median of REPS runs made in this one call.
#
#   deploy/bench.sh              all benchmarks, REPS=5
#   REPS=3 deploy/bench.sh
#   BENCH_BIN=dir deploy/bench.sh   the executables of another build (to
#                                   compare two builds in one call)
#   BENCH_SKIP=honeycomb-54 deploy/bench.sh   leave out cases (names below,
#                                   space-separated)
#
# Prints a Markdown table (docs/benchmarks.md quotes it):
#  * paper-trajectory: real_time_factor as docs/outputs.md defines it
#    (sim time / wall time of the world's stepping loop);
#  * N free-flying agents holding their pose (N = 1, 6, 24), lockstep,
#    200 s of sim time: real-time factor, the world loop per tick, the
#    physics part of it, the lockstep overhead (loop - physics) and the bare
#    DDS round trip world -> N agents -> world on the same topics and QoS
#    (bench_roundtrip), measured in the same call;
#  * paper-ehs-deploy's real-time factor;
#  * the formation scenarios: hexagon-assembly (6 agents) and its twin on
#    estimated navigation, honeycomb-24 and
#    honeycomb-54 (24 and 54 agent processes with the world on this
#    machine's cores), real-time factor and where the world loop went;
#  * phys_step cost per body count (bench_phys) and per cubesat with four
#    EHS folded and deployed, beside a bare Bullet loop of the same bodies
#    (bench_bare).
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
"$top/deploy/setup.sh" > /dev/null
bin=${BENCH_BIN:-$top/build/bin}
skip=" ${BENCH_SKIP:-} "
reps=${REPS:-5}
domain=${BENCH_DOMAIN:-210}
work=$(mktemp -d "${TMPDIR:-/tmp}/swarmdock-bench.XXXXXX")
trap 'rm -rf "$work"' EXIT

median() { sort -g | awk '{ v[NR] = $1 } END { if (NR % 2) print v[(NR + 1) / 2]; else print (v[NR / 2] + v[NR / 2 + 1]) / 2 }'; }

# run_case SCENARIO NAME: REPS runs; sets RTF LOOP PHYS OVER (medians)
run_case() {
  local f=$1 name=$2
  RTF=nan LOOP=nan PHYS=nan OVER=nan
  case $skip in *" $name "*) return 0 ;; esac
  : > "$work/$name.tsv"
  for i in $(seq 1 "$reps"); do
    # --no-plots: a bench reads summary.json only (figures of 24 or 54
    # agents would load the machine for the next run)
    "$bin/swarmdock" run "$f" --out "$work/$name-$i" --domain "$domain" --quiet --no-plots > /dev/null ||
      { echo "bench: $name run $i failed (see $work/$name-$i/log.txt)" >&2; exit 1; }
    jq -r '[.real_time_factor, .loop_us_per_tick, .physics_us_per_tick, .tick_overhead_us] | @tsv' \
      "$work/$name-$i/summary.json" >> "$work/$name.tsv"
    rm -rf "$work/$name-$i"
  done
  RTF=$(cut -f1 "$work/$name.tsv" | median)
  LOOP=$(cut -f2 "$work/$name.tsv" | median)
  PHYS=$(cut -f3 "$work/$name.tsv" | median)
  OVER=$(cut -f4 "$work/$name.tsv" | median)
}

flyers() { # flyers N: N cubesats on a 2 m grid holding their pose for 200 s
  local n=$1 f="$work/flyers-$1.yaml"
  {
    echo "name: flyers-$n"; echo "seed: 1"; echo "duration_s: 200"; echo "navigation: truth"
    echo "agents:"
    for i in $(seq 1 "$n"); do
      echo "  - {id: $i, pose: [$((2 * (i % 5))), $((2 * (i / 5))), 0, 0, 0, 0], ehs_ports: 1}"
    done
  } > "$f"
  echo "$f"
}

echo "swarmdock bench, $(date -u +%Y-%m-%dT%H:%MZ), $(nproc) cores, median of $reps runs, $bin"
echo
echo "| case | real-time factor | world loop [us/tick] | physics [us/tick] | lockstep overhead [us/tick] | bare round trip [us] | overhead / round trip |"
echo "|---|---|---|---|---|---|---|"
run_case "$top/orchestrator/scenarios/paper-trajectory.yaml" paper
printf "| paper-trajectory (1 agent, folded EHS frozen while braked, 500 s) | %.0f | %.1f | %.1f | %.1f | | |\n" "$RTF" "$LOOP" "$PHYS" "$OVER"
run_case "$top/orchestrator/scenarios/paper-ehs-deploy.yaml" ehs
printf "| paper-ehs-deploy (1 agent, 120 s) | %.0f | %.1f | %.1f | %.1f | | |\n" "$RTF" "$LOOP" "$PHYS" "$OVER"
if [ -f "$top/orchestrator/scenarios/dock-pair.yaml" ]; then
  run_case "$top/orchestrator/scenarios/dock-pair.yaml" dock
  printf "| dock-pair (2 agents, orbit cw, capture, hold, undock) | %.0f | %.1f | %.1f | %.1f | | |\n" "$RTF" "$LOOP" "$PHYS" "$OVER"
fi
run_case "$top/orchestrator/scenarios/hexagon-assembly.yaml" hexagon
printf "| hexagon-assembly (6 agents, transit, deploy, 6 latches, 100 Hz) | %.0f | %.1f | %.1f | %.1f | | |\n" "$RTF" "$LOOP" "$PHYS" "$OVER"
run_case "$top/orchestrator/scenarios/hexagon-assembly-estimated.yaml" hexagon-estimated
printf "| hexagon-assembly-estimated (the same on estimated navigation) | %.0f | %.1f | %.1f | %.1f | | |\n" "$RTF" "$LOOP" "$PHYS" "$OVER"
run_case "$top/orchestrator/scenarios/honeycomb-24.yaml" honeycomb-24
printf "| honeycomb-24 (24 agents, 30 latches, 100 Hz) | %.1f | %.1f | %.1f | %.1f | | |\n" "$RTF" "$LOOP" "$PHYS" "$OVER"
run_case "$top/orchestrator/scenarios/honeycomb-54.yaml" honeycomb-54
printf "| honeycomb-54 (54 agents, 72 latches, 100 Hz) | %.2f | %.1f | %.1f | %.1f | | |\n" "$RTF" "$LOOP" "$PHYS" "$OVER"
for n in 1 6 24; do
  run_case "$(flyers "$n")" "flyers-$n"
  : > "$work/rt-$n"
  for i in $(seq 1 "$reps"); do
    "$bin/bench_roundtrip" --agents "$n" --rounds 2000 --domain "$domain" | awk '{ print $6 }' >> "$work/rt-$n"
  done
  RT=$(median < "$work/rt-$n")
  printf "| %d free flyers (200 s) | %.0f | %.1f | %.1f | %.1f | %.1f | %.2f |\n" \
    "$n" "$RTF" "$LOOP" "$PHYS" "$OVER" "$RT" "$(echo "$OVER $RT" | awk '{ print $1 / $2 }')"
done
echo
echo "phys_step alone (bench_phys, median of 5 x 2000 steps), and the same 6 cubesats with"
echo "four EHS each stepped by a bare Bullet loop (bench_bare), this call:"
echo
"$bin/bench_phys" | tee "$work/phys.txt" | sed 's/^/    /'
"$bin/bench_bare" | tee "$work/bare.txt" | sed 's/^/    /'
for st in folded deployed; do
  w=$(awk -v s="$st" '$1 == "ehs4" && $2 == s { print $4 }' "$work/phys.txt")
  b=$(awk -v s="$st" '$1 == "bare" && $3 == s { print $5 }' "$work/bare.txt")
  echo "    world / bare, four EHS $st: $(echo "$w $b" | awk '{ printf "%.2f", $1 / $2 }')"
done
w=$(awk '$1 == "ehs4" && $2 == "frozen" { print $4 }' "$work/phys.txt")
b=$(awk '$1 == "bare" && $3 == "folded" { print $5 }' "$work/bare.txt")
echo "    frozen (phys_freeze) / bare links, four EHS folded: $(echo "$w $b" | awk '{ printf "%.2f", $1 / $2 }')"
echo
echo "End-effector magnets per physics step (bench_magnet: coils, neighbour grid, dipole pairs),"
echo "cubesats on a hexagonal lattice at 10 m, four tips each, this call:"
echo
"$bin/bench_magnet" | sed 's/^/    /'
