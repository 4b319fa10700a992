#!/usr/bin/env bash
# Formats the project's C++ with clang-format (.clang-format: VTK's style).
#   Scripts/format.sh          rewrite every file in place
#   Scripts/format.sh --check  list the files that are not formatted (exit 1 if any)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$here"
command -v clang-format >/dev/null || { echo "[format] clang-format not found (Debian package clang-format)" >&2; exit 1; }
mapfile -t files < <(git ls-files '*.h' '*.cpp' '*.cxx' '*.hxx' '*.txx')
if [ "${1:-}" = "--check" ]; then
  bad=0
  for f in "${files[@]}"; do
    if ! clang-format --dry-run -Werror "$f" >/dev/null 2>&1; then
      echo "$f"
      bad=1
    fi
  done
  exit $bad
fi
clang-format -i "${files[@]}"
