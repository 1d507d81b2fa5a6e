"""Bus statistics of a run: frames per ID both ways, bus load, E2E and decode errors.

Bus load uses the worst-case stuffed frame length of :func:`rovhil.busload.frame_bits` over the
frames the host saw (its own and received ones), divided by the elapsed time: in lockstep that
is plant time, so the figure is the load the same traffic would put on a real 1 Mbit/s bus.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field
from typing import Any

from rovhil import protocol
from rovhil.busload import DEFAULT_BITRATE, frame_bits


def _name(frame_id: int) -> str:
    try:
        return protocol.message(frame_id).name
    except KeyError:
        return f"0x{frame_id:03X}"


@dataclass
class BusStats:
    bitrate: float = DEFAULT_BITRATE
    tx: Counter[int] = field(default_factory=Counter)
    rx: Counter[int] = field(default_factory=Counter)
    bits: int = 0
    e2e_errors: Counter[str] = field(default_factory=Counter)  # host-side checks, by message
    decode_errors: int = 0
    unknown_ids: int = 0
    send_errors: int = 0

    def on_tx(self, frame_id: int, dlc: int) -> None:
        self.tx[frame_id] += 1
        self.bits += frame_bits(dlc)

    def on_rx(self, frame_id: int, dlc: int) -> None:
        self.rx[frame_id] += 1
        self.bits += frame_bits(dlc)

    def summary(self, elapsed_s: float) -> dict[str, Any]:
        el = max(elapsed_s, 1e-9)
        ids = sorted(set(self.tx) | set(self.rx))
        per_id = {
            f"0x{i:03X} {_name(i)}": round((self.tx[i] + self.rx[i]) / el, 3) for i in ids
        }
        return {
            "bus_elapsed_s": elapsed_s,
            "bus_frames_tx": int(sum(self.tx.values())),
            "bus_frames_rx": int(sum(self.rx.values())),
            "bus_load": self.bits / el / self.bitrate,
            "bus_frames_per_s": per_id,
            "e2e_errors": int(sum(self.e2e_errors.values())),
            "e2e_errors_by_msg": dict(self.e2e_errors),
            "decode_errors": self.decode_errors,
            "unknown_ids": self.unknown_ids,
            "send_errors": self.send_errors,
        }
