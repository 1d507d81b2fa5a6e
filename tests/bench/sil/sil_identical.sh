#!/usr/bin/env bash
# sil_identical.sh BASE NEW: proof that a performance change of the plant or the SIL runner left
# every output byte for byte as it was. Runs two rov_sil executables (e.g. a copy of main's
# native-release build and this branch's) over the four built-in scenarios x hsmc, sta, pid x
# the three vehicles, plus a piecewise current (profile 2) and the truth-feedback ablation, and
# compares log.csv byte for byte, metrics.json without its two timing keys (wall_s, rt_factor:
# the only outputs that depend on the machine) and the printed summary without its real-time
# factor. Exit 0 when all are identical.
#   BASE=/tmp/rov_sil.main tests/bench/sil/sil_identical.sh "$BASE" build/native-release/bin/rov_sil
set -euo pipefail
if [ $# -ne 2 ]; then
    echo "usage: $0 BASE_ROV_SIL NEW_ROV_SIL" >&2
    exit 2
fi
base=$1
new=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# A piecewise current (current.profile = 2): the segment search of the plant's current model.
seg=(--set current.profile=2 --set current.seg_count=3
     --set current.seg.1.t_s=5 --set current.seg.1.vn_mps=0.3 --set current.seg.1.ve_mps=-0.1
     --set current.seg.2.t_s=30 --set current.seg.2.vn_mps=-0.2 --set current.seg.2.vd_mps=0.05
     --set current.seg.3.t_s=60 --set current.seg.3.ve_mps=0.25)

runs=0
fail=0
compare() { # name, then the rov_sil arguments
    local name=$1
    shift
    "$base" "$@" --out "$tmp/base/$name" >"$tmp/base.out" 2>&1
    "$new" "$@" --out "$tmp/new/$name" >"$tmp/new.out" 2>&1
    runs=$((runs + 1))
    # The summary line, without its real-time factor and the output directory.
    if ! cmp -s <(sed -e 's/, [0-9.]*x real time -> .*//' "$tmp/base.out") \
                <(sed -e 's/, [0-9.]*x real time -> .*//' "$tmp/new.out"); then
        echo "DIFFERENT summary: $name"
        fail=1
    fi
    if ! cmp -s "$tmp/base/$name/log.csv" "$tmp/new/$name/log.csv"; then
        echo "DIFFERENT log.csv: $name"
        fail=1
    fi
    if ! cmp -s <(grep -v -E '"(wall_s|rt_factor)"' "$tmp/base/$name/metrics.json") \
                <(grep -v -E '"(wall_s|rt_factor)"' "$tmp/new/$name/metrics.json"); then
        echo "DIFFERENT metrics.json: $name"
        fail=1
    fi
    # Any other file a run writes (none today) must match too.
    for f in "$tmp/base/$name"/*; do
        case $(basename "$f") in log.csv | metrics.json) continue ;; esac
        cmp -s "$f" "$tmp/new/$name/$(basename "$f")" || { echo "DIFFERENT $f"; fail=1; }
    done
    rm -rf "$tmp/base/$name" "$tmp/new/$name"
}

for vehicle in kaxan bluerov2 bluerov2_heavy; do
    for ctrl in hsmc sta pid; do
        for scen in paper_helix direction_change disturbance square; do
            compare "$vehicle-$ctrl-$scen" --scenario "$scen" --controller "$ctrl" --seed 1 \
                --vehicle "$vehicle"
        done
        compare "$vehicle-$ctrl-segments" --scenario paper_helix --controller "$ctrl" --seed 7 \
            --vehicle "$vehicle" --duration 70 "${seg[@]}"
    done
    compare "$vehicle-truth" --scenario paper_helix --controller hsmc --seed 3 \
        --vehicle "$vehicle" --truth-feedback
done
if [ "$fail" -ne 0 ]; then
    echo "sil_identical: outputs differ"
    exit 1
fi
echo "sil_identical: $runs runs, log.csv, metrics.json (minus wall_s, rt_factor) and summary identical"
