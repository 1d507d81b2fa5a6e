#!/usr/bin/env bash
# Flash and static RAM of the firmware image, per section (arm-none-eabi-size -A):
#   flash      = .isr_vector + .text + .ARM.exidx + .data (its initial values live in flash)
#   static RAM = .data + .bss + .noinit (variables; no heap exists)
#   stack      = the .stack reservation of the linker script (worst case: stack_report.txt)
set -euo pipefail
dir=${1:-build/cortex-m4f}
elf=$dir/rov_fw.elf
arm-none-eabi-size -A "$elf" | awk '
  $1 == ".isr_vector" || $1 == ".text" || $1 == ".ARM.exidx" { flash += $2 }
  $1 == ".data" { flash += $2; ram += $2 }
  $1 == ".bss" || $1 == ".noinit" { ram += $2 }
  $1 == ".stack" { stack = $2 }
  END {
    printf "rov_fw.elf: flash %d bytes (%.1f KiB), static RAM %d bytes (%.1f KiB), stack reserved %d bytes, no heap\n",
           flash, flash / 1024, ram, ram / 1024, stack }'
