#!/usr/bin/env bash
# sil_time_ratio.sh BASE NEW [ROUNDS]: how much faster NEW's rov_sil process is than BASE's, on a
# machine too loaded for wall-clock figures. Each build runs the --no-log paper_helix HSMC run
# 8 times under perf's timer sampling (cpu-clock; no hardware counters needed), and its samples
# are counted in units of the samples of code that both builds share unchanged (the firmware's
# ins_predict and ctrl_step, the SIL's metrics_compute): their time per run is the same in both,
# and the load slows both alike, so the ratio of the two counts is the builds' speed ratio.
# Prints, per round, the process time in those units for each build and BASE/NEW.
set -euo pipefail
if [ $# -lt 2 ]; then
    echo "usage: $0 BASE_ROV_SIL NEW_ROV_SIL [ROUNDS]" >&2
    exit 2
fi
base=$1
new=$2
rounds=${3:-3}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

units() { # exe -> the process's samples over the shared code's samples
    perf record -q -e cpu-clock -F 20000 -o "$tmp/perf.data" -- bash -c \
        "for i in 1 2 3 4 5 6 7 8; do '$1' --scenario paper_helix --controller hsmc --seed 1 \
         --out '$tmp/run' --no-log >/dev/null; done" >/dev/null 2>&1
    perf report -i "$tmp/perf.data" --stdio --sort comm,symbol 2>/dev/null | awk -v exe="$(basename "$1")" '
        /^ +[0-9.]+%/ && index(exe, $2) == 1 {
            t += $1
            if ($4 == "ins_predict" || $4 == "ctrl_step" || $4 == "metrics_compute") r += $1
        }
        END { if (r > 0) printf "%.3f\n", t / r; else print "nan" }'
}

for i in $(seq 1 "$rounds"); do
    b=$(units "$base")
    n=$(units "$new")
    awk -v b="$b" -v n="$n" 'BEGIN { printf "base %.2f new %.2f base/new %.3f\n", b, n, b / n }'
done
