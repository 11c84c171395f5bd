#!/usr/bin/env bash
# deploy/rate-compare.sh — is a scenario's physics rate accurate enough?
# Runs SCENARIO as it is (its physics_hz) and a copy with physics_hz set to
# REF_HZ (default 1000), then compares the two runs' telemetry: per agent
# the largest distance between the two bus trajectories over the ticks both
# ran (truth.csv, every control tick) and when, the distance at the end and
# the largest attitude difference; per latch the capture time, the relative
# speed at capture and the peak (tick-mean) load; the outcome, completion
# time, propellant and collisions.  Not a test: prints Markdown tables
# (docs/validation.md and the scenario files quote them).
#
#   deploy/rate-compare.sh orchestrator/scenarios/hexagon-assembly.yaml
#   deploy/rate-compare.sh SCENARIO 2000          # another reference rate
#   deploy/rate-compare.sh --dirs RUN_A RUN_B     # compare two finished runs
#                                                 # (e.g. two builds), A as "run"
#
# Environment: RATE_DOMAIN (DDS domain, default 213), KEEP=DIR keeps both run
# directories under DIR, BIN=DIR the binaries (default build/bin).  Figures are not drawn (--no-plots):
# plotting many agents' telemetry takes longer than the runs.
set -euo pipefail
export LC_ALL=C
top=$(cd "$(dirname "$0")/.." && pwd)
bin=${BIN:-$top/build/bin}
work=$(mktemp -d "${TMPDIR:-/tmp}/swarmdock-rate.XXXXXX")
trap 'rm -rf "$work"' EXIT

usage() { echo "usage: deploy/rate-compare.sh SCENARIO [REF_HZ] | --dirs RUN_A RUN_B" >&2; exit 2; }

