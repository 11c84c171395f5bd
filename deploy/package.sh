#!/usr/bin/env bash
# deploy/package.sh — the Debian package swarmdock_<version>_<arch>.deb of a
# build directory (CPack, CMakeLists.txt "the Debian package";
# docs/install.md).  Prints the package's path on stdout.
#
#   deploy/package.sh [--no-build] [OUT_DIR]
#   BUILD_DIR=dir deploy/package.sh   package another build directory
#
# Without --no-build it first runs deploy/setup.sh (the Debian packages,
# configure, build); with it, it packages what is built as it is (the test
# does so: it must not relink binaries other tests are running).  The .deb
# goes to OUT_DIR (default: the build directory).
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
build=${BUILD_DIR:-$top/build}
no_build=0
out=""
for a in "$@"; do
  case $a in
    --no-build) no_build=1 ;;
    -h|--help) sed -n '2,12p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    -*) echo "package.sh: unknown option $a (see --help)" >&2; exit 2 ;;
    *) out=$a ;;
  esac
done
out=${out:-$build}

if [ "$no_build" -eq 0 ]; then
  BUILD_DIR=$build "$top/deploy/setup.sh" >&2
fi
if [ ! -f "$build/CPackConfig.cmake" ] || [ ! -x "$build/bin/swarmdock" ]; then
  echo "package.sh: $build is not a configured and built build directory" >&2
  exit 2
fi

version=$("$build/bin/swarmdock" --version | head -1 | cut -d' ' -f2)
deb="$out/swarmdock_${version}_$(dpkg --print-architecture).deb"
mkdir -p "$out"
rm -f "$deb"
# CPack stages the installation under OUT_DIR/_CPack_Packages; it is only
# the package's scratch, removed after.
if ! cpack --config "$build/CPackConfig.cmake" -G DEB -B "$out" > "$out/cpack.log" 2>&1; then
  cat "$out/cpack.log" >&2
  echo "package.sh: cpack failed (the log above, also $out/cpack.log)" >&2
  exit 3
fi
rm -rf "$out/_CPack_Packages"
[ -f "$deb" ] || { echo "package.sh: cpack made no $deb" >&2; cat "$out/cpack.log" >&2; exit 3; }
echo "$deb"
