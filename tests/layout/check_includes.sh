#!/usr/bin/env bash
# check_includes.sh ROOT — the layout rules of the source tree (see
# docs/architecture.md, "Module map"), read from every #include line:
#   * model/ holds pure C (no .cpp) and includes only model/ headers and
#     no DDS, Bullet, OctoMap or Eigen header;
#   * idl/ includes only idl/ headers (and Cyclone's);
#   * world/, agents/ and orchestrator/ include their own headers, idl/ and
#     model/, never one another's;
#   * no file includes a .cpp, and a quoted include names exactly one
#     header of the tree (a name in two folders is ambiguous);
#   * a private header (*_impl.h, *_priv.h, *__*.h) is included only from
#     its own folder (and from tests/).
# Prints "FILE:LINE: what" per violation; exit 1 if any, 0 if none.
#   check_includes.sh --self-test   plants violations in a copy and checks
#                                    that each is reported
set -u

check() {
  local root=$1 bad=0
  cd "$root" || { echo "check_includes: no such directory $root" >&2; return 2; }
  local files
  files=$(find model idl world agents orchestrator tests -type f \
            \( -name '*.c' -o -name '*.h' -o -name '*.cpp' -o -name '*.hpp' \) 2>/dev/null | sort)
  # header basename -> its paths (generated swarm.h belongs to idl/)
  declare -A where=([swarm.h]=idl/swarm.idl)
  local f
  for f in $files; do
    case $f in *.h|*.hpp) local b=${f##*/}; where[$b]="${where[$b]:+${where[$b]} }$f" ;; esac
  done
  for f in $files; do
    local zone=${f%%/*}
    case $f in model/*.cpp|model/*.hpp)
      echo "$f:1: C++ file in model/ (the shared models are pure C)"; bad=1 ;;
    esac
    local line n inc
    while IFS=: read -r n line; do
      if [[ $line =~ ^[[:space:]]*#[[:space:]]*include[[:space:]]*\"([^\"]+)\" ]]; then
        inc=${BASH_REMATCH[1]}
        if [[ $inc == *.cpp || $inc == *.cc ]]; then
          echo "$f:$n: includes a .cpp ($inc): compile it as its own translation unit"; bad=1; continue
        fi
        local target
        if [[ $inc == */* ]]; then
          target=$(realpath -m --relative-to=. "$(dirname "$f")/$inc")
          [ -e "$target" ] || { echo "$f:$n: \"$inc\" is not a file of the tree"; bad=1; continue; }
        else
          local paths=${where[$inc]:-}
          if [ -z "$paths" ]; then echo "$f:$n: \"$inc\" is not a header of the tree"; bad=1; continue; fi
          if [[ $paths == *" "* ]]; then echo "$f:$n: \"$inc\" is ambiguous: $paths"; bad=1; continue; fi
          target=$paths
        fi
        local tz=${target%%/*} tb=${target##*/}
        if [[ $tb == *_impl.h || $tb == *_priv.h || $tb == *__*.h ]] && [ "$zone" != tests ] &&
           [ "$(dirname "$target")" != "$(dirname "$f")" ]; then
          echo "$f:$n: includes $target, private to $(dirname "$target")/"; bad=1
        fi
        case $zone in
          model) [ "$tz" = model ] || { echo "$f:$n: model/ includes $target (model/ uses only model/)"; bad=1; } ;;
          idl) [ "$tz" = idl ] || { echo "$f:$n: idl/ includes $target (idl/ uses only idl/)"; bad=1; } ;;
          world|agents|orchestrator)
            case $tz in "$zone"|idl|model) ;;
              *) echo "$f:$n: $zone/ includes $target (a process folder uses only its own headers, idl/ and model/)"; bad=1 ;;
            esac ;;
          tests) ;;
        esac
      elif [[ $zone == model && $line =~ ^[[:space:]]*#[[:space:]]*include[[:space:]]*\<([^\>]+)\> ]]; then
        inc=${BASH_REMATCH[1]}
        case $inc in
          dds/*|ddsc/*|btBullet*|Bullet*|LinearMath/*|BulletDynamics/*|BulletCollision/*|octomap/*|Eigen/*|eigen3/*)
            echo "$f:$n: model/ includes <$inc> (the shared models use no DDS, Bullet, OctoMap or Eigen)"; bad=1 ;;
        esac
      fi
    done < <(grep -n '^[[:space:]]*#[[:space:]]*include' "$f")
  done
  return $bad
}

self_test() {
  # One copy of the tree with every violation planted at once, each in its
  # own file, and one check: each must be reported, none was before.
  local src tmp out base rc=0
  src=$(cd "$(dirname "$0")/../.." && pwd)
  tmp=$(mktemp -d "${TMPDIR:-/tmp}/layout-selftest.XXXXXX")
  trap 'rm -rf "$tmp"' RETURN
  for d in model idl world agents orchestrator tests; do cp -r "$src/$d" "$tmp/"; done
  base=$(check "$tmp")
  # each plant: file, the line appended, the text expected in the report
  local plants=(
    "model/orbit/orbit.c|#include \"phys.h\"|model/orbit/orbit.c:.*model/ includes world/phys.h"
    "model/magnet/magnet.c|#include <dds/dds.h>|model/magnet/magnet.c:.*<dds/dds.h>"
    "model/math/vec.c|#include \"sd_dds.h\"|model/math/vec.c:.*model/ includes idl/sd_dds.h"
    "world/dock.c|#include \"guid.h\"|world/dock.c:.*world/ includes agents/gnc/guid.h"
    "agents/main.c|#include \"record.h\"|agents/main.c:.*agents/ includes orchestrator/record.h"
    "orchestrator/main.c|#include \"act.h\"|orchestrator/main.c:.*orchestrator/ includes world/act.h"
    "tests/bench/bench_phys.c|#include \"../../world/phys.cpp\"|tests/bench/bench_phys.c:.*includes a .cpp"
    "world/act.c|#include \"no_such_header.h\"|world/act.c:.*not a header of the tree"
    "agents/acodec.c|#include \"fsw_priv.h\"|agents/acodec.c:.*private to agents/fsw/"
    "model/formation/formation.c|#include \"scn__yaml.h\"|model/formation/formation.c:.*private to model/scenario/"
  )
  local p file text want
  for p in "${plants[@]}"; do
    IFS='|' read -r file text want <<< "$p"
    printf '%s\n' "$text" >> "$tmp/$file"
  done
  cp "$src/model/math/att.h" "$tmp/world/att.h"   # an ambiguous name
  : > "$tmp/model/math/x.cpp"                     # C++ in model/
  plants+=("|ambiguous|att.h\" is ambiguous" "|C++|model/math/x.cpp:.*C++ file in model/")
  out=$(check "$tmp"); local c=$?
  [ $c -eq 1 ] || { echo "self-test: check exited $c with violations planted"; rc=1; }
  for p in "${plants[@]}"; do
    IFS='|' read -r file text want <<< "$p"
    if ! grep -q "$want" <<< "$out" || grep -q "$want" <<< "$base"; then
      echo "self-test: '$text' ${file:+in $file }was not reported as /$want/"; rc=1
    fi
  done
  [ $rc -eq 0 ] && echo "self-test: every planted violation reported"
  return $rc
}

case ${1:-} in
  --self-test) self_test ;;
  "") echo "usage: check_includes.sh ROOT | --self-test" >&2; exit 2 ;;
  *) check "$1" ;;
esac
