#!/usr/bin/env bash
# deploy/ehs-compare.sh — the controller comparison the paper argues for
# (section III): the same deployment (orchestrator/scenarios/paper-ehs-deploy.yaml)
# run in the full simulator with each J1 controller, J1 tracking error of
# the extension against its trapezoidal reference over the 120 s profile,
# and effort.  Not a test: prints a Markdown table (docs/validation.md,
# "Controller comparison", quotes it).
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
"$top/deploy/setup.sh" > /dev/null
work=$(mktemp -d "${TMPDIR:-/tmp}/swarmdock-ehs.XXXXXX")
trap 'rm -rf "$work"' EXIT
src=$top/orchestrator/scenarios/paper-ehs-deploy.yaml
echo "| J1 controller | RMS error x [mm] | max error x [mm] | final x [m] | final J2 [deg] | max J1 bar force [N] | RMS J1 bar force [N] | done at [s] | bus max force [mN] | bus max torque [mN m] |"
echo "|---|---|---|---|---|---|---|---|---|---|"
for c in pid gain-scheduled mpc; do
  sed "s/controller: gain-scheduled/controller: $c/" "$src" > "$work/$c.yaml"
  "$top/build/bin/swarmdock" run "$work/$c.yaml" --out "$work/$c" --domain "${BENCH_DOMAIN:-215}" --quiet > /dev/null || true
  s="$work/$c/summary.json"
  # reference: x0 + s(t/T) (x1 - x0), 1/3-1/3-1/3 trapezoid, T = 120 s
  err=$(awk -F, -v T=120 -v x1=4.5 'NR == 2 { x0 = $7 }
    NR > 1 && $4 == 0 && $1 <= T {
      u = $1 / T
      if (u < 1/3) s = 2.25 * u * u; else if (u < 2/3) s = 0.25 + 1.5 * (u - 1/3); else s = 1 - 2.25 * (1 - u) ^ 2
      e = $7 - (x0 + s * (x1 - x0)); se += e * e; n++; if (e < 0) e = -e; if (e > m) m = e
      f = $10; sf += f * f; if (f < 0) f = -f; if (f > mf) mf = f }
    END { printf "%.2f %.2f %.3f %.3f", 1000 * sqrt(se / n), 1000 * m, mf, sqrt(sf / n) }' "$work/$c/telemetry/ehs.csv")
  read -r rms max fmax frms <<< "$err"
  jq -r --arg c "$c" --arg rms "$rms" --arg max "$max" --arg fmax "$fmax" --arg frms "$frms" \
    '"| \($c) | \($rms) | \($max) | \(.agents[0].ehs[0].extension_m * 1000 | round / 1000) | \(.agents[0].ehs[0].j2_deg * 100 | round / 100) | \($fmax) | \($frms) | \(if .reason == "success" then (.sim_time_s * 10 | round / 10) else "not done (\(.reason))" end) | \(.agents[0].max_force_N | max * 1e4 | round / 10) | \(.agents[0].max_torque_body_Nm | max * 1e4 | round / 10) |"' "$s"
done
