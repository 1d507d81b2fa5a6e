#!/usr/bin/env bash
# Processor-in-the-loop: the firmware image (build/cortex-m4f-qemu/rov_fw.elf: CAN over UART,
# lockstep) boots in qemu-system-arm -M netduinoplus2 with USART1 on a 127.0.0.1 TCP socket;
# the HIL host (rov-hil) connects with python-can's slcan interface, emulates the four motor
# drivers and runs the plant in lockstep (one HilTick per control cycle).
#   tools/target/pil.sh [--compare] [--controller hsmc] [--duration 5] [--scenario paper_helix]
#                       [--seed 1] [--out build/pil]
# --compare also runs the native lockstep HIL (build/native/bin/rov_board) with the same
# scenario and seed and compares: log.csv identical, or the metrics within --tolerance (3 %).
# The emulated UART carries about 500 frames/s: a tick (~25 frames both ways) takes ~60 ms of
# wall time, so 5 s of scenario take about a minute.
set -euo pipefail
cd "$(dirname "$0")/../.."
controller=hsmc; duration=5; scenario=paper_helix; seed=1; out=build/pil; compare=0; tol=0.03
while [ $# -gt 0 ]; do
  case "$1" in
    --controller) controller=$2; shift 2 ;;
    --duration) duration=$2; shift 2 ;;
    --scenario) scenario=$2; shift 2 ;;
    --seed) seed=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --compare) compare=1; shift ;;
    --tolerance) tol=$2; shift 2 ;;
    -h|--help) sed -n '2,12p' "$0"; exit 0 ;;
    *) echo "pil.sh: unknown argument $1" >&2; exit 2 ;;
  esac
done
py=.venv/bin/python
hil=.venv/bin/rov-hil
[ -x "$hil" ] || { echo "pil.sh: $hil missing (make setup)" >&2; exit 1; }
dir=build/cortex-m4f-qemu
[ -f "$dir/CMakeCache.txt" ] || cmake --preset cortex-m4f-qemu >/dev/null
cmake --build "$dir" -j "$(nproc)" >/dev/null
port=$($py -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
mkdir -p "$out"
run="$out/$controller"
rm -rf "$run"
# nodelay: the guest writes one byte at a time; with Nagle + delayed ACKs each tick would stall.
timeout $((120 + 30 * ${duration%.*})) qemu-system-arm -M netduinoplus2 -nographic -monitor none \
  -serial "tcp:127.0.0.1:$port,server=on,wait=on,nodelay=on" \
  -semihosting-config enable=on,target=native -kernel "$dir/rov_fw.elf" >"$out/qemu.log" 2>&1 &
qemu_pid=$!
trap 'kill "$qemu_pid" 2>/dev/null || true' EXIT
for _ in $(seq 50); do
  grep -q "waiting for connection" "$out/qemu.log" 2>/dev/null && break
  sleep 0.1
done
"$hil" run --interface slcan --channel "socket://127.0.0.1:$port" --emulate motors --lockstep \
  --scenario "$scenario" --controller "$controller" --duration "$duration" --seed "$seed" \
  --out "$run" --quiet
kill "$qemu_pid" 2>/dev/null || true
wait "$qemu_pid" 2>/dev/null || true
echo "pil: $run/log.csv"
[ "$compare" = 1 ] || exit 0

native="$out/native-$controller"
rm -rf "$native"
[ -f build/native/CMakeCache.txt ] || { echo "pil.sh: no native build (make native)" >&2; exit 1; }
cmake --build build/native --target rov_board -j "$(nproc)" >/dev/null
# --params can: the parameters reach the native board the same way as the emulated one.
"$hil" run --interface slcan --spawn-board --emulate motors --lockstep --scenario "$scenario" \
  --controller "$controller" --duration "$duration" --seed "$seed" --params can \
  --out "$native" --quiet
if cmp -s "$run/log.csv" "$native/log.csv"; then
  echo "pil: log.csv identical to the native lockstep HIL run ($native)"
  exit 0
fi
# Not bit-identical: the tracking metrics must agree within the tolerance.
$py - "$run/metrics.json" "$native/metrics.json" "$tol" <<'PY'
import json, sys
pil, nat, tol = json.load(open(sys.argv[1])), json.load(open(sys.argv[2])), float(sys.argv[3])
keys = [k for k, v in nat.items() if isinstance(v, (int, float)) and (k.startswith("iae_")
        or k.startswith("mse_") or k.startswith("rmse") or k.startswith("nav_rmse"))]
bad = []
for k in keys:
    a, b = float(pil.get(k, float("nan"))), float(nat[k])
    rel = abs(a - b) / max(abs(b), 1e-9)
    print(f"pil: {k} pil {a:.6g} native {b:.6g} rel {rel:.2%}")
    if not rel <= tol:
        bad.append(k)
print(f"pil: {len(keys) - len(bad)} passed, {len(bad)} failed")
sys.exit(1 if bad or not keys else 0)
PY
