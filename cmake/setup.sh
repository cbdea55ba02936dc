#!/usr/bin/env bash
# torsim set-up on Debian 12: installs the Debian packages that are missing, builds the
# release preset, then either runs the main job on the default scenario (`run`) or runs
# all tests (`test`). Idempotent: a second call installs nothing and rebuilds only what changed.
#
#   bash cmake/setup.sh run     # set up, build, run the main job on scenarios/genset_6l.json
#                               # (results and report.html in results/genset_6l/)
#   bash cmake/setup.sh test    # set up, build, run every test (ctest)
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

mode="${1:-run}"
case "$mode" in
  run | test) ;;
  *) echo "usage: bash cmake/setup.sh run|test" >&2; exit 2 ;;
esac

# Everything torsim builds with, by Debian package name (see cmake/TorsimDependencies.cmake).
# gnuplot-nox draws the report's plots; chromium renders the report in a test (test only).
packages=(cmake make g++ libeigen3-dev libsundials-dev libfmt-dev nlohmann-json3-dev
          libgtest-dev libcli11-dev gnuplot-nox)
# libopenmpi-dev and openmpi-bin: the MPI backend of `torsim sweep` and its mpirun test.
if [ "$mode" = test ]; then packages+=(chromium fonts-dejavu-core libopenmpi-dev openmpi-bin); fi
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  sudo=""
  if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
  echo "torsim set-up: installing ${missing[*]}" >&2
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >&2
fi

cmake --preset release >/dev/null
cmake --build --preset release

if [ "$mode" = run ]; then
  build/release/torsim run scenarios/genset_6l.json --out results/genset_6l
  echo "torsim set-up: report in results/genset_6l/report.html" >&2
else
  ctest --preset release -j 2
fi
