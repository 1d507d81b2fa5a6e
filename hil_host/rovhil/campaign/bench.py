"""Campaign throughput benchmark (tools/bench.d/campaign.sh): prints ``key value`` lines.

- ``campaign_runs_per_s``: runs per second of a campaign of short paper_helix runs on the
  default LocalCluster (one worker per core), from the first submission to the last row
  (the cluster's start-up and a warm-up run per worker are not counted).
- ``campaign_runs_per_s_1w`` / ``campaign_runs_per_s_2w`` and ``campaign_speedup_2w``: the
  same campaign on one and on two workers, and their ratio (goal >= 1.8: runs are
  independent processes).
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
from pathlib import Path
from typing import Sequence

from .execute import open_client
from .run import run_campaign
from .spec import CampaignSpec


def throughput(exe: str, workers: int, runs: int, duration: float) -> float:
    client = open_client("local", workers)
    try:
        with tempfile.TemporaryDirectory(prefix="rov_campaign_bench_") as tmp:
            warm = CampaignSpec(controllers=["hsmc"], seeds=list(range(1000, 1000 + workers)),
                                duration=duration, name="warmup")
            run_campaign(warm, Path(tmp) / "warm.parquet", client, exe=exe, progress=False,
                         log=open(os.devnull, "w"))
            n_ctl = 3
            seeds = list(range(1, max(1, runs // n_ctl) + 1))
            spec = CampaignSpec(controllers=["hsmc", "sta", "pid"], seeds=seeds,
                                duration=duration, name="bench")
            res = run_campaign(spec, Path(tmp) / "bench.parquet", client, exe=exe,
                               progress=False, log=open(os.devnull, "w"), flush_rows=1000)
            if res.failed:
                print(f"bench: {res.failed} runs failed", file=sys.stderr)
            return res.runs_per_s
    finally:
        client.close()


def main(argv: Sequence[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m rovhil.campaign.bench", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--rov-sil", default=os.environ.get("ROV_SIL", "build/native/bin/rov_sil"))
    p.add_argument("--runs", type=int, default=90, help="runs per measurement (default 90)")
    p.add_argument("--duration", type=float, default=20.0,
                   help="simulated seconds per run (default 20)")
    a = p.parse_args(argv)
    if not Path(a.rov_sil).is_file():
        print(f"bench: {a.rov_sil} missing: campaign benchmarks skipped", file=sys.stderr)
        return 0
    ncpu = os.cpu_count() or 1
    one = throughput(a.rov_sil, 1, a.runs, a.duration)
    two = throughput(a.rov_sil, 2, a.runs, a.duration)
    full = two if ncpu == 2 else throughput(a.rov_sil, ncpu, a.runs, a.duration)
    print(f"campaign_runs_per_s {full:.4g}")
    print(f"campaign_runs_per_s_1w {one:.4g}")
    print(f"campaign_runs_per_s_2w {two:.4g}")
    print(f"campaign_speedup_2w {two / one:.3f}")
    print(f"campaign_run_sim_s {a.duration:.4g}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
