#!/usr/bin/env bash
# make sil: the paper's helix for hsmc, sta and pid -> build/sil/<controller>/, the comparison
# table build/sil/compare.md, and the paper-style figures under build/sil/.
#   tools/sil.sh [SCENARIO] [SEED]
set -euo pipefail
cd "$(dirname "$0")/.."
scenario=${1:-paper_helix}
seed=${2:-1}
sil=build/native/bin/rov_sil
out=build/sil
gains=()
if [ -f hil_host/campaigns/gains/tuned.ini ]; then
  gains=(--gains hil_host/campaigns/gains/tuned.ini)
fi
mkdir -p "$out"
dirs=()
for c in hsmc sta pid; do
  "$sil" --scenario "$scenario" --controller "$c" --seed "$seed" --out "$out/$c" "${gains[@]}"
  dirs+=("$out/$c")
done
.venv/bin/rov-compare "${dirs[@]}" --out "$out/compare.md"
.venv/bin/rov-plot "${dirs[@]}" --out "$out"
echo "make sil: table in $out/compare.md, figures in $out/"
