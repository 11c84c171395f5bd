#!/usr/bin/env bash
# deploy/demo.sh — the main job: set up if needed, then run the default
# scenario (embedded DDS on loopback) with progress on the terminal; the
# run directory is printed at the end.  Extra arguments go to `swarmdock run`.
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
"$top/deploy/setup.sh"
scenario=${SCENARIO:-$top/orchestrator/scenarios/hexagon-assembly-estimated.yaml}
cd "$top"
exec "$top/build/bin/swarmdock" run "$scenario" "$@"
