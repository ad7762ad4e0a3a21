#!/usr/bin/env bash
# Lays out the C++ sources with clang-format and the repository's .clang-format, or with --check
# lists the files whose layout differs and exits 1 (what .ci/run runs). The layout is
# clang-format 14's (Debian bookworm); another version may lay out a few lines differently.
#   scripts/format.sh            format every tracked .cpp and .hpp in place
#   scripts/format.sh --check    change nothing; fail naming the files that need it
set -euo pipefail
cd "$(dirname "$0")/.."
if [[ ${1:-} == -h || ${1:-} == --help ]]; then sed -n 2,6p "$0" | sed 's/^# \{0,1\}//'; exit 0; fi
if [[ $# -gt 1 || ( $# -eq 1 && $1 != --check ) ]]; then echo "usage: scripts/format.sh [--check]" >&2; exit 2; fi
fmt=$(command -v clang-format-14 || command -v clang-format || true)
if [[ -z $fmt ]]; then echo "scripts/format.sh: clang-format not found (Debian package clang-format)" >&2; exit 1; fi
mapfile -t files < <(git ls-files '*.cpp' '*.hpp')
if [[ ${1:-} != --check ]]; then "$fmt" -i "${files[@]}"; exit 0; fi
bad=0
for f in "${files[@]}"; do
  if ! "$fmt" "$f" | cmp -s - "$f"; then echo "needs formatting: $f (scripts/format.sh)"; bad=1; fi
done
exit $bad
