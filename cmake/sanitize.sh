#!/usr/bin/env bash
# The whole test suite under AddressSanitizer (with LeakSanitizer) and UndefinedBehaviorSanitizer
#: installs the Debian packages the tests need (as cmake/setup.sh test; g++ brings
# libasan and libubsan), builds the asan-ubsan preset (-O1, assertions on, bench/ left out) in
# build/asan-ubsan and runs every test there, two at a time. Any sanitizer report fails the test
# that triggered it (-fno-sanitize-recover, halt_on_error), hence the job.
# -Wmaybe-uninitialized stays a warning, not an error, in this build only: at -O1 with the
# sanitizers GCC 12 reports it inside libstdc++'s <regex> (std::function in _State), a false
# positive of its flow analysis that the release build (-O3) does not show.
#
#   bash cmake/sanitize.sh
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

# The packages of `cmake/setup.sh test`.
source cmake/packages.sh
torsim_install sanitize "${torsim_build_packages[@]}" "${torsim_test_packages[@]}"

started=$(date +%s)
cmake --preset asan-ubsan >/dev/null
cmake --build --preset asan-ubsan
built=$(date +%s)
ctest --preset asan-ubsan -j 2
finished=$(date +%s)
echo "torsim sanitize: build $((built - started)) s, tests $((finished - built)) s" >&2
