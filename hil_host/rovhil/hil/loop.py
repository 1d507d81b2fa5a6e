"""The HIL loop: the C plant at 1 kHz, the board on the bus, lockstep or real time.

Lockstep (``--lockstep``; the board runs one control cycle per HilTick, docs/protocol.md):
per cycle k (plant time t_k = k / rate_hz, 5 plant steps per cycle at 1 kHz)::

    sensor frames that came due in (t_{k-1}, t_k]  ->  [HostHeartbeat]  ->  HilTick(k)
    wait for ThrusterCmd(k) (timeout)  ->  emulated drivers take it, send MotorStatus1..4
    log row of cycle k  ->  5 plant steps with the drivers' speeds (step_speeds), polling
    the sensors after each step

which is the SIL's order (host_sim/sil/sil.c: sensors polled in the step they come due, the
firmware cycle at t_k, voltages held for the next 5 steps), so the run is deterministic and its
log lines up with rov_sil's. Real time: the same plant steps held to a 1 ms schedule on
``time.monotonic_ns``, sensors sent as they come due, heartbeat at 10 Hz; the board runs on its
own clock and a log row is written per ThrusterCmd received. Loop lateness per step gives
``loop_jitter_*_us`` and ``loop_overruns`` (steps started more than one period late).

Start sequence: heartbeat and sensors while the board aligns its INS; ControllerSel and the
scenario's firmware parameters (ParamSet, each checked against its ParamValue reply) unless a
spawned board got them as ``--set``; ArmCmd ARM once BoardHeartbeat reports DISARMED, healthy
and the right controller; ModeCmd TRACKING (or TrajStart) once ARMED. The log starts with the
first ThrusterCmd with Enable = 1 (TRACKING) and lasts ``duration_s``, like the SIL's. At the
end, or on a stop request (Ctrl-C), the host sends DISARM and waits for the board to report
DISARMED with Enable = 0 before it closes the log.
"""

from __future__ import annotations

import math
import select
import struct
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

import can
import numpy as np

from rovhil import protocol
from rovhil.analysis import compute_metrics
from rovhil.hil.board import MODE_ARMED, MODE_DISARMED, MODE_FAILSAFE, MODES, CAUSES, BoardView
from rovhil.hil.inject import EventLog, Faults, FrameInjector
from rovhil.hil.motors import MotorBank, ThrusterModel
from rovhil.hil.runlog_writer import RunLogWriter
from rovhil.hil.scenario import CONTROLLERS, Scenario
from rovhil.hil.sensors_tx import SensorTx
from rovhil.hil.stats import BusStats

HOST_IDLE, HOST_RUNNING, HOST_STOPPING = 0, 1, 2
TRAJ_TYPES = {0: 0, 1: 1, 2: 2, 3: 3}  # traj.kind -> TrajStart.TrajType (same codes)


class HilError(RuntimeError):
    pass


@dataclass
class RunConfig:
    scenario: Scenario
    controller: str = "hsmc"
    out_dir: Path = Path("hil_out")
    lockstep: bool = True
    seed: int = 0
    emulate_motors: bool = True
    faults: Faults = field(default_factory=Faults)
    send_params: bool = True  # ParamSet the scenario's firmware parameters before arming
    start: str = "mode"  # "mode": ModeCmd TRACKING; "traj": TrajStart from traj.* params
    tick_timeout_s: float = 1.0
    heartbeat_hz: float = 10.0  # the contract's 10 Hz; real time: see cli --heartbeat-hz
    speeds_from: str = "model"  # emulated drivers: "model" (mean speed per 1 ms step) or
    # "status" (the MotorStatus Speed, 200 Hz, 1e-3 V_tach: the real rig's data path)
    telemetry_decim: int = 4  # board contract: Nav*, Ctrl* when TickCounter % 4 == 0
    heartbeat_decim: int = 20  # BoardHeartbeat when TickCounter % 20 == 0
    param_ids: dict[str, tuple[int, int]] | None = None
    progress_every_s: float = 10.0
    quiet: bool = False
    extra_metrics: dict[str, Any] = field(default_factory=dict)


def _f32(v: float) -> float:
    return struct.unpack("<f", struct.pack("<f", v))[0]


