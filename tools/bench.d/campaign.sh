#!/usr/bin/env bash
# Campaign throughput (issue 10): campaign_runs_per_s (short paper_helix runs on the default
# LocalCluster, one worker per core) and campaign_speedup_2w (two workers vs one; goal >= 1.8).
# Prints "key value" lines on stdout for tools/bench.sh; progress goes to stderr.
set -euo pipefail
cd "$(dirname "$0")/../.."
exec .venv/bin/python -m rovhil.campaign.bench "$@"
