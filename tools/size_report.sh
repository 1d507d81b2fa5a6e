#!/usr/bin/env bash
# Flash / static RAM of the firmware image, from arm-none-eabi-size (Berkeley format).
set -euo pipefail
dir=${1:-build/cortex-m4f}
elf=$dir/rov_fw.elf
arm-none-eabi-size -B "$elf" | tail -n 1 | awk '{
  flash = $1 + $2; ram = $2 + $3;
  printf "rov_fw.elf: flash %d bytes (%.1f KiB), static RAM %d bytes (%.1f KiB), no heap\n",
         flash, flash / 1024, ram, ram / 1024 }'
