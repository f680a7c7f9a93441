#!/usr/bin/env bash
# Formatting check run by CTest (tests/CMakeLists.txt, test "clang_format"): every C, C++, CUDA and
# OpenCL source of the tree must be unchanged by clang-format 14 with the repository's
# .clang-format. Usage: cmake/check_format.sh [ROOT]   (ROOT defaults to this script's parent).
# The files are the tracked ones (git ls-files) when ROOT is a git work tree, else every matching
# file outside build*/ and .git. Generated sources live in the build folder, never tracked; add a
# path to `excluded` below should one ever be committed. CLANG_FORMAT=/path/to/clang-format
# overrides the search for clang-format-14, then clang-format.
set -uo pipefail

root="${1:-$(cd "$(dirname "$0")/.." && pwd)}"
cd "$root" || { echo "check_format: cannot enter $root" >&2; exit 2; }

excluded=()  # paths relative to ROOT, e.g. "third_party/foo.h"

cf="${CLANG_FORMAT:-}"
if [ -z "$cf" ]; then
  for c in clang-format-14 clang-format; do
    if command -v "$c" >/dev/null 2>&1; then cf="$(command -v "$c")"; break; fi
  done
fi
if [ -z "$cf" ] || ! "$cf" --version >/dev/null 2>&1; then
  echo "check_format: FAILED: clang-format 14 is not installed (looked for CLANG_FORMAT," \
       "clang-format-14, clang-format). Install it: apt-get install clang-format (Debian 12), or" \
       "run cmake/install_deps.sh." >&2
  exit 1
fi
version="$("$cf" --version)"
major="$(sed -n 's/.*clang-format version \([0-9]*\).*/\1/p' <<<"$version")"
if [ "$major" != "14" ]; then
  echo "check_format: FAILED: $cf is '$version'; the tree is formatted with clang-format 14," \
       "and other versions format differently. Set CLANG_FORMAT to a clang-format 14." >&2
  exit 1
fi

patterns=('*.h' '*.hpp' '*.c' '*.cpp' '*.cu' '*.cuh' '*.cl')
files=()
if command -v git >/dev/null 2>&1 && [ "$(git rev-parse --show-toplevel 2>/dev/null)" = "$(pwd -P)" ]; then
  while IFS= read -r f; do files+=("$f"); done < <(git ls-files -- "${patterns[@]}")
else
  name_args=()
  for p in "${patterns[@]}"; do name_args+=(-o -name "$p"); done
  while IFS= read -r f; do files+=("${f#./}"); done < <(
    find . \( -path './build*' -o -path './.git' \) -prune -o -type f \( "${name_args[@]:1}" \) -print |
      LC_ALL=C sort)
fi

bad=()
checked=0
for f in "${files[@]}"; do
  for x in "${excluded[@]}"; do [ "$f" = "$x" ] && continue 2; done
  [ -f "$f" ] || continue  # deleted in the work tree but still in the index
  checked=$((checked + 1))
  "$cf" --dry-run --Werror --style=file "$f" >/dev/null 2>&1 || bad+=("$f")
done

if [ "$checked" -eq 0 ]; then
  echo "check_format: FAILED: no source files found under $root" >&2
  exit 1
fi
if [ ${#bad[@]} -gt 0 ]; then
  echo "check_format: FAILED: ${#bad[@]} of $checked files are not formatted with $cf ($version):"
  printf '  %s\n' "${bad[@]}"
  echo "Fix with: $cf -i --style=file FILE..."
  exit 1
fi
echo "check_format: $checked files formatted ($version)"
