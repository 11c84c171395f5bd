#!/usr/bin/env bash
# deb.sh — the Debian package (docs/install.md): deploy/package.sh
# --no-build makes swarmdock_<version>_<arch>.deb of this build directory,
# its library dependencies declared and none bundled; unpacked into a
# scratch root (dpkg -x: nothing installed, no network), its binaries run
# the paper trajectory and the dock pair by name with the reference
# digests, the build tree's.
# Environment: BIN, BUILD, SRC, DOMAIN (pkglib.sh).
. "$(dirname "$0")/pkglib.sh"
deb=$(BUILD_DIR="$BUILD" "$SRC/deploy/package.sh" --no-build "$WORK/pkg") || fail "package.sh exited $?"
[ "$deb" = "$WORK/pkg/swarmdock_${VERSION}_$(dpkg --print-architecture).deb" ] || fail "package: $deb"
[ "$(dpkg-deb -f "$deb" Package)" = swarmdock ] && [ "$(dpkg-deb -f "$deb" Version)" = "$VERSION" ] ||
  fail "package fields: $(dpkg-deb -f "$deb" Package Version)"
# declared, not bundled: Cyclone DDS, Bullet, OctoMap, libyaml by their
# Debian packages; no shared library inside
deps=$(dpkg-deb -f "$deb" Depends)
for lib in libddsc.so libBulletDynamics-float64.so liboctomap.so libyaml-0.so; do
  so=$(ldd "$BIN/swarmdock-world" "$BIN/swarmdock-agent" "$BIN/swarmdock" | awk -v l="$lib" 'index($1, l) == 1 { print $1; exit }')
  [ -n "$so" ] || fail "$lib: not linked"
  p=$(dpkg -S "$so" 2>/dev/null | head -1 | cut -d: -f1)
  [ -n "$p" ] || fail "$so: of no Debian package"
  echo "$deps" | grep -qE "(^|, )$p( |,|$)" || fail "Depends ($deps) lacks $p ($so)"
done
dpkg-deb -c "$deb" | grep -q '\.so' && fail "a shared library bundled: $(dpkg-deb -c "$deb" | grep '\.so')"
echo "$(basename "$deb"): Depends: $deps"

dpkg -x "$deb" "$WORK/root" || fail "dpkg -x"
for f in usr/bin/swarmdock usr/bin/swarmdock-world usr/bin/swarmdock-agent usr/share/man/man1/swarmdock.1 \
         usr/share/swarmdock/scenarios/dock-pair.yaml usr/share/doc/swarmdock/CHANGELOG.md; do
  [ -s "$WORK/root/$f" ] || fail "not in the package: $f"
done
installed_run "$WORK/root/usr" paper-trajectory "$WORK/pt"
installed_run "$WORK/root/usr" dock-pair "$WORK/dp"
