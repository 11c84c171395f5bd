#!/usr/bin/env bash
# install.sh — `cmake --install` into a scratch prefix (docs/install.md):
# the layout, every installed binary's --version (the build tree's
# identity), the man pages as man renders them, the shipped scenarios and
# campaigns found by name (a file here first, a name found nowhere exit 2
# with one line), a swarmdock alone in a folder finding the others on PATH,
# and the paper trajectory run from the installed binaries alone with its
# reference digest.
# Environment: BIN, BUILD, SRC, DOMAIN (pkglib.sh).
. "$(dirname "$0")/pkglib.sh"
P="$WORK/prefix"
cmake --install "$BUILD" --prefix "$P" > "$WORK/install.log" 2>&1 || fail "cmake --install: $(tail -3 "$WORK/install.log")"

progs=(swarmdock swarmdock-world swarmdock-agent)
for f in bin/swarmdock bin/swarmdock-world bin/swarmdock-agent \
         share/swarmdock/scenarios/hexagon-assembly.yaml share/swarmdock/campaigns/hexagon-faults.yaml \
         share/doc/swarmdock/README.md share/doc/swarmdock/CHANGELOG.md share/doc/swarmdock/LICENSE \
         share/doc/swarmdock/docs/architecture.md share/doc/swarmdock/docs/install.md \
         share/man/man1/swarmdock.1 share/man/man1/swarmdock-world.1 share/man/man1/swarmdock-agent.1; do
  [ -s "$P/$f" ] || fail "not installed: $f"
done
diff -r "$SRC/orchestrator/scenarios" "$P/share/swarmdock/scenarios" > /dev/null || fail "scenarios differ from the sources'"
diff -r "$SRC/orchestrator/campaigns" "$P/share/swarmdock/campaigns" > /dev/null || fail "campaigns differ from the sources'"

# --version: every installed binary, the build tree's identity
for b in "${progs[@]}"; do
  [ "$("$P/bin/$b" --version | head -1)" = "$b $VERSION" ] || fail "$b --version: $("$P/bin/$b" --version | head -1)"
  [ "$(build_id "$P/bin/$b")" = "$(build_id "$BIN/swarmdock")" ] || fail "$b: another build than the build tree's"
done

# the man pages: groff warns of nothing, man renders the binary's own
# usage line and its build
for b in "${progs[@]}"; do
  page="$P/share/man/man1/$b.1"
  groff -man -Tutf8 -ww -z "$page" 2> "$WORK/groff.txt"
  [ ! -s "$WORK/groff.txt" ] || fail "$b.1: groff: $(head -3 "$WORK/groff.txt")"
  MANWIDTH=100 man -l "$page" > "$WORK/$b.txt" 2> /dev/null || fail "man -l $b.1 exited $?"
  grep -q "^NAME" "$WORK/$b.txt" && grep -q "usage: $b" "$WORK/$b.txt" &&
    grep -q "commit  *[0-9a-f]" "$WORK/$b.txt" || fail "$b.1: no NAME, usage or build: $(head -20 "$WORK/$b.txt")"
done

# by name, from an empty directory with the build tree off PATH
mkdir -p "$WORK/cwd"; cd "$WORK/cwd" || fail "cd"
sd() { PATH=/usr/bin:/bin "$P/bin/swarmdock" "$@"; }
sd check dock-pair > "$WORK/dp.yaml" 2>&1 || fail "check dock-pair: $(cat "$WORK/dp.yaml")"
grep -qx 'name: "dock-pair"' "$WORK/dp.yaml" || fail "check dock-pair: not the shipped scenario"
sd campaign hexagon-faults --check > "$WORK/camp.txt" 2>&1 || fail "campaign hexagon-faults --check: $(tail -3 "$WORK/camp.txt")"
# a file of that name here comes first
sed 's/^name: dock-pair/name: local-pair/' "$P/share/swarmdock/scenarios/dock-pair.yaml" > dock-pair.yaml
sd check dock-pair | grep -qx 'name: "local-pair"' || fail "check dock-pair: the local file was not taken"
rm dock-pair.yaml
# a name found nowhere: exit 2, one line naming the folder and the names in it
out=$(sd run no-such-scenario --out "$WORK/none" 2>&1 > /dev/null); code=$?
[ "$code" -eq 2 ] || fail "run no-such-scenario: exit $code"
[ "$(echo "$out" | wc -l)" -eq 1 ] || fail "run no-such-scenario: not one line: $out"
echo "$out" | grep -qF "swarmdock: no-such-scenario: no such file, nor a shipped scenario of that name in $P/share/swarmdock/scenarios (dock-pair, " ||
  fail "run no-such-scenario: $out"
[ ! -e "$WORK/none" ] || fail "a run directory for a name found nowhere"
out=$(sd campaign no-such-campaign 2>&1 > /dev/null); code=$?
[ "$code" -eq 2 ] || fail "campaign no-such-campaign: exit $code ($out)"
echo "found nowhere: $out"

# a swarmdock alone in its folder finds the world and the agents on PATH
mkdir -p "$WORK/lone" && cp "$P/bin/swarmdock" "$WORK/lone/"
printf 'name: lone\nseed: 1\nduration_s: 20\nnavigation: truth\nagents:\n  - {id: 1, pose: [0, 0, 0, 0, 0, 0], ehs_ports: 0}\n' > lone.yaml
PATH="$P/bin:/usr/bin:/bin" "$WORK/lone/swarmdock" run lone.yaml --out "$WORK/lone-run" --domain "$DOMAIN" --quiet --no-plots \
  > /dev/null 2>&1 || fail "a lone swarmdock with the installed bin/ on PATH: exit $? ($(tail -3 "$WORK/lone-run/log.txt" 2>/dev/null))"

installed_run "$P" paper-trajectory "$WORK/pt"
