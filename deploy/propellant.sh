#!/usr/bin/env bash
# deploy/propellant.sh — EHS-assisted assembly
# (orchestrator/scenarios/hexagon-assembly.yaml: fly to the 10 m ring, the
# booms bridge the rest) against thruster-only assembly
# (thruster-only-assembly.yaml: the same dispersed cubesats, the same
# assignment, flown to the ring drawn in to 1 m with the booms folded), over
# SEEDS seeds (default 10).  Prints a Markdown table of delta-v and
# propellant per cubesat (mean over the six and the seeds) and in total
# (docs/validation.md, "Propellant: EHS-assisted against thruster-only
# assembly", quotes it).
#
#   deploy/propellant.sh            # 10 seeds
#   SEEDS=3 deploy/propellant.sh
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
"$top/deploy/setup.sh" > /dev/null
bin=$top/build/bin
seeds=${SEEDS:-10}
domain=${PROPELLANT_DOMAIN:-211}
work=$(mktemp -d "${TMPDIR:-/tmp}/swarmdock-propellant.XXXXXX")
trap 'rm -rf "$work"' EXIT

echo "swarmdock propellant comparison, $(date -u +%Y-%m-%dT%H:%MZ), $seeds seeds"
echo
echo "| seed | EHS-assisted: complete at [s] | total delta-v [m/s] | total propellant [g] | thruster-only: complete at [s] | total delta-v [m/s] | total propellant [g] |"
echo "|---|---|---|---|---|---|---|"
: > "$work/sums"
for seed in $(seq 1 "$seeds"); do
  row="| $seed"
  for case in hexagon-assembly thruster-only-assembly; do
    out="$work/$case-$seed"
    "$bin/swarmdock" run "$top/orchestrator/scenarios/$case.yaml" --seed "$seed" --out "$out" \
      --domain "$domain" --quiet > /dev/null ||
      { echo "propellant: $case seed $seed did not complete (see $out/log.txt)" >&2; exit 1; }
    read -r at dv kg < <(jq -r '[.formation.complete_at_s, ([.agents[].delta_v_mps] | add),
                                 ([.agents[].propellant_kg] | add)] | @tsv' "$out/summary.json")
    row="$row | $(printf '%.1f' "$at") | $(printf '%.3f' "$dv") | $(printf '%.1f' "$(echo "$kg" | awk '{ print $1 * 1e3 }')")"
    echo "$case $dv $kg" >> "$work/sums"
    rm -rf "$out"
  done
  echo "$row |"
done
echo
awk -v n="$seeds" '{ dv[$1] += $2; kg[$1] += $3 }
  END {
    a = "hexagon-assembly"; b = "thruster-only-assembly"
    printf "mean over %d seeds, per cubesat: EHS-assisted %.4f m/s, %.2f g; thruster-only %.4f m/s, %.2f g; ratio %.3f\n",
      n, dv[a] / n / 6, kg[a] / n / 6 * 1e3, dv[b] / n / 6, kg[b] / n / 6 * 1e3, dv[a] / dv[b]
  }' "$work/sums"
