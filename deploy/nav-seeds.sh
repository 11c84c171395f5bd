#!/usr/bin/env bash
# deploy/nav-seeds.sh — a campaign, not a test: a formation scenario flown on
# estimated navigation against its truth-navigation twin, seed by seed, and
# the table docs/validation.md quotes ("Formation assembly on estimated
# navigation").
#
#   deploy/nav-seeds.sh                        hexagon-assembly-estimated, seeds 1-20
#   SEEDS="1 2 3" deploy/nav-seeds.sh
#   SCENARIO=orchestrator/scenarios/honeycomb-24-estimated.yaml SEEDS="1 2 3 4 5" deploy/nav-seeds.sh
#
# The truth twin is the same file with `navigation: truth`. Per seed: both
# runs' completion (complete_at_s), total propellant, their ratios, the
# estimated run's collisions, its worst edge length error (complete needs
# 5 cm), and its captures against the envelope (15 mm, 20 deg, 5 cm/s):
# the worst distance, misalignment and speed.
# Targets: completion within 1.3x and propellant within 1.5x of truth, no
# collision, every capture inside the envelope.
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
"$top/deploy/setup.sh" > /dev/null
bin=${NAV_BIN:-$top/build/bin}
scn=${SCENARIO:-$top/orchestrator/scenarios/hexagon-assembly-estimated.yaml}
seeds=${SEEDS:-$(seq 1 20)}
domain=${NAV_DOMAIN:-220}
work=$(mktemp -d "${TMPDIR:-/tmp}/swarmdock-nav.XXXXXX")
trap 'rm -rf "$work"' EXIT
sed 's/^navigation: estimated/navigation: truth/' "$scn" > "$work/truth.yaml"
grep -q '^navigation: truth' "$work/truth.yaml" || { echo "nav-seeds: $scn has no 'navigation: estimated' line" >&2; exit 2; }

q() { jq -r "$1" "$2/summary.json"; }
echo "| seed | truth done [s] | estimated done [s] | time ratio | truth propellant [g] | estimated [g] | ratio | collisions | worst edge [cm] | worst capture: mm, deg, cm/s | digest |"
echo "|---|---|---|---|---|---|---|---|---|---|---|"
n_ok=0; n=0
for s in $seeds; do
  n=$((n + 1))
  "$bin/swarmdock" run "$work/truth.yaml" --seed "$s" --out "$work/t$s" --force --domain "$domain" --quiet --no-plots > /dev/null || true
  "$bin/swarmdock" run "$scn" --seed "$s" --out "$work/e$s" --force --domain "$domain" --quiet --no-plots > /dev/null || true
  if [ ! -s "$work/t$s/summary.json" ] || [ ! -s "$work/e$s/summary.json" ]; then
    echo "| $s | run failed (no summary.json) | | | | | | | | | |"
    continue
  fi
  # a run that failed (an agent lost to the machine's load, say) shows why, and counts as failed
  done_at='if .completed then (.formation.complete_at_s // null | if . == null then "-" else (. * 10 | round / 10) end) else "failed: " + .reason end'
  tt=$(q "$done_at" "$work/t$s"); te=$(q "$done_at" "$work/e$s")
  pt=$(q '[.agents[].propellant_kg] | add * 1000' "$work/t$s"); pe=$(q '[.agents[].propellant_kg] | add * 1000' "$work/e$s")
  col=$(q '[.agents[].collisions] | add' "$work/e$s")
  edge=$(q '(.formation.max_edge_error_m // 0) * 100' "$work/e$s")
  cap=$(q '[.latches[] | .capture_distance_m // 1e9] | max // 0 | . * 1000' "$work/e$s")
  mis=$(q '[.latches[] | .capture_misalignment_deg // 1e9] | max // 0' "$work/e$s")
  spd=$(q '[.latches[] | .capture_relative_speed_mps // 1e9] | max // 0 | . * 100' "$work/e$s")
  dg=$(q '.state_digest' "$work/e$s")
  rt=$(awk -v a="$te" -v b="$tt" 'BEGIN { if (a == "-" || b == "-" || a ~ /^failed/ || b ~ /^failed/) print "-"; else printf "%.2f", a / b }')
  rp=$(awk -v a="$pe" -v b="$pt" 'BEGIN { if (b > 0) printf "%.2f", a / b; else print "-" }')
  ok=$(awk -v rt="$rt" -v rp="$rp" -v c="$col" -v d="$cap" -v m="$mis" -v v="$spd" \
       'BEGIN { print (rt != "-" && rp != "-" && rt <= 1.3 && rp <= 1.5 && c == 0 && d <= 15 && m <= 20 && v <= 5) ? 1 : 0 }')
  n_ok=$((n_ok + ok))
  printf "| %s | %s | %s | %s | %.1f | %.1f | %s | %s | %.2f | %.1f, %.1f, %.1f | %s |\n" "$s" "$tt" "$te" "$rt" "$pt" "$pe" "$rp" "$col" "$edge" "$cap" "$mis" "$spd" "$dg"
done
echo
echo "$n_ok of $n seeds meet every target ($(basename "$scn"), $(git -C "$top" rev-parse --short HEAD 2>/dev/null || echo unknown))"
