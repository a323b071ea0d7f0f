#!/usr/bin/env bash
# The C++ sources follow .clang-format (issue #9): exits 1 naming each file clang-format would
# change. tools/check_format.sh --fix rewrites them instead.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
cd "$here"
mapfile -t files < <(git ls-files 'host/*.cpp' 'host/*.h' 'agent/*.cpp' 'agent/*.h' 'scheduler/*.cpp' 'scheduler/*.h' \
  'tests/*.cpp' 'tests/*.h' 'tools/*.cpp' 'tools/*.h' 'shaders/*.cpp' 'shaders/*.h')
if [ "${1:-}" = "--fix" ]; then
  clang-format -i "${files[@]}"
  exit 0
fi
# One clang-format for every file; it names each one it would change.
if ! out=$(clang-format --dry-run --Werror "${files[@]}" 2>&1); then
  echo "$out" | sed -n 's/^\([^:]*\):[0-9]*:[0-9]*: error.*/\1/p' | sort -u | sed 's/$/ is not formatted (tools\/check_format.sh --fix)/'
  echo "check_format: ${#files[@]} files checked"
  exit 1
fi
echo "check_format: ${#files[@]} files checked, all formatted"
