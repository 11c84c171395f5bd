# pkglib.sh — helpers of the packaging tests (install.sh, deb.sh), on top
# of the multi-process tests' lib.sh.  Environment: BIN (the build tree's
# executables), BUILD (the build directory), SRC (the source tree), DOMAIN.
. "$(dirname "${BASH_SOURCE[0]}")/../system/lib.sh"
BUILD=${BUILD:?BUILD (the build directory) required}
SRC=${SRC:?SRC (the source tree) required}
VERSION=$("$BIN/swarmdock" --version | head -1 | cut -d' ' -f2)

# build_id BINARY: the build identity its --version prints, as key=value
# (what summary.json's build.id must be)
build_id() {
  { echo "version=$("$1" --version | head -1 | cut -d' ' -f2)"
    "$1" --version | tail -n +2 | awk '$1 != "flags_text" { print $1 "=" $2 }'; } | paste -sd' '
}

# golden NAME: the reference digest of a shipped scenario, from the system
# tests' one copy (tests/system/system.sh, golden_digest)
golden() {
  local d; d=$(grep -o "\[$1\]=[0-9a-f]\{16\}" "$SRC/tests/system/system.sh" | cut -d= -f2)
  [ -n "$d" ] || fail "no golden digest of $1 in tests/system/system.sh"
  echo "$d"
}

# installed_run PREFIX NAME OUT: run the shipped scenario NAME by name from
# the binaries under PREFIX alone (an empty working directory, a PATH
# without the build tree), check its digest against the reference and its
# build block against the build tree's identity
installed_run() {
  local p=$1 name=$2 out=$3 code
  mkdir -p "$WORK/cwd"
  (cd "$WORK/cwd" && PATH=/usr/bin:/bin "$p/bin/swarmdock" run "$name" --out "$out" --domain "$DOMAIN" \
     --quiet --no-plots > /dev/null); code=$?
  [ "$code" -eq 0 ] || fail "installed $name: exit $code: $(tail -5 "$out/log.txt" 2>/dev/null)"
  local d; d=$(summary .state_digest "$out")
  [ "$d" = "$(golden "$name")" ] || fail "installed $name: digest $d, the build tree's $(golden "$name")"
  [ "$(summary .build.id "$out")" = "$(build_id "$BIN/swarmdock")" ] ||
    fail "installed $name: build $(summary .build.id "$out")"
  [ "$(summary .build.scenario_sha256 "$out")" = "$(sha256sum < "$out/scenario.yaml" | cut -d' ' -f1)" ] ||
    fail "installed $name: scenario_sha256"
  echo "installed $name: digest $d (the reference), $(summary .wall_time_s "$out") s"
}