class HilRun:
    """One run on an open python-can bus (the caller owns the bus)."""

    def __init__(self, cfg: RunConfig, bus: can.BusABC,
                 stop_requested: Callable[[], bool] = lambda: False) -> None:
        if cfg.controller not in CONTROLLERS:
            raise HilError(f"unknown controller {cfg.controller!r} (hsmc, sta or pid)")
        self.cfg = cfg
        self.bus = bus
        self.stop_requested = stop_requested
        sc = cfg.scenario
        self.plant = sc.make_plant(cfg.seed)
        self.dt = self.plant.get("sim.dt_s")
        self.steps = int(round(1.0 / (sc.rate_hz * self.dt)))
        if self.steps < 1:
            raise HilError(f"sil.rate_hz = {sc.rate_hz:g} is faster than the plant step")
        self.cycle_s = self.steps * self.dt
        cfg.out_dir.mkdir(parents=True, exist_ok=True)
        self.events = EventLog(cfg.out_dir / "events.csv")
        self.log = RunLogWriter(cfg.out_dir / "log.csv")
        self.stats = BusStats()
        self.board = BoardView(on_telemetry=self._on_telemetry)
        self.sensors = SensorTx()
        self.injector = FrameInjector(cfg.faults.frame, cfg.seed)
        self.motors = MotorBank(ThrusterModel.from_plant(self.plant)) if cfg.emulate_motors else None
        self.senders: dict[str, protocol.E2ESender] = {}
        self.motor_rx = {i: protocol.E2EReceiver(f"MotorStatus{i}", max_delta=4)
                         for i in range(1, 5)}
        self.motor_ids = {protocol.message(f"MotorStatus{i}").frame_id: i for i in range(1, 5)}
        self.speeds_meas = [0.0, 0.0, 0.0, 0.0]
        try:
            self._fd: int | None = bus.fileno()
        except (NotImplementedError, AttributeError, OSError, ValueError, can.CanError):
            self._fd = None
        self.delayed: list[tuple[float, str, can.Message]] = []
        self.cycle_t: dict[int, float] = {}
        self.t = 0.0
        self.tick = 0
        self.hb_stopped_at: float | None = None
        self.hb_last_sent: float | None = None
        self.t_track0: float | None = None
        self.current_t0_s: float | None = None  # plant time of the current schedule's t = 0
        self.t_end: float | None = None
        self.tracking_rows = 0
        self.phase = "align"
        self.phase_t = 0.0
        self.params_pending: list[tuple[str, int, int, float]] = []
        self.params_inflight: dict[tuple[int, int], tuple[str, float, float]] = {}
        self.params_done = not cfg.send_params
        self.controller_sent = False
        self.last_mode: int | None = None
        self.prev_enable = False
        self.hb_every = max(1, int(round(1.0 / (cfg.heartbeat_hz * self.cycle_s))))
        self.jitter_ns: list[int] = []
        self.overruns = 0
        self._warned_late = False
        self.tick_timeouts = 0
        self.telemetry_timeouts = 0
        self._due: set[str] = set()
        self.interrupted = False
        self.final_mode: int | None = None
        self.final_enable: bool | None = None
        self.hb_stop_metrics: dict[str, Any] = {}
        self._next_progress = cfg.progress_every_s
        self.wall0 = time.monotonic()

    # -- sending -------------------------------------------------------------------------------
    def _sender(self, name: str) -> protocol.E2ESender:
        s = self.senders.get(name)
        if s is None:
            s = self.senders[name] = protocol.E2ESender(name)
        return s

    def send(self, name: str, signals: dict[str, Any]) -> None:
        data = self._sender(name).protect(signals)
        self.send_frame(name, can.Message(arbitration_id=protocol.message(name).frame_id,
                                          data=data, is_extended_id=False))

    def send_frame(self, name: str, msg: can.Message) -> None:
        data, delay = self.injector.apply(name, bytes(msg.data))
        if data is None:
            return
        out = can.Message(arbitration_id=msg.arbitration_id, data=data, is_extended_id=False)
        if delay > 0.0:
            self.delayed.append((self.t + delay, name, out))
            return
        self._bus_send(out)

    def _bus_send(self, msg: can.Message) -> None:
        try:
            self.bus.send(msg, timeout=0.5)
        except can.CanError as exc:
            self.stats.send_errors += 1
            if self.stats.send_errors in (1, 10, 100, 1000):
                print(f"rov-hil: CAN send failed ({self.stats.send_errors}x): {exc}",
                      file=sys.stderr)
            return
        self.stats.on_tx(msg.arbitration_id, len(msg.data))

    def release_delayed(self) -> None:
        if not self.delayed:
            return
        due = [d for d in self.delayed if d[0] <= self.t + 1e-9]
        self.delayed = [d for d in self.delayed if d[0] > self.t + 1e-9]
        for _, _, msg in due:
            self._bus_send(msg)

    # -- receiving -----------------------------------------------------------------------------
    def _on_telemetry(self, name: str, cycle: int, values: dict[str, float]) -> None:
        t = self.cycle_t.get(cycle)
        if t is not None:
            self.log.add_telemetry(name, t, values)

    def handle(self, msg: can.Message) -> None:
        if msg.is_error_frame or msg.is_remote_frame or msg.is_extended_id:
            return
        fid, data = msg.arbitration_id, bytes(msg.data)
        self.stats.on_rx(fid, len(data))
        if fid in self.motor_ids:
            i = self.motor_ids[fid]
            if self.motor_rx[i].check(data).accepted:
                self.speeds_meas[i - 1] = float(protocol.decode(fid, data)["Speed"])
            else:
                self.stats.e2e_errors[f"MotorStatus{i}"] += 1
            return
        if self.motors is not None:
            # The emulated drivers share the host's bus connection: they see what it receives.
            self.motors.on_frame(msg, self.t)
        before = self.board.cycles
        try:
            name = self.board.on_frame(fid, data, self.t)
        except (ValueError, KeyError):
            self.stats.decode_errors += 1
            return
        if name is None:
            self.stats.unknown_ids += 1
            return
        if name == "ThrusterCmd":
            assert self.board.cmd is not None
            if not self.board.cmd.e2e_ok:
                self.stats.e2e_errors["ThrusterCmd"] += 1
            self.cycle_t[self.board.cycles] = self.t
            self.cycle_t.pop(self.board.cycles - 400, None)
            self._on_cycle(before)
        elif name == "BoardHeartbeat":
            self._on_heartbeat()
        elif name == "ParamValue":
            self._on_param_value(self.board.param_replies.pop())
        self._due.discard(name)

    def _on_heartbeat(self) -> None:
        hb = self.board.hb
        assert hb is not None
        if hb.mode != self.last_mode:
            self.events.add(self.t, "board_mode",
                            f"{MODES.get(hb.mode, hb.mode)} cause={CAUSES.get(hb.cause, hb.cause)}")
            if hb.mode == MODE_FAILSAFE:
                # First FAILSAFE of the run, whatever caused it.
                self.hb_stop_metrics.setdefault("failsafe_t", self.t)
                self.hb_stop_metrics.setdefault("failsafe_cause", CAUSES.get(hb.cause, hb.cause))
                if self.hb_stopped_at is not None:
                    self.hb_stop_metrics.setdefault("hb_stop_to_failsafe_s",
                                                    self.t - self.hb_stopped_at)
            self.last_mode = hb.mode

    def _on_cycle(self, _before: int) -> None:
        cmd = self.board.cmd
        assert cmd is not None
        zero = (not cmd.enable) or all(abs(v) < 1e-9 for v in cmd.volts)
        if self.hb_stopped_at is not None and zero:
            self.hb_stop_metrics.setdefault("hb_stop_to_zero_cmd_s", self.t - self.hb_stopped_at)
        if cmd.enable != self.prev_enable:
            self.events.add(self.t, "thrusters", "enabled" if cmd.enable else "disabled")
            self.prev_enable = cmd.enable

    def pump(self, timeout: float) -> bool:
        """Receives and handles one frame (waiting up to timeout); False if none came.

        With a bus that has a file descriptor (slcan, socketcan) the wait is a select() and the
        read is non-blocking: python-can's slcan reads byte by byte with the serial timeout,
        which would make every empty poll cost up to 1 ms."""
        msg = self.bus.recv(0.0)
        if msg is None and timeout > 0.0:
            if self._fd is not None:
                select.select([self._fd], [], [], timeout)
                msg = self.bus.recv(0.0)
            else:
                msg = self.bus.recv(timeout)
        if msg is None:
            return False
        self.handle(msg)
        return True

    def drain(self) -> None:
        while self.pump(0.0):
            pass

    # -- parameters ----------------------------------------------------------------------------
    def _queue_params(self) -> None:
        fw = self.cfg.scenario.firmware
        if not fw:
            self.params_done = True
            return
        ids = self.cfg.param_ids
        if ids is None:
            from rovhil.hil.scenario import firmware_param_ids
            ids = firmware_param_ids()
        for name, value in fw.items():
            if name not in ids:
                raise HilError(f"firmware parameter {name!r} has no ParamSet id")
            table, index = ids[name]
            self.params_pending.append((name, table, index, value))

    def _pump_params(self, per_call: int = 4) -> None:
        for _ in range(min(per_call, len(self.params_pending))):
            name, table, index, value = self.params_pending.pop(0)
            self.params_inflight[(table, index)] = (name, value, self.t)
            self.send("ParamSet", {"Table": table, "Index": index, "Value": value})
        for key, (name, value, t_sent) in list(self.params_inflight.items()):
            if self.t - t_sent > 1.0:
                raise HilError(f"no ParamValue reply to ParamSet {name} (table {key[0]}, "
                               f"index {key[1]}) within 1 s")
        if not self.params_pending and not self.params_inflight:
            self.params_done = True
            self.events.add(self.t, "host", f"{len(self.cfg.scenario.firmware)} parameters set "
                            "by ParamSet, all confirmed by ParamValue")

    def _on_param_value(self, r: dict[str, Any]) -> None:
        key = (int(r["Table"]), int(r["Index"]))
        if key not in self.params_inflight:
            return
        name, value, _ = self.params_inflight.pop(key)
        status = int(r["Status"])
        if status != 0 or _f32(float(r["Value"])) != _f32(value):
            raise HilError(f"board refused ParamSet {name} = {value:g}: status {status}, "
                           f"holds {float(r['Value']):g}")

    # -- sequencing ----------------------------------------------------------------------------
    def _traj_start_signals(self) -> dict[str, Any]:
        fw = self.cfg.scenario.firmware
        kind = int(fw.get("traj.kind", 1))
        if kind != 1:
            raise HilError("--start traj supports the helix (traj.kind = 1) only; use --start mode")
        return {"TrajType": 1, "Size": fw.get("traj.helix.radius", 2.0),
                "Period": fw.get("traj.helix.period", 40.0),
                "DescentRate": fw.get("traj.helix.vz", 0.05),
                "Duration": min(self.cfg.scenario.duration_s, 409.5)}

    def sequence(self) -> None:
        """Start-up state machine, called once per control cycle (before the tick)."""
        hb = self.board.hb
        if not self.controller_sent:
            self.send("ControllerSel", {"Controller": CONTROLLERS[self.cfg.controller]})
            self.controller_sent = True
            if self.cfg.send_params:
                self._queue_params()
            return
        if not self.params_done:
            self._pump_params()
            return
        if self.phase == "align":
            want = CONTROLLERS[self.cfg.controller]
            if (hb is not None and hb.mode == MODE_DISARMED and hb.controller != want
                    and hb.t >= self.phase_t + 0.5):
                self.send("ControllerSel", {"Controller": want})  # lost or refused: again
                self.phase_t = self.t
                return
            if (hb is not None and hb.t >= self.phase_t and hb.mode == MODE_DISARMED
                    and hb.healthy and hb.controller == CONTROLLERS[self.cfg.controller]):
                # ARM and the start request in the same cycle: the board takes commands in
                # order, so it arms and starts at the same tick (as close as possible to the
                # SIL, which starts at alignment); if the ARM is refused, so is the start, and
                # both are retried below.
                self.send("ArmCmd", {"ArmRequest": 1})
                self.events.add(self.t, "host", "ARM sent")
                self._send_start()
                self.phase, self.phase_t = "starting", self.t
        elif self.phase == "starting":
            if self.t_track0 is None and self.t - self.phase_t > 0.35 and hb is not None:
                if hb.mode == MODE_ARMED:
                    self._send_start()
                    self.phase_t = self.t
                elif hb.mode == MODE_FAILSAFE:
                    self.send("ArmCmd", {"ArmRequest": 0})
                    self.phase, self.phase_t = "align", self.t
                else:
                    self.phase, self.phase_t = "align", self.t

    def _send_start(self) -> None:
        if self.cfg.start == "traj":
            self.send("TrajStart", self._traj_start_signals())
        else:
            self.send("ModeCmd", {"RequestedMode": 2})
        self.events.add(self.t, "host", f"start sent ({self.cfg.start})")

    def heartbeat_due(self) -> bool:
        return self.tick % self.hb_every == 0

    def send_heartbeat(self, state: int = HOST_RUNNING) -> None:
        if self.hb_stopped_at is not None:
            return
        self.hb_last_sent = self.t
        self.send("HostHeartbeat", {"HostState": state,
                                    "HostUptime": int(self.t * 1000.0) & 0xFFFFFFFF})

    def timed_faults(self) -> None:
        for f in self.cfg.faults.timed:
            if f.done or self.t + 1e-9 < f.t_s:
                continue
            f.done = True
            if f.kind == "heartbeat_stop":
                self.hb_stopped_at = self.t
                self.hb_stop_metrics["hb_stop_t"] = self.t
                self.hb_stop_metrics["hb_last_sent_t"] = self.hb_last_sent
                self.events.add(self.t, "inject", "heartbeat_stop")
            elif f.kind == "freeze":
                self.sensors.freeze(f.arg)
                self.events.add(self.t, "inject", f"freeze {f.arg}")
            elif f.kind == "motor_fail":
                if self.motors is None:
                    raise HilError("motor_fail needs --emulate motors")
                self.motors.drivers[int(f.arg) - 1].fail()
                self.events.add(self.t, "inject", f"motor_fail {f.arg}")

    # -- rows ----------------------------------------------------------------------------------
    def log_row(self) -> None:
        cmd = self.board.cmd
        assert cmd is not None
        eta, nu = self.plant.eta, self.plant.nu
        speeds = self.motors.speeds if self.motors is not None else self.speeds_meas
        thrust = self.plant.thrust
        cur = self.plant.current_ned
        row: dict[str, float] = {"t": self.t}
        for i, a in enumerate(("x", "y", "z", "phi", "theta", "psi")):
            row[a] = float(eta[i])
        for i, a in enumerate(("u", "v", "w", "p", "q", "r")):
            row[a] = float(nu[i])
        for i in range(4):
            row[f"volt_{i + 1}"] = cmd.volts[i]
            row[f"speed_{i + 1}"] = float(speeds[i])
            row[f"thrust_{i + 1}"] = float(thrust[i])
        for i, a in enumerate(("cur_n", "cur_e", "cur_d")):
            row[a] = float(cur[i])
        hb = self.board.hb
        row["ins_health"] = float(hb.ins_ok) if hb is not None else math.nan
        row["tick"] = float(self.tick)
        row["board_mode"] = float(hb.mode) if hb is not None else math.nan
        row["enable"] = float(cmd.enable)
        row["inj_dropped"] = float(self.injector.n_dropped)
        row["inj_corrupted"] = float(self.injector.n_corrupted)
        self.log.add_row(row)
        self.tracking_rows += 1

    def _cycle_row(self) -> bool:
        """After a ThrusterCmd: start/stop tracking and log. Returns True when the run is done."""
        cmd = self.board.cmd
        if cmd is None:
            return False
        if self.t_track0 is None and cmd.enable:
            self.t_track0 = self.t
            self.events.add(self.t, "host", "tracking started (log starts)")
            if self.cfg.scenario.current_from_tracking:
                # The current schedule counts from here, as rov_sil's does.
                self.plant.set("current.t0_s", self.t + self.plant.get("current.t0_s"))
            self.current_t0_s = self.plant.get("current.t0_s")
        if self.t_track0 is None:
            return False
        if self.t >= self.t_track0 + self.cfg.scenario.duration_s - 0.5 * self.dt:
            self.t_end = self.t
            return True
        self.log_row()
        return False

    def progress(self) -> None:
        if self.cfg.quiet or self.t < self._next_progress:
            return
        self._next_progress += self.cfg.progress_every_s
        left = ""
        if self.t_track0 is not None:
            left = f", {self.t - self.t_track0:.0f}/{self.cfg.scenario.duration_s:g} s tracked"
        eta = self.plant.eta
        print(f"rov-hil: t = {self.t:6.1f} s, board {self.board.mode_name}{left}, "
              f"pos [{eta[0]:.2f} {eta[1]:.2f} {eta[2]:.2f}] m, "
              f"wall {time.monotonic() - self.wall0:.1f} s", file=sys.stderr, flush=True)

    # -- the two loops -------------------------------------------------------------------------
    def _give_up_t(self) -> float:
        return self.cfg.scenario.firmware.get("app.align_s", 1.0) + 60.0

    def _plant_window(self, pending: list[tuple[str, can.Message]]) -> None:
        for j in range(self.steps):
            t = self.t + j * self.dt
            speeds = self._motor_speeds(t)
            self.plant.step_speeds(speeds, self.dt)
            mask, s = self.plant.poll_sensors()
            if mask:
                pending.extend(self.sensors.frames(mask, s))

    def _motor_speeds(self, t: float) -> list[float]:
        """Speeds for the next plant step: the emulated drivers' mean over the step, or (real
        drivers, or ``speeds_from = "status"``) the last MotorStatus Speed of each driver."""
        if self.motors is None:
            return self.speeds_meas
        model = self.motors.step(self.dt, t)
        return model if self.cfg.speeds_from == "model" else self.speeds_meas

    def _send_status(self, only: int | None = None) -> None:
        """MotorStatus of every emulated driver (or only of driver ``only``, 1..4)."""
        assert self.motors is not None
        frames = self.motors.status_frames() if only is None else \
            [self.motors.drivers[only - 1].status_frame()]
        for f in frames:
            if self.cfg.speeds_from == "status":
                # What a real rig gives the host: the Speed field of the frame, 200 Hz.
                i = self.motor_ids[f.arbitration_id]
                self.speeds_meas[i - 1] = float(protocol.decode(f.arbitration_id, f.data)["Speed"])
            self.send_frame(protocol.message(f.arbitration_id).name, f)

    def run_lockstep(self) -> None:
        mask, s = self.plant.poll_sensors()
        pending = self.sensors.frames(mask, s)
        while True:
            self.t = self.tick * self.cycle_s
            if self.stop_requested():
                self.interrupted = True
                self.events.add(self.t, "host", "stop requested")
                return
            self.timed_faults()
            if self.t_track0 is None:
                if self.t > self._give_up_t():
                    raise HilError(f"the board never started tracking within {self.t:.0f} s "
                                   f"(last heartbeat: {self.board.hb})")
                self.sequence()
            if self.heartbeat_due():
                self.send_heartbeat()
            for name, frame in pending:
                self.send_frame(protocol.message(frame.arbitration_id).name, frame)
            pending = []
            self.release_delayed()
            self.send("HilTick", {"TickCounter": self.tick})
            self._await_cycle()
            self._await_telemetry()
            if self.motors is not None:
                self._send_status()
            if self._cycle_row():
                return
            self.progress()
            self._plant_window(pending)
            self.tick += 1

    def _await_cycle(self) -> None:
        before = self.board.cycles
        deadline = time.monotonic() + self.cfg.tick_timeout_s
        while self.board.cycles == before:
            left = deadline - time.monotonic()
            if left <= 0.0:
                self.tick_timeouts += 1
                self.events.add(self.t, "host", f"no ThrusterCmd for tick {self.tick}")
                if self.tick_timeouts >= 3 and self.board.cycles == 0:
                    raise HilError(
                        f"the board sends no ThrusterCmd in reply to HilTick (waited "
                        f"{self.cfg.tick_timeout_s:g} s x 3): is it in --lockstep mode, on this "
                        "bus, at 1 Mbit/s?")
                if self.tick_timeouts >= 50:
                    raise HilError("the board stopped answering HilTick (50 timeouts)")
                return
            self.pump(min(left, 0.05))

    def _await_telemetry(self) -> None:
        """Lockstep: the board sends the telemetry due right after ThrusterCmd (Nav*, Ctrl*
        when TickCounter % 4 == 0, BoardHeartbeat when % 20 == 0); waiting for it keeps the run
        deterministic (the host acts on the heartbeat of tick k before tick k + 1)."""
        due = set()
        if self.tick % self.cfg.telemetry_decim == 0:
            due |= {"NavPosition", "NavAttitude", "NavVelocity", "CtrlTrackErr", "CtrlSurface"}
        if self.tick % self.cfg.heartbeat_decim == 0:
            due.add("BoardHeartbeat")
        if not due:
            return
        self._due = due
        deadline = time.monotonic() + 0.2
        while self._due and time.monotonic() < deadline:
            self.pump(0.02)
        if self._due:
            self.telemetry_timeouts += 1
        self._due = set()

    def run_realtime(self) -> None:
        period = int(round(self.dt * 1e9))
        t0 = time.monotonic_ns()
        n = 0
        last_cycles = self.board.cycles
        hb_wall = -1e9
        mask, s = self.plant.poll_sensors()
        for _, f in self.sensors.frames(mask, s):
            self.send_frame(protocol.message(f.arbitration_id).name, f)
        while True:
            target = t0 + n * period
            while True:
                now = time.monotonic_ns()
                left = target - now
                if left <= 0:
                    break
                if left > 300_000:
                    self.pump((left - 200_000) * 1e-9)
                elif not self.pump(0.0):
                    pass  # spin for the last 0.3 ms
            late = now - target
            self.jitter_ns.append(late)
            if late > period:
                self.overruns += 1
                if late > 50_000_000 and not self._warned_late:
                    self._warned_late = True
                    self.events.add(n * self.dt, "host", f"loop {late / 1e6:.0f} ms late")
                    print(f"rov-hil: real-time loop {late / 1e6:.0f} ms behind schedule (a loaded "
                          "machine?); see loop_jitter_* in metrics.json", file=sys.stderr)
            self.drain()
            self.t = n * self.dt
            if self.stop_requested():
                self.interrupted = True
                self.events.add(self.t, "host", "stop requested")
                return
            if self.board.cycles != last_cycles:
                last_cycles = self.board.cycles
                if self._cycle_row():
                    return
            if n % self.steps == 0:
                self.tick = n // self.steps
                self.timed_faults()
                if self.t_track0 is None:
                    if self.t > self._give_up_t():
                        raise HilError(f"the board never started tracking within {self.t:.0f} s")
                    self.sequence()
                self.progress()
            if self.motors is not None and n % self.steps < 4:
                # Real drivers are not synchronised: driver i reports at step i - 1 of each
                # 5 ms cycle, which also spreads the host's work over the cycle.
                self._send_status(only=n % self.steps + 1)
            # Heartbeat on the wall clock: if the loop falls behind, plant time lags, but the
            # board's time-out runs on its own clock.
            wall = time.monotonic()
            if wall - hb_wall >= 1.0 / self.cfg.heartbeat_hz:
                hb_wall = wall
                self.send_heartbeat()
            self.release_delayed()
            speeds = self._motor_speeds(self.t)
            self.plant.step_speeds(speeds, self.dt)
            mask, s = self.plant.poll_sensors()
            if mask:
                for _, f in self.sensors.frames(mask, s):
                    self.send_frame(protocol.message(f.arbitration_id).name, f)
            n += 1

    # -- shutdown ------------------------------------------------------------------------------
    def disarm(self, timeout_s: float = 1.0) -> None:
        """DISARM, then keep the board cycling until it reports DISARMED with Enable = 0."""
        self.send("ArmCmd", {"ArmRequest": 0})
        self.events.add(self.t, "host", "DISARM sent")
        deadline = time.monotonic() + timeout_s
        t_sent = self.t
        extra = 0
        while time.monotonic() < deadline:
            if self.cfg.lockstep:
                self.tick += 1
                self.t = self.tick * self.cycle_s
                if self.heartbeat_due():
                    self.send_heartbeat(HOST_STOPPING)
                self.send("HilTick", {"TickCounter": self.tick})
                self._await_cycle_quiet()
            else:
                self.pump(0.01)
                self.t += 0.01
            hb, cmd = self.board.hb, self.board.cmd
            if (hb is not None and hb.t > t_sent and hb.mode == MODE_DISARMED
                    and cmd is not None and not cmd.enable):
                break
            extra += 1
            if extra % 40 == 0:
                self.send("ArmCmd", {"ArmRequest": 0})
        self.drain()
        hb, cmd = self.board.hb, self.board.cmd
        self.final_mode = hb.mode if hb is not None else None
        self.final_enable = cmd.enable if cmd is not None else None
        self.events.add(self.t, "host", f"final board mode {self.board.mode_name}, "
                        f"enable {self.final_enable}")

    def _await_cycle_quiet(self) -> None:
        before = self.board.cycles
        deadline = time.monotonic() + min(self.cfg.tick_timeout_s, 0.2)
        while self.board.cycles == before and time.monotonic() < deadline:
            self.pump(0.02)

    def run(self) -> dict[str, Any]:
        """Runs to the end (or a stop request) and writes log.csv, events.csv, metrics.json."""
        error: BaseException | None = None
        try:
            if self.cfg.lockstep:
                self.run_lockstep()
            else:
                self.run_realtime()
        except BaseException as exc:  # noqa: BLE001 - disarm whatever happened, then re-raise
            error = exc
        try:
            self.disarm()
        except Exception as exc:  # noqa: BLE001
            print(f"rov-hil: disarm failed: {exc}", file=sys.stderr)
        metrics = self.finish(error)
        if error is not None:
            raise error
        return metrics

    def finish(self, error: BaseException | None) -> dict[str, Any]:
        self.log.close()
        wall = time.monotonic() - self.wall0
        m: dict[str, Any] = {}
        cols = self.log.columns_for_metrics()
        if self.log.rows >= 2:
            m.update(compute_metrics(cols))
        m["wall_s"] = wall
        m["rt_factor"] = (self.t / wall) if wall > 0 else None
        m["controller"] = self.cfg.controller
        m["scenario"] = self.cfg.scenario.name
        m["seed"] = self.cfg.seed
        m["mode"] = "hil-lockstep" if self.cfg.lockstep else "hil-realtime"
        j = np.asarray(self.jitter_ns, dtype=float) * 1e-3
        m["loop_jitter_p50_us"] = float(np.percentile(j, 50)) if j.size else None
        m["loop_jitter_p99_us"] = float(np.percentile(j, 99)) if j.size else None
        m["loop_jitter_max_us"] = float(j.max()) if j.size else None
        m["loop_overruns"] = self.overruns
        m["tick_timeouts"] = self.tick_timeouts
        m["telemetry_timeouts"] = self.telemetry_timeouts
        m.update(self.stats.summary(self.t))
        m["inject"] = self.cfg.faults.specs
        m["inject_dropped"] = self.injector.n_dropped
        m["inject_corrupted"] = self.injector.n_corrupted
        m["inject_delayed"] = int(sum(self.injector.delayed.values()))
        m["inject_dropped_by_msg"] = dict(self.injector.dropped)
        m["sensor_values_clipped"] = self.sensors.clipped
        hb = self.board.hb
        m["board_e2e_errors"] = hb.e2e_errors if hb is not None else None
        m["board_dropped_frames"] = hb.dropped_frames if hb is not None else None
        m["board_final_mode"] = MODES.get(self.final_mode, self.final_mode) \
            if self.final_mode is not None else None
        m["board_final_enable"] = self.final_enable
        m["t_track0"] = self.t_track0
        m["log_rows"] = self.log.rows
        m["interrupted"] = self.interrupted
        m["error"] = None if error is None else f"{type(error).__name__}: {error}"
        m.update(self.hb_stop_metrics)
        m["notes"] = ("HIL log: tau_*, s_*, sat_flags are NaN (not on the bus); x_hat/x_d/sr "
                      "interpolated from 50 Hz telemetry; ins_health = BoardHeartbeat.InsOk")
        m.update(self.cfg.extra_metrics)
        from rovhil.runlog import _json_safe  # same NaN -> null rule as write_run
        import json

        def safe(v: Any) -> Any:
            if isinstance(v, dict):
                return {k: safe(x) for k, x in v.items()}
            if isinstance(v, list):
                return [safe(x) for x in v]
            return _json_safe(v)

        (self.cfg.out_dir / "metrics.json").write_text(json.dumps(safe(m), indent=2) + "\n")
        self.events.close()
        self.plant.close()
        return m
