#!/usr/bin/env bash
# Fuzz torsim's input boundaries: builds tests/fuzz with clang, libFuzzer, ASan and
# UBSan in build/fuzz, then runs
#   fuzz_scenario  the scenario loader and model builder, for 2/3 of SECONDS (default 60), on a
#                  seed corpus of every scenario file of the repository, the malformed corpus and
#                  the benchmark models;
#   fuzz_cli       the command line (engine::run_cli, argv split on NUL bytes), for the other
#                  1/3, on the command lines in tests/fuzz/cli_corpus/.
# A finding (crash, hang > 10 s (scenario) or 30 s (command line), leak, UB, an exception other
# than the documented ones) fails with the reproducer in build/fuzz/findings/; add it to tests/
# as a regression test.
#
#   bash cmake/fuzz.sh [SECONDS]
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
seconds="${1:-60}"

# clang, and the libFuzzer/sanitizer runtimes (libclang-rt-14-dev is only recommended by clang,
# so --no-install-recommends would leave it out).
source cmake/packages.sh
torsim_install fuzz clang libclang-rt-14-dev

cmake -S . -B build/fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ \
  -DTORSIM_FUZZ=ON -DBUILD_TESTING=OFF >/dev/null
cmake --build build/fuzz -j 2 --target fuzz_scenario fuzz_cli

scenario_seconds=$((seconds * 2 / 3))
cli_seconds=$((seconds - scenario_seconds))

corpus=build/fuzz/corpus
mkdir -p "$corpus" build/fuzz/findings
cp scenarios/*.json tests/data/malformed/*.json "$corpus"/
cp bench/models/*.json "$corpus"/
ASAN_OPTIONS=detect_leaks=1 build/fuzz/tests/fuzz/fuzz_scenario "$corpus" \
  -max_total_time="$scenario_seconds" -timeout=10 -rss_limit_mb=2048 -max_len=65536 \
  -artifact_prefix=build/fuzz/findings/ -print_final_stats=1

# The command line: the checked-in seeds, and what earlier runs found, in build/fuzz/cli_corpus.
# Absolute paths: the target works in its own temporary directory (tests/fuzz/fuzz_cli.cpp).
cli_corpus="$PWD/build/fuzz/cli_corpus"
mkdir -p "$cli_corpus"
cp tests/fuzz/cli_corpus/* "$cli_corpus"/
ASAN_OPTIONS=detect_leaks=1 build/fuzz/tests/fuzz/fuzz_cli "$cli_corpus" \
  -max_total_time="$cli_seconds" -timeout=30 -rss_limit_mb=2048 -max_len=1024 -close_fd_mask=3 \
  -artifact_prefix="$PWD/build/fuzz/findings/" -print_final_stats=1
