#!/usr/bin/env bash
# unique_test_names.sh BUILD_DIR — no two ctest cases share a name (several
# programs register under one prefix, e.g. physics.*; a case name given
# twice would run one of them under the other's name).
set -euo pipefail
dups=$(ctest --test-dir "$1" -N | awk '/Test +#[0-9]+:/ { print $3 }' | sort | uniq -d)
if [ -n "$dups" ]; then
  echo "test names registered more than once:" $dups
  exit 1
fi
echo "$(ctest --test-dir "$1" -N | awk '/Test +#[0-9]+:/' | wc -l) test names, all distinct"
