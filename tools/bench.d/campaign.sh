#!/usr/bin/env bash
# Campaign throughput (issue 10): campaign_runs_per_s (short paper_helix runs on the default
# LocalCluster, one worker per core) and campaign_speedup_2w (two workers vs one; goal >= 1.8),
# with the raw parallelism of the machine for reference (docs/campaigns.md, "Benchmark").
# Prints "key value" lines on stdout for tools/bench.sh. rov_sil: $ROV_SIL, else the
# native-release build's (make bench builds it), else the native build's.
set -euo pipefail
cd "$(dirname "$0")/../.."
if [ -z "${ROV_SIL:-}" ]; then
  ROV_SIL=build/native-release/bin/rov_sil
  [ -x "$ROV_SIL" ] || ROV_SIL=build/native/bin/rov_sil
fi
exec .venv/bin/python -m rovhil.campaign.bench --rov-sil "$ROV_SIL" "$@"
