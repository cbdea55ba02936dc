#!/usr/bin/env bash
# clang-tidy (.clang-tidy: bugprone, naming) on the C++ sources a change touches; CI runs it
# on the files of the last commit. Needs the release build's compile_commands.json
# (bash cmake/setup.sh test makes it).
#
#   bash cmake/tidy.sh [BASE]     files changed since BASE (default HEAD~1; "all": every source)
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
source cmake/packages.sh
torsim_install tidy clang-tidy
base="${1:-HEAD~1}"
db=build/release/compile_commands.json
[ -f "$db" ] || { echo "tidy: $db missing: run bash cmake/setup.sh test first" >&2; exit 2; }
if [ "$base" = all ]; then
  mapfile -t changed < <(git ls-files '*.cpp' '*.hpp')
else
  git rev-parse -q --verify "$base^{commit}" >/dev/null || base=$(git rev-list --max-parents=0 HEAD)
  mapfile -t changed < <(git diff --name-only --diff-filter=AMR "$base" -- '*.cpp' '*.hpp')
fi
# A changed header is checked through the sources that include it (HeaderFilterRegex); a source
# is checked when it is in the compilation database (the fuzz targets and tests/data are not).
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# Without a compiler launcher (ccache) in front of the compiler, which clang-tidy would take
# for the compiler, and without GCC's link-time optimisation flags, which clang rejects
# (pybind11 adds -flto -fno-fat-lto-objects to the Python module; tidy does not link).
sed -E 's#"command": "[^ "]*ccache #"command": "#; s# -fno-fat-lto-objects##g; s# -flto(=[a-z0-9]+)?##g' \
  "$db" >"$tmp/compile_commands.json"
sources=()
for f in "${changed[@]}"; do
  case "$f" in
    *.hpp)
      while IFS= read -r s; do sources+=("$s"); done < <(git grep -l "#include \"$f\"" -- '*.cpp' || true)
      [ -f "${f%.hpp}.cpp" ] && sources+=("${f%.hpp}.cpp")
      ;;
    *.cpp) [ -f "$f" ] && sources+=("$f") ;;
  esac
done
mapfile -t sources < <(printf '%s\n' "${sources[@]}" | sort -u | while read -r s; do
  [ -n "$s" ] && grep -q "\"file\": \"$PWD/$s\"" "$tmp/compile_commands.json" && echo "$s"; done || true)
if ((${#sources[@]} == 0)); then
  echo "tidy: no C++ source changed since $base"
  exit 0
fi
echo "tidy: ${#sources[@]} sources (changed since $base)" >&2
printf '%s\n' "${sources[@]}" | xargs -P "$(nproc)" -n 4 clang-tidy -p "$tmp" --quiet
echo "tidy: ${#sources[@]} sources clean"
