#!/usr/bin/env bash
# deploy/keeping.sh — formation keeping for one orbit (docs/validation.md,
# "Formation keeping for one orbit", quotes it).  The latched ring
# (orchestrator/scenarios/hexagon-keeping.yaml: assembled with the EHS, then
# flown as one body -- attitude control, the thrusters
# only on the structure's centre of mass) against the same hexagon flown
# unlatched (hexagon-unlatched-keeping.yaml: the same cubesats on the same
# slots, booms folded, each held on its slot by thrusters), over SEEDS
# seeds (default 10).  The window is one orbit from the moment the
# formation is complete (summary.json formation.complete_at_s); delta-v
# and propellant are the actuators' cumulative figures
# (telemetry/actuators.csv) at the window's ends; the wheels' peak is the
# largest |h_i| of any cubesat's wheel over the window as a fraction of the
# scenario's wheel_capacity_Nms (1: a wheel saturated); the attitude drift
# the largest angle of any bus's attitude (truth.csv) from its attitude at
# the window's start.  Prints a Markdown
# table per seed and the mean per cubesat.
#
#   deploy/keeping.sh                      # seeds 1..10
#   SEEDS=2 deploy/keeping.sh
#   FIRST_SEED=6 SEEDS=5 deploy/keeping.sh  # seeds 6..10 (run halves side by side)
#   BIN=dir deploy/keeping.sh              # the swarmdock binaries in dir, as built
#   KEEPING_OUT=dir deploy/keeping.sh      # keep each run's directory in dir
#   KEEPING_LEASE_S=30 deploy/keeping.sh   # the scenarios with timeouts.liveliness_s 30 (a loaded
#                                          # machine: the 1 s lease loses agents that are only slow)
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
if [ -z "${BIN:-}" ]; then "$top/deploy/setup.sh" > /dev/null; fi
bin=${BIN:-$top/build/bin}
seeds=${SEEDS:-10}
first=${FIRST_SEED:-1}
domain=${KEEPING_DOMAIN:-212}
work=$(mktemp -d "${TMPDIR:-/tmp}/swarmdock-keeping.XXXXXX")
trap 'rm -rf "$work"' EXIT
# one orbit at the scenarios' 500 km (model/orbit/orbit.h constants, WGS 84)
T=$(awk 'BEGIN { r = 6378137.0 + 500e3; printf "%.3f", 2 * 3.141592653589793 * sqrt(r * r * r / 3.986004418e14) }')

