#!/usr/bin/env bash
# deploy/test.sh — set up if needed, then run every test (ctest, one per
# core at a time; each test has its own timeout and its own DDS domain).
# Extra arguments go to ctest (e.g. -R system).
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
"$top/deploy/setup.sh"
cd "$top/build"
exec ctest --output-on-failure -j "$(nproc)" "$@"