# compare A B LABEL_A LABEL_B: the tables
compare() {
  local a=$1 b=$2 la=$3 lb=$4
  for d in "$a" "$b"; do
    [ -f "$d/summary.json" ] && [ -f "$d/telemetry/truth.csv" ] || { echo "rate-compare: $d is not a run directory" >&2; exit 2; }
  done
  echo "| | $la | $lb |"
  echo "|---|---|---|"
  for f in "reason" "physics_hz" "sim_time_s" "real_time_factor" "formation.complete_at_s" "formation.max_edge_error_m" \
           "formation.max_internal_load_N" "propellant_g" "collisions" "state_digest"; do
    row="| $f"
    for d in "$a" "$b"; do
      v=$(jq -r --arg f "$f" '
        if $f == "propellant_g" then ([.agents[].propellant_kg] | add * 1e3 * 1e4 | round / 1e4)
        elif $f == "collisions" then ([.agents[].collisions // 0] | add)
        else (getpath($f | split(".")) // "-") end
        | if type == "number" and (. != (. | floor)) then (. * 1e4 | round / 1e4) else . end' "$d/summary.json")
      row="$row | $v"
    done
    echo "$row |"
  done
  echo
  echo "Latches (matched by agents and ports): capture time, relative speed at capture, peak tick-mean load."
  echo
  echo "| latch | capture $la [s] | capture $lb [s] | speed $la [cm/s] | speed $lb [cm/s] | peak load $la [N] | peak load $lb [N] |"
  echo "|---|---|---|---|---|---|---|"
  for s in a b; do
    d=$a
    [ "$s" = a ] || d=$b
    jq -r '.latches[] | ["\(.agents[0]).\(.ports[0])-\(.agents[1]).\(.ports[1])", .capture_t_s, .capture_relative_speed_mps, .peak_load_N] | @tsv' \
      "$d/summary.json" | sort > "$work/latch-$s"
  done
  join -t $'\t' -a 1 -a 2 -e - -o 0,1.2,2.2,1.3,2.3,1.4,2.4 "$work/latch-a" "$work/latch-b" |
    awk -F'\t' 'function f(x, s, p) { return x == "-" ? "-" : sprintf(p, x * s) }
      { printf "| %s | %s | %s | %s | %s | %s | %s |\n", $1, f($2, 1, "%.1f"), f($3, 1, "%.1f"),
               f($4, 100, "%.2f"), f($5, 100, "%.2f"), f($6, 1, "%.4f"), f($7, 1, "%.4f") }'
  echo
  echo "Bus trajectories, over the ticks both ran: largest position difference and when, at the last common tick, largest attitude difference."
  echo
  echo "| agent | max position difference [mm] | at t [s] | last common tick [mm] | max attitude difference [mrad] |"
  echo "|---|---|---|---|---|"
  # truth.csv: t_s,tick,agent,x_m,y_m,z_m,qw,qx,qy,qz,...
  awk -F, 'NR == FNR { if (FNR > 1) { k = $2 "," $3; x[k] = $4; y[k] = $5; z[k] = $6; q0[k] = $7; q1[k] = $8; q2[k] = $9; q3[k] = $10 } next }
    FNR > 1 {
      k = $2 "," $3; if (!(k in x)) next
      a = $3; dx = $4 - x[k]; dy = $5 - y[k]; dz = $6 - z[k]; d = sqrt(dx * dx + dy * dy + dz * dz)
      c = $7 * q0[k] + $8 * q1[k] + $9 * q2[k] + $10 * q3[k]; if (c < 0) c = -c; if (c > 1) c = 1
      ang = 2 * atan2(sqrt(1 - c * c), c)
      if (!(a in m) || d > m[a]) { m[a] = d; tm[a] = $1 }
      if (!(a in ma) || ang > ma[a]) ma[a] = ang
      if (!(a in lt) || $2 + 0 >= lt[a]) { lt[a] = $2 + 0; last[a] = d }
    }
    END {
      for (a in m) {
        printf "| %d | %.3f | %.1f | %.3f | %.3f |\n", a, 1e3 * m[a], tm[a], 1e3 * last[a], 1e3 * ma[a]
        if (m[a] > mm) { mm = m[a]; am = a; tmm = tm[a] }
      }
      printf "worst %d %.3f %.1f\n", am, 1e3 * mm, tmm > "/dev/stderr"
    }' "$a/telemetry/truth.csv" "$b/telemetry/truth.csv" 2> "$work/worst" | sort -t'|' -k2 -n
  read -r _ am mm tmm < "$work/worst"
  echo
  echo "Largest position difference over all agents: $mm mm (agent $am, t = $tmm s)."
}

if [ "${1:-}" = "--dirs" ]; then
  [ $# -eq 3 ] || usage
  compare "$2" "$3" "$(basename "$2")" "$(basename "$3")"
  exit 0
fi
[ $# -ge 1 ] && [ $# -le 2 ] || usage
src=$1
ref=${2:-1000}
[ -f "$src" ] || { echo "rate-compare: $src: no such file" >&2; exit 2; }
[ -n "${BIN:-}" ] || "$top/deploy/setup.sh" > /dev/null
domain=${RATE_DOMAIN:-213}
out=${KEEP:-$work}
mkdir -p "$out"
name=$(basename "$src" .yaml)
# the copy at REF_HZ: physics_hz replaced, or added after the name
if grep -q '^physics_hz:' "$src"; then
  sed "s/^physics_hz:.*/physics_hz: $ref/" "$src" > "$work/$name-$ref.yaml"
else
  sed "/^name:/a physics_hz: $ref" "$src" > "$work/$name-$ref.yaml"
fi
"$bin/swarmdock" check "$work/$name-$ref.yaml" > /dev/null
hz=$("$bin/swarmdock" check "$src" | awk '/^physics_hz:/ { print $2 }')
[ "$hz" != "$ref" ] || { echo "rate-compare: $src already runs at $ref Hz" >&2; exit 2; }
echo "swarmdock rate comparison, $(date -u +%Y-%m-%dT%H:%MZ): $name at $hz Hz against $ref Hz"
echo
for case in "$hz" "$ref"; do
  f=$src
  [ "$case" = "$hz" ] || f=$work/$name-$ref.yaml
  rm -rf "$out/$name-$case"
  "$bin/swarmdock" run "$f" --out "$out/$name-$case" --force --domain "$domain" --quiet --no-plots > /dev/null ||
    echo "rate-compare: the $case Hz run did not complete (see $out/$name-$case/log.txt)" >&2
done
compare "$out/$name-$hz" "$out/$name-$ref" "$hz Hz" "$ref Hz"
