#!/usr/bin/env python3
"""CAN over UART, end to end, on the emulated board: boots a firmware image in QEMU with USART1
on a 127.0.0.1 TCP socket and speaks SLCAN to it the way python-can's slcan interface does.

Checks: the ready banner; replies to C / S8 / V / O; E2E-valid ThrusterCmd frames (CRC-8 SAE
J1850 over data ID 0x5210 + bytes 1..7, counter +1 per frame, Enable = 0, 0 V); a frame from the
host is accepted silently and garbage is answered with BEL; QEMU's exit code.

  slcan_smoke.py IMAGE [--expect-exit N] [--min-frames N] [--max-frames N]
Exit status 0 when every check passed. Python 3 standard library only.
"""
from __future__ import annotations

import argparse
import socket
import subprocess
import sys
import time

DATA_ID = 0x5210
THRUSTER_CMD_ID = 0x010


def crc8_j1850(data: bytes) -> int:
    crc = 0xFF
    for b in data:
        crc ^= b
        for _ in range(8):
            crc = ((crc << 1) ^ 0x1D) & 0xFF if crc & 0x80 else (crc << 1) & 0xFF
    return crc ^ 0xFF


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n", 1)[0])
    ap.add_argument("image")
    ap.add_argument("--expect-exit", type=int, default=0)
    ap.add_argument("--min-frames", type=int, default=1)
    ap.add_argument("--max-frames", type=int, default=1_000_000)
    ap.add_argument("--timeout", type=float, default=30.0)
    args = ap.parse_args()

    port = free_port()
    qemu = subprocess.Popen(
        ["qemu-system-arm", "-M", "netduinoplus2", "-nographic", "-monitor", "none",
         "-serial", f"tcp:127.0.0.1:{port},server=on,wait=on",
         "-semihosting-config", "enable=on,target=native", "-kernel", args.image],
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
    failures: list[str] = []
    rx = b""
    try:
        deadline = time.monotonic() + 10.0
        while True:
            try:
                sock = socket.create_connection(("127.0.0.1", port), timeout=1.0)
                break
            except OSError:
                if time.monotonic() > deadline or qemu.poll() is not None:
                    print("slcan_smoke: cannot connect to QEMU's serial socket")
                    return 1
                time.sleep(0.05)
        sock.settimeout(0.2)

        def read_some() -> None:
            nonlocal rx
            try:
                chunk = sock.recv(4096)
                if chunk:
                    rx += chunk
            except socket.timeout:
                pass

        deadline = time.monotonic() + 10.0
        while (b"#ROV_FW ready" not in rx or b"\r" not in rx.partition(b"#ROV_FW ready")[2]) \
                and time.monotonic() < deadline:
            read_some()
        if b"#ROV_FW ready" not in rx:
            failures.append("no ready banner")
        banner, _, rx = rx.partition(b"#ROV_FW ready")[2].partition(b"\r")
        print(f"slcan_smoke: banner: #ROV_FW ready{banner.decode(errors='replace')}")
        sock.sendall(b"C\rS8\rV\rO\r")
        deadline = time.monotonic() + 5.0
        while b"V1013\r" not in rx and time.monotonic() < deadline:
            read_some()
        sock.sendall(b"t1232AABB\r")   # a frame from the host: no reply expected
        sock.sendall(b"tZZZ\r")        # garbage: BEL
        deadline = time.monotonic() + args.timeout
        closed = False
        while time.monotonic() < deadline:
            try:
                chunk = sock.recv(4096)
                if not chunk:
                    closed = True
                    break
                rx += chunk
            except socket.timeout:
                if qemu.poll() is not None:
                    break
            except OSError:
                closed = True
                break
        del closed
        sock.close()
        try:
            rc = qemu.wait(timeout=args.timeout)
        except subprocess.TimeoutExpired:
            qemu.kill()
            failures.append("QEMU did not exit")
            rc = -1
    finally:
        if qemu.poll() is None:
            qemu.kill()
    out = qemu.stdout.read().decode(errors="replace") if qemu.stdout else ""

    # Frames and replies interleave (the link may start open); split them, in order.
    tokens = [t.replace(b"\a", b"").decode(errors="replace") for t in rx.split(b"\r")]
    bel = rx.count(b"\a")
    frames = [t for t in tokens if t.startswith("t")]
    replies = [t for t in tokens if not t.startswith("t")]
    if replies[:4] != ["", "", "V1013", ""]:
        failures.append(f"replies to C/S8/V/O: {replies[:4]}")
    # Frames the stub made while the host had the channel closed (between its C and O) are
    # dropped but still used an E2E counter value: check continuity after the O only.
    open_at = tokens.index("V1013") + 1 if "V1013" in tokens else 0
    counters = []
    for i, f in ((i, t) for i, t in enumerate(tokens) if t.startswith("t")):
        fid, dlc = int(f[1:4], 16), int(f[4])
        data = bytes.fromhex(f[5:5 + 2 * dlc])
        if fid != THRUSTER_CMD_ID or dlc != 8:
            failures.append(f"unexpected frame {f}")
            continue
        if crc8_j1850(bytes([DATA_ID & 0xFF, DATA_ID >> 8]) + data[1:]) != data[0]:
            failures.append(f"bad E2E CRC in {f}")
        if (data[1] >> 4) & 1 or any(data[2:]):
            failures.append(f"thrusters not disabled / not 0 V in {f}")
        if i > open_at:
            counters.append(data[1] & 0xF)
    for a, b in zip(counters, counters[1:]):
        if b != (a + 1) % 15:
            failures.append(f"E2E counter {a} -> {b}")
            break
    if bel != 1:
        failures.append(f"{bel} BEL replies (expected 1, for the garbage line)")
    if not args.min_frames <= len(frames) <= args.max_frames:
        failures.append(f"{len(frames)} ThrusterCmd frames, expected "
                        f"{args.min_frames}..{args.max_frames}")
    if rc != args.expect_exit:
        failures.append(f"QEMU exit {rc}, expected {args.expect_exit}")
    print(f"slcan_smoke: {len(frames)} ThrusterCmd frames, exit {rc}"
          + (f", QEMU said: {out.strip()}" if out.strip() else ""))
    for f in failures:
        print(f"slcan_smoke: FAIL: {f}")
    print(f"{1 if not failures else 0} passed, {1 if failures else 0} failed")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
