"""End to end: rov-hil against the real board app (build/native/bin/rov_board, or $ROV_BOARD)
over SLCAN on a pty, lockstep, emulated motor drivers; compared with rov_sil.

Metrics compared with the SIL (same scenario, seed, duration), within 10 %: the tracking and
navigation metrics (iae_*, mse_*, max_err_pos, nav_rmse_pos) and tv_volts. Not compared:
``rmse_pos`` (null for runs shorter than 20 s, in both), ``hf_power_frac`` and
``reversals_per_10s``: they measure the small, noise-driven part of the voltages (spectrum
above 2 Hz; a handful of motor reversals in 10 s, one more or less is 12 %), and the HIL
voltages carry the 10 mV quantisation of ThrusterCmd and a start 2 cycles after the SIL's
(the board reports INS alignment in its 10 Hz heartbeat), so the same noise samples meet a
slightly shifted trajectory. ``saturation_frac`` must agree to 0.01 absolute (0 here).
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from rovhil.runlog import load_run

REPO = Path(__file__).resolve().parents[2]
BOARD = Path(os.environ.get("ROV_BOARD", REPO / "build" / "native" / "bin" / "rov_board"))
# The comparison with the SIL runs the scenario as it is (the firmware's default gains). The
# HSMC/PID ranking is checked with those and, when the campaign has produced them, with the
# tuned gains `make sil` uses (hil_host/campaigns/gains/tuned.ini); SIL and HIL always get the
# same.
TUNED = REPO / "hil_host" / "campaigns" / "gains" / "tuned.ini"
VARIANTS = {"default": []} | ({"tuned": ["--gains", str(TUNED)]} if TUNED.is_file() else {})
TUNED_ARGS = VARIANTS.get("tuned", [])  # issue 16's fault cases run with the tuned gains
DURATION = 10.0
SEED = 1
COMPARED = ("iae_x", "iae_y", "iae_z", "iae_psi", "mse_x", "mse_y", "mse_z", "mse_psi",
            "max_err_pos", "nav_rmse_pos", "tv_volts")

pytestmark = pytest.mark.skipif(
    not BOARD.is_file(),
    reason=f"{BOARD} is missing (the board app; `make native` builds it): end-to-end HIL "
    "tests need it",
)


def rov_hil(out: Path, *extra: str, controller: str = "hsmc", duration: float = DURATION,
            timeout: float = 120.0) -> dict:
    cmd = [sys.executable, "-m", "rovhil.hil.cli", "run", "--interface", "slcan",
           "--spawn-board", "--board-exe", str(BOARD), "--emulate", "motors", "--lockstep",
           "--scenario", "paper_helix", "--controller", controller, "--duration", str(duration),
           "--seed", str(SEED), "--out", str(out), "--quiet", *extra]
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
    assert p.returncode == 0, p.stderr
    return json.loads((out / "metrics.json").read_text())


def sil(rov_sil: Path, out: Path, controller: str, *extra: str) -> dict:
    subprocess.run([str(rov_sil), "--scenario", "paper_helix", "--controller", controller,
                    "--seed", str(SEED), "--duration", str(DURATION), "--out", str(out), *extra],
                   check=True, capture_output=True, timeout=120)
    return json.loads((out / "metrics.json").read_text())


@pytest.fixture(scope="module")
def runs(tmp_path_factory: pytest.TempPathFactory, rov_sil: Path) -> dict[str, dict]:
    d = tmp_path_factory.mktemp("hil_e2e")
    out: dict[str, dict] = {}
    for v, extra in VARIANTS.items():
        pre = "" if v == "default" else f"{v}_"
        for c in ("hsmc", "pid"):
            out[f"{pre}sil_{c}"] = sil(rov_sil, d / f"{pre}sil_{c}", c, *extra)
            out[f"{pre}hil_{c}"] = rov_hil(d / f"{pre}hil_{c}", *extra, controller=c)
            out[f"{pre}dir_{c}"] = {"path": d / f"{pre}hil_{c}"}
    return out


@pytest.mark.parametrize("controller", ["hsmc", "pid"])
def test_lockstep_metrics_within_10_percent_of_sil(runs: dict, controller: str) -> None:
    s, h = runs[f"sil_{controller}"], runs[f"hil_{controller}"]
    assert h["sim_s"] == pytest.approx(s["sim_s"], abs=1e-9)
    bad = {k: (s[k], h[k]) for k in COMPARED if abs(h[k] - s[k]) > 0.10 * abs(s[k])}
    assert not bad, f"HIL vs SIL beyond 10 %: {bad}"
    assert abs(h["saturation_frac"] - s["saturation_frac"]) <= 0.01
    assert h["nan_outputs"] == 0 and h["e2e_errors"] == 0 and h["tick_timeouts"] == 0
    assert h["board_final_mode"] == "DISARMED" and h["board_final_enable"] is False
    assert 0.15 < h["bus_load"] < 0.35


def test_status_frame_speeds_also_within_10_percent(runs: dict, tmp_path: Path) -> None:
    # The plant stepped with the Speed of the MotorStatus frames (200 Hz, 1e-3 V_tach), the
    # data path of a real rig, instead of the emulated drivers' 1 kHz speeds.
    h = rov_hil(tmp_path / "status", "--speeds-from", "status")
    s = runs["sil_hsmc"]
    bad = {k: (s[k], h[k]) for k in COMPARED if abs(h[k] - s[k]) > 0.10 * abs(s[k])}
    assert not bad, f"HIL vs SIL beyond 10 %: {bad}"


@pytest.mark.parametrize("variant", list(VARIANTS))
def test_hsmc_versus_pid_ranks_as_in_sil(runs: dict, variant: str) -> None:
    # Eq. 46 per axis, Lambda(HSMC, PID) in %. Where the SIL separates the controllers
    # (|Lambda| > 5 %), HIL ranks them the same way, on all four axes. For x, y, z, HIL's Lambda
    # is also within 10 points of SIL's (each IAE reproduces to a few %, their relative
    # difference to about twice that). Not for psi: the trajectory starts at the heading
    # estimate of the start cycle, 2 cycles later in HIL, and that estimate moves by about
    # 1e-3 rad between those cycles: a constant offset of psi_d for the whole run, as large as
    # the tuned controllers' heading error (about 4e-3 rad), so iae_psi reproduces to about
    # 20 % only. Default gains, 10 s: within 5 % on every axis in SIL (no winner, and HIL must
    # not invent one); tuned gains: HSMC ahead in x and y, PID in z and psi.
    pre = "" if variant == "default" else f"{variant}_"

    def lam(a: float, b: float) -> float:
        return (a - b) / (0.5 * (a + b)) * 100.0

    for k in ("iae_x", "iae_y", "iae_z", "iae_psi"):
        ls = lam(runs[f"{pre}sil_hsmc"][k], runs[f"{pre}sil_pid"][k])
        lh = lam(runs[f"{pre}hil_hsmc"][k], runs[f"{pre}hil_pid"][k])
        if k != "iae_psi":
            assert abs(lh - ls) <= 10.0, (k, ls, lh)
        if abs(ls) > 5.0:
            assert (lh < 0) == (ls < 0), (k, ls, lh)


def test_log_has_the_sil_columns_and_the_telemetry(runs: dict) -> None:
    log = load_run(runs["dir_hsmc"]["path"])
    assert log.n == int(DURATION * 200)
    for c in ("x_hat", "y_hat", "psi_hat", "x_d", "z_d", "psi_d", "sr_x", "volt_1", "speed_1"):
        assert np.all(np.isfinite(log[c])), c
    assert np.max(np.abs(log["x_hat"] - log["x"])) < 0.1


def test_heartbeat_stop_fails_safe_within_300_ms(tmp_path: Path) -> None:
    m = rov_hil(tmp_path / "hb", "--inject", "heartbeat_stop=6", duration=6.0)
    assert m["failsafe_cause"] == "HOST_HEARTBEAT_TIMEOUT"
    # The heartbeat contract (docs/protocol.md): from the first heartbeat not sent, 0 V
    # commands and the FAILSAFE status both within 300 ms of host (plant) time; the board
    # waits for more than the 200 ms time-out after the last one sent.
    assert m["hb_stop_to_zero_cmd_s"] <= 0.300 + 1e-9
    assert m["hb_stop_to_failsafe_s"] <= 0.300 + 1e-9
    assert m["hb_stop_t"] + m["hb_stop_to_zero_cmd_s"] - m["hb_last_sent_t"] > 0.200
    log = load_run(tmp_path / "hb")
    late = log.t >= m["hb_stop_t"] + m["hb_stop_to_zero_cmd_s"]
    assert np.any(late)
    assert np.all(log["volt_1"][late] == 0.0) and np.all(log["enable"][late] == 0)
    assert np.all(log["board_mode"][log.t >= m["hb_stop_t"] + 0.3] == 4)


def _mode_at(log, t: float) -> int:
    return int(log["board_mode"][np.searchsorted(log.t, t)])


def test_dvl_dropout_keeps_tracking_and_a_dvl_bias_degrades(tmp_path: Path) -> None:
    # Issue 16's dropout=dvl@8-11 and bias=dvl:0.1@8, shortened into one run: a 2 s bottom-lock
    # loss is no fault (dead reckoning, no failsafe), a 0.1 m/s bias step is caught by the
    # test ratio and ends in the degraded HOLD (docs/protocol.md).
    m = rov_hil(tmp_path / "dvl", "--inject", "dropout=dvl@3-5", "--inject", "bias=dvl:0.1@7",
                *TUNED_ARGS, duration=10.0)
    drop, bias = m["faults"]
    assert drop["detect_t"] is None and drop["cause"] is None
    assert bias["cause"] == "DVL_LOST" and bias["detect_latency_s"] <= 2.0
    assert m.get("failsafe_cause") is None
    log = load_run(tmp_path / "dvl")
    during = (log.t >= 3.0) & (log.t < 7.0)
    assert np.all(log["board_mode"][during] == 2)  # TRACKING through the dropout
    err = np.sqrt(sum((log[a] - log[f"{a}_d"]) ** 2 for a in ("x", "y", "z")))
    assert np.max(err[during]) <= 0.3
    assert _mode_at(log, bias["detect_t"] + 0.1) == 3  # HOLD, degraded
    # The board's estimator status (EstInnov, issue 16 item 3) in the log: a healthy, fused
    # DVL before the bias; after the detection isolated by its test ratio (INNOVATION)
    before = (log.t >= 5.5) & (log.t < 7.0)
    assert np.all(log["healthy_dvl"][before] == 1) and np.all(log["isolated_dvl"][before] == 0)
    assert np.median(log["test_ratio_dvl"][before]) < 1.0
    assert np.all(np.isfinite(log["innov_var_dvl_x"][before]))
    after = log.t >= bias["detect_t"] + 0.2
    assert np.all(log["isolated_dvl"][after] == 1) and np.all(log["healthy_dvl"][after] == 0)
    assert np.all(log["fault_cause_dvl"][after] == 4)  # FaultCause INNOVATION
    assert np.all(log["healthy_depth"][after] == 1) and np.all(log["healthy_heading"][after] == 1)
    events = (tmp_path / "dvl" / "events.csv").read_text()
    assert "HOLD cause=DVL_LOST" in events and "dropout dvl end" in events


def _degraded_hold_checks(m: dict, f: dict, log) -> None:
    """Issue 16's degraded HOLD: the reference frozen where the vehicle was at the transition
    (x_d, y_d constant to the telemetry's resolution), braked there, and the position error
    against that reference within 0.5 m over the whole run, with no failsafe."""
    assert m.get("failsafe_cause") is None and f["board_mode_end"] == "HOLD"
    held = log.t >= f["detect_t"] + 0.1
    assert _mode_at(log, f["detect_t"] + 0.1) == 3 and np.all(log["enable"][held] == 1)
    for a in ("x_d", "y_d", "z_d"):
        assert np.ptp(log[a][held]) < 0.005, a
    # no FAILSAFE: every row commands a reference, so both figures are the same
    assert m["max_err_pos_commanded"] == pytest.approx(m["max_err_pos"])
    assert m["max_err_pos"] <= 0.5  # without the braking, the vehicle coasts 0.58 m past


def test_frozen_dvl_degrades_and_frozen_imu_fails_safe(tmp_path: Path) -> None:
    # Issue 16's freeze=dvl@8 and freeze=imu@8, shortened (at 6 s the helix's 0.3 m/s is
    # reached): the DVL ends in the degraded HOLD, braked (app.brake_s) then without
    # horizontal thrust; the IMU in FAILSAFE with 0 V.
    m = rov_hil(tmp_path / "fdvl", "--inject", "freeze=dvl@6", "--gains", str(TUNED),
                duration=10.0)
    (f,) = m["faults"]
    assert f["cause"] == "DVL_LOST" and f["detect_latency_s"] <= 0.5
    _degraded_hold_checks(m, f, load_run(tmp_path / "fdvl"))
    m = rov_hil(tmp_path / "fimu", "--inject", "freeze=imu@4", "--gains", str(TUNED),
                duration=6.0)
    (f,) = m["faults"]
    assert m["failsafe_cause"] == "IMU_FAULT" and f["cause"] == "IMU_FAULT"
    assert f["detect_latency_s"] <= 0.5 and f["failsafe_t"] - f["inject_t"] <= 0.5
    assert f["max_abs_volt_after_failsafe"] == 0.0 and f["board_mode_end"] == "FAILSAFE"
    log = load_run(tmp_path / "fimu")
    late = log.t >= f["detect_t"]
    assert np.all(log["volt_1"][late] == 0.0) and np.all(log["enable"][late] == 0)
    # up to the failsafe the tracking is undisturbed; after it nothing is commanded
    assert m["max_err_pos_commanded"] <= 0.1


def test_frozen_depth_and_heading_detected_within_half_a_second(tmp_path: Path) -> None:
    # Issue 16's freeze=depth@8 and freeze=heading@8, shortened: the depth is caught by the
    # frozen-against-motion test on the helix's descent (docs/nav.md section 10) and ends in
    # FAILSAFE DEPTH_LOST with 0 V; the heading's four repeats end in the degraded HOLD.
    # (at 6 s the helix's descent has reached its 0.05 m/s; just after the start it has not)
    m = rov_hil(tmp_path / "fdepth", "--inject", "freeze=depth@6", "--gains", str(TUNED),
                duration=7.5)
    (f,) = m["faults"]
    assert f["cause"] == "DEPTH_LOST" and f["detect_latency_s"] <= 0.5
    assert m["failsafe_cause"] == "DEPTH_LOST" and f["board_mode_end"] == "FAILSAFE"
    assert f["max_abs_volt_after_failsafe"] == 0.0
    log = load_run(tmp_path / "fdepth")
    late = log.t >= f["detect_t"]
    assert np.all(log["volt_1"][late] == 0.0)
    m = rov_hil(tmp_path / "fhead", "--inject", "freeze=heading@6", "--gains", str(TUNED),
                duration=10.0)
    (f,) = m["faults"]
    assert f["cause"] == "HEADING_LOST" and f["detect_latency_s"] <= 0.5
    _degraded_hold_checks(m, f, load_run(tmp_path / "fhead"))


def test_corrupt_crc_all_does_not_trip_the_board(tmp_path: Path) -> None:
    # Issue 16's case, shortened from 60 s: 5 % of every host frame corrupted (heartbeats,
    # sensors, motor status, commands); tracking completes without a failsafe.
    m = rov_hil(tmp_path / "crc", "--inject", "corrupt_crc=0.05:all", duration=15.0)
    assert m["inject_corrupted"] > 100
    assert m["inject_corrupted_by_msg"].get("HostHeartbeat", 0) >= 5
    assert m.get("failsafe_cause") is None
    assert m["board_final_mode"] == "DISARMED"  # the run's end, after TRACKING
    log = load_run(tmp_path / "crc")
    assert not np.any(log["board_mode"] == 4)
    assert m["max_err_pos"] < 0.5


def test_ten_percent_frame_loss_completes_with_bounded_error(tmp_path: Path, runs: dict) -> None:
    m = rov_hil(tmp_path / "drop", "--inject", "drop=0.1")
    assert m["log_rows"] == int(DURATION * 200) and m["error"] is None
    sent = sum(v for k, v in m["bus_frames_per_s"].items() if k.split()[1].startswith("Hil")
               and k.split()[1] != "HilTick") * m["bus_elapsed_s"]
    assert m["inject_dropped"] / (sent + m["inject_dropped"]) == pytest.approx(0.1, abs=0.02)
    assert m["board_final_mode"] == "DISARMED"
    ref = runs["sil_hsmc"]
    assert m["max_err_pos"] < 2.0 * ref["max_err_pos"]
    assert m["iae_x"] < 1.5 * ref["iae_x"] and m["iae_y"] < 1.5 * ref["iae_y"]


def test_sigint_mid_run_leaves_a_complete_log_and_a_disarmed_board(tmp_path: Path) -> None:
    out = tmp_path / "int"
    cmd = [sys.executable, "-m", "rovhil.hil.cli", "run", "--interface", "slcan",
           "--spawn-board", "--board-exe", str(BOARD), "--emulate", "motors", "--lockstep",
           "--scenario", "paper_helix", "--duration", "300", "--out", str(out), "--quiet"]
    p = subprocess.Popen(cmd, stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline:
            log = out / "log.csv"
            if log.exists() and log.read_text().count("\n") > 400:
                break
            time.sleep(0.1)
        p.send_signal(signal.SIGINT)
        _, err = p.communicate(timeout=30)
    finally:
        if p.poll() is None:
            p.kill()
    assert p.returncode == 130, err
    m = json.loads((out / "metrics.json").read_text())
    assert m["interrupted"] and m["board_final_mode"] == "DISARMED"
    assert m["board_final_enable"] is False
    log = load_run(out)
    assert log.n == m["log_rows"] > 400
    assert np.all(np.isfinite(log["x_hat"])) and np.all(np.diff(log.t) > 0)
    events = (out / "events.csv").read_text()
    assert "stop requested" in events and "DISARM sent" in events
    board_log = (out / "board.log").read_text()
    assert "mode DISARMED" in board_log.split("mode TRACKING")[-1]
    assert "exit (signal)" in board_log


def test_realtime_run_against_the_board(tmp_path: Path) -> None:
    # The board on its own 200 Hz clock, the host on a 1 ms schedule: no agreement with the
    # SIL is asked (timing depends on the machine's load), only a clean, sane run.
    out = tmp_path / "rt"
    cmd = [sys.executable, "-m", "rovhil.hil.cli", "run", "--interface", "slcan",
           "--spawn-board", "--board-exe", str(BOARD), "--emulate", "motors",
           "--scenario", "paper_helix", "--duration", "3", "--seed", str(SEED),
           "--out", str(out), "--quiet"]
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=60)
    assert p.returncode == 0, p.stderr
    m = json.loads((out / "metrics.json").read_text())
    assert m["mode"] == "hil-realtime" and m["board_final_mode"] == "DISARMED"
    assert m["loop_jitter_p99_us"] is not None and m["loop_overruns"] >= 0
    assert m["loop_jitter_p50_us"] < 1000.0  # most steps on time, whatever the load
    assert set(m["rt_sched"]) >= {"sched_fifo", "mlockall", "timerslack_ns"}
    # One row per board cycle (its own 200 Hz clock) for 3 s: never more; fewer when a loaded
    # machine delays the board (the make bench goal, tools/bench.d/hil_rt.sh, asks for more).
    assert 0.3 * 600 <= m["log_rows"] <= 1.05 * 600
    assert m["max_err_pos"] < 0.2 and m["nan_outputs"] == 0


def test_paramset_path_equals_board_arguments(tmp_path: Path) -> None:
    # The scenario's firmware parameters (and an override) sent as ParamSet frames while
    # DISARMED give the same run, byte for byte, as the same values given to rov_board --set;
    # without them (--params none) the override is missing and the run differs.
    logs = {}
    for how in ("can", "args", "none"):
        rov_hil(tmp_path / how, "--params", how, "--set", "hsmc.kd.x=400", duration=3.0)
        logs[how] = (tmp_path / how / "log.csv").read_bytes()
    assert logs["can"] == logs["args"]
    assert logs["can"] != logs["none"]
    assert "parameters set by ParamSet, all confirmed" in (tmp_path / "can" / "events.csv").read_text()


def test_motor_driver_failure_fails_safe(tmp_path: Path) -> None:
    m = rov_hil(tmp_path / "mf", "--inject", "motor_fail=2@5", duration=5.0)
    assert m["failsafe_cause"] == "MOTOR_FAULT"
    assert 5.0 <= m["failsafe_t"] <= 5.0 + 0.1 + 1e-9
    log = load_run(tmp_path / "mf")
    late = log.t >= 5.0 + 0.010  # status of tick k ingested at k+1, 0 V in that cycle
    assert np.all(log["enable"][late] == 0) and np.all(log["volt_2"][late] == 0.0)
    assert "motor_fail 2" in (tmp_path / "mf" / "events.csv").read_text()
