#!/usr/bin/env bash
# torsim set-up on Debian 12: installs the Debian packages that are missing, builds the
# release preset (for `run` only the torsim command, not the tests), then either runs the main
# job on the default scenario (`run`) or runs all tests (`test`). Idempotent: a second call
# installs nothing and rebuilds only what changed.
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

source cmake/packages.sh
packages=("${torsim_build_packages[@]}")
if [ "$mode" = test ]; then packages+=("${torsim_test_packages[@]}"); fi
torsim_install set-up "${packages[@]}"

cmake --preset release >/dev/null
if [ "$mode" = run ]; then
  cmake --build --preset release --target torsim  # only what the run needs, not the tests
else
  cmake --build --preset release
fi

if [ "$mode" = run ]; then
  build/release/torsim run scenarios/genset_6l.json --out results/genset_6l
  echo "torsim set-up: report in results/genset_6l/report.html" >&2
else
  ctest --preset release -j 2
fi
