"""Writes tests/fuzz/regressions/node_ingest/session_arm_track.bin: a whole board session in
fuzz_node_ingest.c's record format (align, arm, track, TrajStart, hold, disarm, parameters,
lockstep ticks). Usage: .venv/bin/python tests/fuzz/gen_node_ingest_seed.py OUT.bin"""
import pathlib
import struct
import sys

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[2] / "hil_host"))
from rovhil import protocol  # noqa: E402

def rec(name, sig, flags):
    m = protocol.message(name)
    vals = {s.name: 0 for s in m.signals}
    vals.update(sig)
    data = bytes(m.encode(vals, scaling=True, strict=False))
    data = data + bytes(8 - len(data))
    return struct.pack("<HBB", m.frame_id, m.length, flags) + data

def step(extra=()):
    out = [rec("HostHeartbeat", {"HostState": 1}, 1),
           rec("HilImuAccel", {"Valid": 1, "AccZ": -9.81}, 1),
           rec("HilImuGyro", {"Valid": 1}, 1),
           rec("HilDvl", {"Valid": 1}, 1),
           rec("HilDepth", {"Valid": 1, "Depth": 2.0}, 1),
           rec("HilHeading", {"Valid": 1, "Heading": 0.3}, 1)]
    for i in range(1, 5):
        out.append(rec(f"MotorStatus{i}", {"Index": i}, 1))
    out += list(extra)
    out.append(rec("HilImuGyro", {"Valid": 1}, 1 | 2 | (1 << 3)))  # cycle, +5 ms
    return out

recs = []
for _ in range(60):
    recs += step()
recs += step([rec("ArmCmd", {"ArmRequest": 1}, 1)])
recs += step([rec("ModeCmd", {"RequestedMode": 2}, 1)])
for _ in range(20):
    recs += step()
recs += step([rec("TrajStart", {"TrajType": 2, "Size": 1.0, "Period": 20.0, "Duration": 0.1}, 1)])
for _ in range(20):
    recs += step()
recs += step([rec("ParamSet", {"Table": 0, "Index": 0, "Value": 1.0}, 1),
              rec("ArmCmd", {"ArmRequest": 0}, 1),
              rec("ParamSet", {"Table": 0, "Index": 0, "Value": 1.0}, 1),
              rec("ParamGet", {"Table": 3, "Index": 5}, 1),
              rec("ControllerSel", {"Controller": 2}, 1)])
for t in range(3):
    recs.append(rec("HilTick", {"TickCounter": 4000 + t}, 1 | 4))
open(sys.argv[1], "wb").write(b"".join(recs))
print(len(recs), "records")
