#!/usr/bin/env python3
"""Compare the SIL metrics of two rov_sil binaries over several seeds: are the results unchanged?

A change meant to keep the results (a refactor, a faster filter, a new build flag) is run here
against the binary before it; the same scenario, gains and seeds go to both, and each metric's
relative change is printed per controller: seed 1 (the one `make sil` reports), the smallest and
largest change over the seeds, and the change of the mean over the seeds.

The yardstick is what float rounding alone does: build the same tree with the compiler allowed
to fuse multiply-adds (`cmake -S . -B build/fma -DCMAKE_BUILD_TYPE=Release -DROV_BUILD_TESTS=OFF
-DCMAKE_C_FLAGS="-mfma -mavx2" && cmake --build build/fma --target rov_sil`: every a*b+c then
rounds once instead of twice) and compare it with the normal build. A change whose spread is
within that spread is within float rounding (docs/results.md, "How reproducible a number is").

  tools/sil_ab.py BIN_A BIN_B [--seeds 1-10] [--controllers hsmc,sta,pid]
                  [--scenario paper_helix] [--gains FILE] [--vehicle NAME|FILE] [--work DIR]

Relative changes are (B - A) / A. Exit status 0, or 2 for bad arguments or a failed run.
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile

KEYS = ("iae_x", "iae_y", "iae_z", "iae_psi", "mse_x", "mse_y", "mse_z", "mse_psi",
        "rmse_pos", "nav_rmse_pos", "tv_volts")


def parse_seeds(text):
    """'1-10' or '1,3,5' -> list of ints."""
    out = []
    for part in text.split(","):
        lo, _, hi = part.partition("-")
        out.extend(range(int(lo), int(hi or lo) + 1))
    if not out:
        raise ValueError("no seeds")
    return out


def run(exe, controller, seed, args, out):
    cmd = [exe, "--scenario", args.scenario, "--controller", controller, "--seed", str(seed),
           "--out", out, "--no-log"]
    if args.gains:
        cmd += ["--gains", args.gains]
    if args.vehicle:
        cmd += ["--vehicle", args.vehicle]
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    with open(os.path.join(out, "metrics.json"), encoding="utf-8") as f:
        return json.load(f)


def rel(b, a):
    return (b - a) / a if a else (0.0 if b == a else float("inf"))


def compare(metrics, seeds, controllers):
    """Rows (controller, key, seed-1 change, min, max, change of the mean), changes relative."""
    rows = []
    for c in controllers:
        for k in KEYS:
            a = [metrics["a", c, s].get(k) for s in seeds]
            b = [metrics["b", c, s].get(k) for s in seeds]
            if any(v is None for v in a + b):
                continue
            changes = [rel(y, x) for x, y in zip(a, b)]
            rows.append((c, k, changes[0], min(changes), max(changes),
                         rel(statistics.mean(b), statistics.mean(a))))
    return rows


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter,
                                 epilog=__doc__.split("\n\n", 1)[1])
    ap.add_argument("bin_a", help="rov_sil before (the reference)")
    ap.add_argument("bin_b", help="rov_sil after")
    ap.add_argument("--seeds", default="1-10", help="seeds, e.g. 1-10 or 1,2,5 (default 1-10)")
    ap.add_argument("--controllers", default="hsmc,sta,pid")
    ap.add_argument("--scenario", default="paper_helix")
    ap.add_argument("--gains", help="gains file for both (make sil: hil_host/campaigns/gains/tuned.ini)")
    ap.add_argument("--vehicle", help="vehicle NAME|FILE for both")
    ap.add_argument("--work", help="keep the runs here (default: a temporary folder)")
    args = ap.parse_args(argv)
    try:
        seeds = parse_seeds(args.seeds)
    except ValueError:
        ap.error(f"--seeds: cannot read {args.seeds!r} (e.g. 1-10 or 1,3,5)")
    for exe in (args.bin_a, args.bin_b):
        if not os.access(exe, os.X_OK):
            ap.error(f"not an executable: {exe}")
    controllers = [c for c in args.controllers.split(",") if c]
    work = args.work or tempfile.mkdtemp(prefix="sil_ab_")
    metrics = {}
    try:
        for c in controllers:
            for s in seeds:
                for tag, exe in (("a", args.bin_a), ("b", args.bin_b)):
                    out = os.path.join(work, tag, c, str(s))
                    metrics[tag, c, s] = run(exe, c, s, args, out)
    except subprocess.CalledProcessError as e:
        print(f"sil_ab: a run failed: {' '.join(e.cmd)}", file=sys.stderr)
        return 2
    print(f"# {args.bin_b} against {args.bin_a}: {args.scenario}, seeds {args.seeds}"
          f"{', gains ' + args.gains if args.gains else ''}"
          f"{', vehicle ' + args.vehicle if args.vehicle else ''}")
    print("| controller | metric | seed %d | min over seeds | max over seeds | mean of seeds |"
          % seeds[0])
    print("|---|---|---:|---:|---:|---:|")
    for c, k, first, lo, hi, mean in compare(metrics, seeds, controllers):
        print(f"| {c} | {k} | {first:+.2%} | {lo:+.2%} | {hi:+.2%} | {mean:+.2%} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
