#!/usr/bin/env bash
# Formats the C++ sources with clang-format (.clang-format at the root). `--check` changes nothing
# and exits 1 if a file would change (lists them). Needs clang-format (Debian: clang-format).
set -euo pipefail
cd "$(dirname "$0")/.."
command -v clang-format >/dev/null || { echo "format.sh: clang-format not found (apt-get install clang-format)" >&2; exit 2; }
mapfile -t files < <(git ls-files '*.cpp' '*.h')
if [[ "${1:-}" == "--check" ]]; then
    bad=0
    for f in "${files[@]}"; do
        if ! clang-format --dry-run -Werror "$f" >/dev/null 2>&1; then echo "$f"; bad=1; fi
    done
    exit $bad
fi
clang-format -i "${files[@]}"
