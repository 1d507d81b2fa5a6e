#!/usr/bin/env bash
# Builds and runs the on-target unit tests on QEMU netduinoplus2 (semihosting exit codes via
# CTest). Idempotent: configures once, then an incremental build; a few seconds when built.
#   tools/target/run_target_tests.sh                  all on-target tests
#   tools/target/run_target_tests.sh -L math          extra arguments go to ctest
#   tools/target/run_target_tests.sh --check-failure  prove that a failing assertion and a
#                                                     fault each exit non-zero (not time out)
set -euo pipefail
cd "$(dirname "$0")/../.."
dir=build/cortex-m4f-tests
jobs=$(nproc)
[ -f "$dir/CMakeCache.txt" ] || cmake --preset cortex-m4f-tests >/dev/null
cmake --build "$dir" -j "$jobs" >/dev/null

if [ "${1:-}" = "--check-failure" ]; then
  qemu=(timeout 60 qemu-system-arm -M netduinoplus2 -nographic -monitor none
        -semihosting-config enable=on,target=native -kernel)
  status=0
  set +e
  "${qemu[@]}" "$dir/target_images/tt_fail_assert.elf" >/dev/null 2>&1; rc=$?
  set -e
  if [ "$rc" -ne 0 ] && [ "$rc" -ne 124 ]; then
    echo "check-failure: failing assertion -> exit $rc (non-zero, no hang): ok"
  else
    echo "check-failure: failing assertion -> exit $rc: WRONG"; status=1
  fi
  set +e
  "${qemu[@]}" "$dir/target_images/tt_fail_fault.elf" >/dev/null 2>&1; rc=$?
  set -e
  if [ "$rc" -eq $((0x43)) ] || [ "$rc" -eq $((0x41)) ]; then
    echo "check-failure: bus fault in a test -> exit $rc (0x40 + fault kind): ok"
  else
    echo "check-failure: bus fault in a test -> exit $rc: WRONG"; status=1
  fi
  exit "$status"
fi

ctest --test-dir "$dir" --output-on-failure -j "$jobs" "$@"
