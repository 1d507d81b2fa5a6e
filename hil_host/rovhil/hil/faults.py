"""metrics.json ``faults``: one entry per timed injection (--inject), with when the board
noticed it (docs/hil.md, "Fault injection").

Detection is what the host can observe on the bus: the first BoardHeartbeat at or after the
injection with ``InsOk = 0`` (the INS isolated or timed out a sensor), ``Mode = FAILSAFE``, or a
``Cause`` other than the one reported at the injection (the degraded HOLD's DVL_LOST). The
heartbeat comes every 100 ms, so ``detect_latency_s`` includes up to 0.1 s of reporting delay.
A detection belongs to the latest injection before it: an injection that nothing noticed stays
undetected when the next one fires.

Position errors are truth against the reference the board commands, ``x_d = x_hat - ErrX``
(CtrlTrackErr): after a degraded HOLD that is the held pose, not the trajectory the host
configured. Once the board is in FAILSAFE it commands nothing (0 V, CtrlTrackErr 0, so ``x_d``
is only the estimate): ``max_err_pos_commanded`` (metrics.json, whole run) therefore takes the
rows whose ThrusterCmd has ``Enable = 1``, which the board sets in exactly TRACKING and HOLD,
cycle by cycle (docs/protocol.md); each fault entry says when the log first shows FAILSAFE
(``board_mode``, from the 10 Hz BoardHeartbeat) and the largest voltage commanded from then on.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from rovhil.analysis import tracking_error
from rovhil.hil.board import CAUSES, MODE_FAILSAFE, MODES, Heartbeat
from rovhil.runlog import highest_thruster


@dataclass
class FaultRecord:
    spec: str
    inject_t: float
    base_cause: int
    detect_t: float | None = None
    cause: str | None = None
    closed: bool = False  # a later injection fired: no detection is this one's any more


def err_pos(cols: dict[str, Any]) -> np.ndarray:
    """3-D position error per log row, truth against the board's reference, m."""
    return np.sqrt(sum(tracking_error(cols, a) ** 2 for a in ("x", "y", "z")))


def _max(v: np.ndarray) -> float:
    return float(np.nanmax(v)) if v.size and np.any(np.isfinite(v)) else math.nan


def max_err_pos_commanded(cols: dict[str, Any]) -> float:
    """The largest position error over the rows where the board commands a reference
    (``enable`` 1: TRACKING or HOLD); NaN when there are none."""
    enable = np.asarray(cols.get("enable", []), dtype=float)
    if not enable.size:
        return math.nan
    return _max(err_pos(cols)[enable == 1.0])


def _volts(cols: dict[str, Any]) -> np.ndarray:
    """|voltage| of every thruster column, rows x thrusters."""
    vs = [np.abs(np.asarray(cols[f"volt_{i}"], dtype=float))
          for i in range(1, highest_thruster(cols) + 1) if f"volt_{i}" in cols]
    return np.stack(vs, axis=1) if vs else np.zeros((0, 0))


class FaultTracker:
    def __init__(self) -> None:
        self.records: list[FaultRecord] = []
        self._cause = 0  # the last heartbeat's Cause

    def injected(self, spec: str, t: float) -> None:
        for r in self.records:
            r.closed = True
        self.records.append(FaultRecord(spec, t, self._cause))

    def on_heartbeat(self, hb: Heartbeat, t: float) -> None:
        self._cause = hb.cause
        for r in self.records:
            if t + 1e-9 < r.inject_t or (r.closed and r.detect_t is None):
                continue
            changed = hb.cause != r.base_cause
            if r.detect_t is None and (not hb.ins_ok or hb.mode == MODE_FAILSAFE or changed):
                r.detect_t = t
            if r.detect_t is not None and r.cause is None and changed:
                r.cause = str(CAUSES.get(hb.cause, hb.cause))

    def entries(self, cols: dict[str, Any]) -> list[dict[str, Any]]:
        out = []
        t = np.asarray(cols.get("t", []), dtype=float)
        err = err_pos(cols) if t.size else np.zeros(0)
        mode = np.asarray(cols.get("board_mode", np.full(t.size, math.nan)), dtype=float)
        volts = _volts(cols)
        for r in self.records:
            after = t >= r.inject_t - 1e-9
            fs = np.flatnonzero(after & (mode == MODE_FAILSAFE))
            fs_t = float(t[fs[0]]) if fs.size else None
            v_after = volts[fs[0]:] if fs.size and volts.size else np.zeros(0)
            out.append({
                "spec": r.spec,
                "inject_t": r.inject_t,
                "detect_t": r.detect_t,
                "detect_latency_s": None if r.detect_t is None else r.detect_t - r.inject_t,
                "cause": r.cause if r.cause is not None else
                ("InsOk=0" if r.detect_t is not None else None),
                "max_err_pos_after_fault": _max(err[after]),
                # FAILSAFE as the log shows it (heartbeat), and what was commanded after it
                "failsafe_t": fs_t,
                "max_abs_volt_after_failsafe": _max(v_after.ravel()) if fs.size else None,
                "board_mode_end": (str(MODES.get(int(mode[-1]), int(mode[-1])))
                                   if mode.size and np.isfinite(mode[-1]) else None),
            })
        return out
