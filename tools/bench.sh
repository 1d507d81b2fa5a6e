#!/usr/bin/env bash
# Runs every benchmark program of the native-release build and gathers their "key value"
# lines into build/bench/results.json (later keys of the same name win).
set -euo pipefail
cd "$(dirname "$0")/.."
out=build/bench
mkdir -p "$out"
tmp=$(mktemp)
trap 'rm -f "$tmp"' EXIT
for b in build/native-release/bin/bench_*; do
  [ -x "$b" ] || continue
  echo "bench: $(basename "$b")" >&2
  "$b" >> "$tmp"
done
# Optional extra producers (Python, emulated target) append to the same stream.
for s in tools/bench.d/*.sh; do
  [ -x "$s" ] || continue
  echo "bench: $s" >&2
  "$s" >> "$tmp"
done
.venv/bin/python - "$tmp" "$out/results.json" <<'PY'
import json, sys
res = {}
for line in open(sys.argv[1]):
    parts = line.split()
    if len(parts) != 2:
        continue
    k, v = parts
    try:
        res[k] = float(v) if any(c in v for c in ".eE") else int(v)
    except ValueError:
        res[k] = v
json.dump(res, open(sys.argv[2], "w"), indent=2, sort_keys=True)
print(json.dumps(res, indent=2, sort_keys=True))
PY
