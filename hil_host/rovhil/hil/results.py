"""The results of a HIL run (mixed into ``rovhil.hil.loop.HilRun``): one log row per control
cycle while tracking, progress lines, and metrics.json at the end."""

from __future__ import annotations

import math
import sys
import time
from typing import Any

import numpy as np

from rovhil.analysis import compute_metrics
from rovhil.hil.board import MODES
from rovhil.hil.faults import max_err_pos_commanded


class Results:
    """The log rows, progress and metrics of ``HilRun``."""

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
        for i in range(self.n_thrusters):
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
        self.tracking_rows += 1
        self.defer(lambda: self.log.add_row(row))
        if self.live is not None and self.live.due(self.t):
            live, status = self.live, self.live_status()
            live.mark(self.t)
            self.defer(lambda: live.publish(row, status))

    def live_status(self) -> dict[str, float]:
        """What the live view and the terminal status show (numbers; mode as its code)."""
        hb = self.board.hb
        return {
            "board_mode_code": float(hb.mode) if hb is not None else math.nan,
            "tracked_s": self.t - self.t_track0 if self.t_track0 is not None else 0.0,
            "e2e_errors": float(sum(self.stats.e2e_errors.values())),
            "board_e2e_errors": float(hb.e2e_errors) if hb is not None else math.nan,
            "bus_load": self.stats.bits / max(self.t, 1e-9) / self.stats.bitrate,
            "loop_overruns": float(self.overruns),
        }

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
        if self.status_line is not None:
            if not self.status_line.due():
                return
            st = self.live_status()
            self.status_line.update(st["tracked_s"], {
                "board": self.board.mode_name, "e2e": int(st["e2e_errors"]),
                "board_e2e": self.board.hb.e2e_errors if self.board.hb is not None else "-",
                "bus": f"{st['bus_load']:.1%}", "overruns": self.overruns,
                "t": f"{self.t:.1f} s"})
            return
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

    def finish(self, error: BaseException | None) -> dict[str, Any]:
        self.run_deferred()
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
        m["vehicle"] = self.cfg.scenario.vehicle
        m["n_thrusters"] = self.n_thrusters
        m["seed"] = self.cfg.seed
        m["mode"] = "hil-lockstep" if self.cfg.lockstep else "hil-realtime"
        j = np.asarray(self.jitter_ns, dtype=float) * 1e-3
        m["loop_jitter_p50_us"] = float(np.percentile(j, 50)) if j.size else None
        m["loop_jitter_p99_us"] = float(np.percentile(j, 99)) if j.size else None
        m["loop_jitter_max_us"] = float(j.max()) if j.size else None
        m["loop_overruns"] = self.overruns
        m["rt_sched"] = self.rt_sched
        m["tick_timeouts"] = self.tick_timeouts
        m["telemetry_timeouts"] = self.telemetry_timeouts
        m.update(self.stats.summary(self.t))
        m["inject"] = self.cfg.faults.specs
        m["inject_dropped"] = self.injector.n_dropped
        m["inject_corrupted"] = self.injector.n_corrupted
        m["inject_delayed"] = int(sum(self.injector.delayed.values()))
        m["inject_dropped_by_msg"] = dict(self.injector.dropped)
        m["inject_corrupted_by_msg"] = dict(self.injector.corrupted)
        m["sensor_values_clipped"] = self.sensors.clipped
        hb = self.board.hb
        m["board_e2e_errors"] = hb.e2e_errors if hb is not None else None
        m["board_dropped_frames"] = hb.dropped_frames if hb is not None else None
        m["est_e2e_errors"] = self.board.est_e2e_errors  # EstInnov frames the host dropped
        m["extra_drivers"] = sorted(self.extra_drivers)
        r = self.board.arm_refused
        m["arm_refused"] = None if r is None else r.describe()
        m["board_final_mode"] = MODES.get(self.final_mode, self.final_mode) \
            if self.final_mode is not None else None
        m["board_final_enable"] = self.final_enable
        m["t_track0"] = self.t_track0
        m["log_rows"] = self.log.rows
        m["interrupted"] = self.interrupted
        m["error"] = None if error is None else f"{type(error).__name__}: {error}"
        m.update(self.hb_stop_metrics)
        m["faults"] = self.fault_track.entries(cols)
        m["max_err_pos_commanded"] = max_err_pos_commanded(cols) if self.log.rows else None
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
