#!/usr/bin/env bash
# make hil: the rig-less HIL run of the paper's helix (rov_board on a pty, emulated motor
# drivers, lockstep) for hsmc, sta and pid -> build/hil/<controller>/, the comparison table
# build/hil/compare.md (with the SIL runs of build/sil/ when they exist) and the figures.
#   tools/hil.sh [SCENARIO] [SEED] [DURATION_S]
set -euo pipefail
cd "$(dirname "$0")/.."
scenario=${1:-paper_helix}
seed=${2:-1}
duration=${3:-}
out=build/hil
gains=()
if [ -f hil_host/campaigns/gains/tuned.ini ]; then
  gains=(--gains hil_host/campaigns/gains/tuned.ini)
fi
dur=()
if [ -n "$duration" ]; then
  dur=(--duration "$duration")
fi
mkdir -p "$out"
dirs=()
for c in hsmc sta pid; do
  .venv/bin/rov-hil run --interface slcan --spawn-board --emulate motors --lockstep \
    --scenario "$scenario" --controller "$c" --seed "$seed" --out "$out/$c" --quiet \
    "${gains[@]}" "${dur[@]}"
  dirs+=("$out/$c")
done
sil_dirs=()
for c in hsmc sta pid; do
  if [ -f "build/sil/$c/metrics.json" ]; then sil_dirs+=("build/sil/$c"); fi
done
.venv/bin/rov-compare "${dirs[@]}" "${sil_dirs[@]}" --out "$out/compare.md"
.venv/bin/rov-plot "${dirs[@]}" --out "$out"
echo "make hil: table in $out/compare.md, figures in $out/, events and board logs in $out/<controller>/"
