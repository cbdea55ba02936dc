#!/usr/bin/env bash
# Checks that every C++ file of the repository is formatted as .clang-format says (CI runs it
# first); `bash cmake/format.sh --fix` formats them in place instead.
#
#   bash cmake/format.sh [--fix]
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
source cmake/packages.sh
torsim_install format clang-format
mapfile -t files < <(git ls-files '*.cpp' '*.hpp')
if [ "${1:-}" = "--fix" ]; then
  clang-format -i "${files[@]}"
else
  clang-format --dry-run -Werror "${files[@]}"
  echo "format: ${#files[@]} files formatted as .clang-format says"
fi
