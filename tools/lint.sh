#!/usr/bin/env bash
# Static analysis: cppcheck over all C sources (errors fail), and clang-tidy if it is installed,
# over the native build's compile_commands.json.
set -euo pipefail
cd "$(dirname "$0")/.."
srcs=$(git ls-files '*.c' '*.h' | grep -v '/generated/' || true)
echo "lint: cppcheck on $(echo "$srcs" | wc -w) files"
# shellcheck disable=SC2086
cppcheck --quiet --error-exitcode=1 --std=c99 --enable=warning,style,performance,portability \
  --inline-suppr --suppress=missingIncludeSystem --suppress=unusedFunction \
  --suppress=unmatchedSuppression \
  -I firmware/core -I host_sim/plant/include -I tests/c/common $srcs
if command -v clang-tidy >/dev/null 2>&1 && [ -f build/native/compile_commands.json ]; then
  files=$(git ls-files 'firmware/core/*.c' 'host_sim/*.c' | grep -v '/generated/' || true)
  echo "lint: clang-tidy on $(echo "$files" | wc -w) files"
  # shellcheck disable=SC2086
  clang-tidy --quiet -p build/native --warnings-as-errors='*' \
    --checks='-*,clang-analyzer-*,bugprone-*,-bugprone-easily-swappable-parameters,-clang-analyzer-security.insecureAPI.DeprecatedOrUnsafeBufferHandling,-bugprone-reserved-identifier' \
    $files 2>&1 | grep -v -E '^[0-9]+ warnings? generated' || true
  # clang-tidy's exit code is what counts; re-run to get it without the filter.
  # shellcheck disable=SC2086
  clang-tidy --quiet -p build/native --warnings-as-errors='*' \
    --checks='-*,clang-analyzer-*,bugprone-*,-bugprone-easily-swappable-parameters,-clang-analyzer-security.insecureAPI.DeprecatedOrUnsafeBufferHandling,-bugprone-reserved-identifier' \
    $files >/dev/null 2>&1
fi
echo "lint: clean"
