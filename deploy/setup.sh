#!/usr/bin/env bash
# deploy/setup.sh — install every Debian package swarmdock needs (when
# missing) and build it (Release) into build/.  Idempotent; uses sudo when
# not root.  Debian 12 (bookworm).
#
#   deploy/setup.sh            install what is missing, configure, build
#   BUILD_DIR=dir deploy/setup.sh   build elsewhere
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
build=${BUILD_DIR:-$top/build}

# What each package is for:
#   build-essential cmake pkg-config   the C11/C++17 toolchain and build
#   cyclonedds-dev cyclonedds-tools    DDS (libddsc, CMake package, idlc)
#   libbullet-dev                      Bullet physics, double precision (bullet-float64)
#   libeigen3-dev                      the EHS MPC's and the EKF's linear algebra
#   liboctomap-dev                     the motion planner's map of the swarm (OctoMap)
#   libyaml-dev                        scenario files
#   gnuplot-nox                        plots/*.png of every run
#   jq                                 the multi-process tests read summary.json
#   dpkg-dev                           the Debian package (deploy/package.sh): dpkg-shlibdeps
#                                      declares its library dependencies
#   man-db                             the test of the installed man pages (man -l)
#   clang libclang-rt-dev              the fuzz targets (deploy/fuzz.sh): clang and its
#                                      libFuzzer, ASan and UBSan runtimes (libclang_rt.*)
packages=(build-essential cmake pkg-config cyclonedds-dev cyclonedds-tools libbullet-dev
          libeigen3-dev liboctomap-dev libyaml-dev gnuplot-nox jq dpkg-dev man-db clang libclang-rt-dev)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "[setup] installing: ${missing[*]}"
  sudo=""
  [ "$(id -u)" -eq 0 ] || sudo="sudo"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

if [ ! -f "$build/CMakeCache.txt" ]; then
  cmake -S "$top" -B "$build" -DCMAKE_BUILD_TYPE=Release
fi
cmake --build "$build" -j "$(nproc)"
echo "[setup] built into $build"
