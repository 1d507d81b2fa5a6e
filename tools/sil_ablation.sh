#!/usr/bin/env bash
# make sil-ablation: what each part of the stack buys, on paper_helix with HSMC:
#   truth feedback vs. INS without KF vs. INS + KF; with vs. without dead-zone compensation.
set -euo pipefail
cd "$(dirname "$0")/.."
sil=build/native/bin/rov_sil
out=build/sil/ablation
seed=${1:-1}
gains=()
if [ -f hil_host/campaigns/gains/tuned.ini ]; then
  gains=(--gains hil_host/campaigns/gains/tuned.ini)
fi
mkdir -p "$out"
run() { local name=$1; shift; "$sil" --scenario paper_helix --controller hsmc --seed "$seed" \
          --out "$out/$name" "${gains[@]}" "$@"; }
run ins_kf
run truth --truth-feedback
run ins_only --no-kf
# Without compensation: the map assumes no dead zone (the plant still has it).
run no_dz_comp --set thrmap.dz_pos=0 --set thrmap.dz_neg=0
.venv/bin/python - "$out" <<'PY'
import json, sys, pathlib
out = pathlib.Path(sys.argv[1])
rows = ["ins_kf", "truth", "ins_only", "no_dz_comp"]
keys = ["iae_x", "iae_y", "iae_z", "iae_psi", "rmse_pos", "nav_rmse_pos", "tv_volts",
        "reversals_per_10s", "saturation_frac"]
lines = ["| run | " + " | ".join(keys) + " |", "|---" * (len(keys) + 1) + "|"]
for r in rows:
    m = json.loads((out / r / "metrics.json").read_text())
    lines.append(f"| {r} | " + " | ".join(f"{m[k]:.4g}" for k in keys) + " |")
text = "\n".join(lines) + "\n"
(out / "ablation.md").write_text(text)
print(text)
PY