echo "swarmdock formation keeping over one orbit ($T s), $(date -u +%Y-%m-%dT%H:%MZ), seeds $first..$((first + seeds - 1))"
echo
echo "| seed | latched ring: complete at [s] | delta-v [m/s] | propellant [g] | edge error at the end [m] | wheel peak [capacity] | attitude drift [deg] | unlatched: on station at [s] | delta-v [m/s] | propellant [g] | slot error at the end [m] | wheel peak [capacity] | attitude drift [deg] |"
echo "|---|---|---|---|---|---|---|---|---|---|---|---|---|"
: > "$work/sums"
for seed in $(seq "$first" $((first + seeds - 1))); do
  row="| $seed"
  for case in hexagon-keeping hexagon-unlatched-keeping; do
    out="$work/$case-$seed"
    yaml="$top/orchestrator/scenarios/$case.yaml"
    if [ -n "${KEEPING_LEASE_S:-}" ]; then
      { cat "$yaml"; echo "timeouts: {liveliness_s: $KEEPING_LEASE_S}"; } > "$work/$case.yaml"
      yaml="$work/$case.yaml"
    fi
    "$bin/swarmdock" run "$yaml" --seed "$seed" --out "$out" \
      --domain "$domain" --quiet > /dev/null ||
      { echo "keeping: $case seed $seed did not complete (see $out/log.txt)" >&2; exit 1; }
    at=$(jq -r '.formation.complete_at_s' "$out/summary.json")
    [ "$(jq -r '.formation.complete' "$out/summary.json")" = true ] ||
      { echo "keeping: $case seed $seed: formation not complete at the end" >&2; exit 1; }
    end=$(jq -r '.sim_time_s' "$out/summary.json")
    awk -v a="$at" -v t="$T" -v e="$end" 'BEGIN { exit !(a + t <= e + 1e-6) }' ||
      { echo "keeping: $case seed $seed: complete at $at s leaves less than one orbit before $end s" >&2; exit 1; }
    # per agent: cumulative delta-v and propellant at the window's ends, and
    # the largest wheel momentum |h_i| within it
    cap=$("$bin/swarmdock" check "$top/orchestrator/scenarios/$case.yaml" | awk '$1 == "wheel_capacity_Nms:" && !n++ { print $2 }')
    read -r dv kg hpk < <(awk -F, -v a="$at" -v b="$(awk -v a="$at" -v t="$T" 'BEGIN { printf "%.6f", a + t }')" '
      NR == 1 { for (i = 1; i <= NF; i++) col[$i] = i; next }
      { t = $1; ag = $3
        if (t <= a + 1e-9) { dv0[ag] = $col["delta_v_mps"]; kg0[ag] = $col["propellant_kg"] }
        if (t <= b + 1e-9) { dv1[ag] = $col["delta_v_mps"]; kg1[ag] = $col["propellant_kg"] }
        if (t >= a - 1e-9 && t <= b + 1e-9)
          for (k = 0; k < 3; k++) { h = $col["h" substr("xyz", k + 1, 1) "_B_Nms"]; if (h < 0) h = -h; if (h > hpk) hpk = h } }
      END { for (ag in dv1) { dv += dv1[ag] - dv0[ag]; kg += kg1[ag] - kg0[ag] } printf "%.6f %.9f %.6f\n", dv, kg, hpk }' \
      "$out/telemetry/actuators.csv")
    drift=$(awk -F, -v a="$at" -v b="$(awk -v a="$at" -v t="$T" 'BEGIN { printf "%.6f", a + t }')" '
      NR == 1 { for (i = 1; i <= NF; i++) col[$i] = i; next }
      $1 >= a - 1e-9 && $1 <= b + 1e-9 { ag = $3
        q[0] = $col["qw"]; q[1] = $col["qx"]; q[2] = $col["qy"]; q[3] = $col["qz"]
        if (!(ag in w0)) { w0[ag] = q[0]; x0[ag] = q[1]; y0[ag] = q[2]; z0[ag] = q[3] }
        d = w0[ag] * q[0] + x0[ag] * q[1] + y0[ag] * q[2] + z0[ag] * q[3]; if (d < 0) d = -d; if (d > 1) d = 1
        ang = 2 * atan2(sqrt(1 - d * d), d); if (ang > mx) mx = ang }
      END { printf "%.3f\n", mx * 180 / 3.141592653589793 }' "$out/telemetry/truth.csv")
    err=$(jq -r '.formation.max_edge_error_m' "$out/summary.json")
    row="$row | $(printf '%.1f' "$at") | $(printf '%.4f' "$dv") | $(printf '%.2f' "$(echo "$kg" | awk '{ print $1 * 1e3 }')") | $(printf '%.3f' "$err") | $(awk -v h="$hpk" -v c="$cap" 'BEGIN { printf "%.3f", h / c }') | $drift"
    echo "$case $dv $kg" >> "$work/sums"
    if [ -n "${KEEPING_OUT:-}" ]; then mkdir -p "$KEEPING_OUT" && rm -rf "${KEEPING_OUT:?}/$case-$seed" && mv "$out" "$KEEPING_OUT/"; else rm -rf "$out"; fi
  done
  echo "$row |"
done
echo
awk -v n="$seeds" '{ dv[$1] += $2; kg[$1] += $3 }
  END {
    a = "hexagon-keeping"; b = "hexagon-unlatched-keeping"
    printf "mean over %d seeds, per cubesat over one orbit: latched ring %.4f m/s, %.3f g; unlatched %.4f m/s, %.3f g; ratio %.3f\n",
      n, dv[a] / n / 6, kg[a] / n / 6 * 1e3, dv[b] / n / 6, kg[b] / n / 6 * 1e3, (dv[b] > 0 ? dv[a] / dv[b] : 0)
  }' "$work/sums"
