"""HIL host (rovhil.hil) against python-can's virtual bus and a fake board (fake_hil_board.py,
a stand-in for the lockstep contract used only to test the host's loop logic)."""

from __future__ import annotations

import csv
import json
import math
import uuid
from pathlib import Path

import can
import numpy as np
import pytest

from rovhil import protocol
from rovhil.hil import inject
from rovhil.hil.cli import build_parser
from rovhil.hil.board import MODE_FAILSAFE, MODE_HOLD, MODE_TRACKING, Heartbeat
from rovhil.hil.errors import HilError
from rovhil.hil.faults import FaultTracker, max_err_pos_commanded
from rovhil.hil.loop import HilRun, RunConfig
from rovhil.hil.motors import FAULT_CMD_E2E, FAULT_CMD_TIMEOUT, EmulatedDriver, MotorModel, ThrusterModel
from rovhil.hil.runlog_writer import RunLogWriter
from rovhil.hil.scenario import ScenarioError, load_scenario
from rovhil.hil.sensors_tx import SensorTx
from rovhil.plant import SENS_DEPTH, SENS_DVL
from rovhil.runlog import COLUMNS, load_run

from fake_hil_board import FakeBoard

BOARD_SENDS = {"ThrusterCmd", "ParamValue", "BoardHeartbeat", "NavPosition", "NavAttitude",
               "NavVelocity", "CtrlTrackErr", "CtrlSurface"}


# -- motor drivers -------------------------------------------------------------------------------
def test_motor_speed_reaches_63_percent_at_tau() -> None:
    m = MotorModel(ThrusterModel())
    for _ in range(250):
        m.step(10.0, 1e-3)
    w_ss = 0.964 * (10.0 - 4.7)
    assert m.speed == pytest.approx((1.0 - math.exp(-1.0)) * w_ss, rel=1e-9)
    assert m.speed / w_ss == pytest.approx(0.632, abs=1e-3)
    for _ in range(5000):
        m.step(10.0, 1e-3)
    assert m.speed == pytest.approx(w_ss, rel=1e-6)


@pytest.mark.parametrize("volts", [4.7, 4.0, 0.0, -3.99, -4.0])
def test_motor_dead_zone_gives_no_speed(volts: float) -> None:
    m = MotorModel(ThrusterModel())
    for _ in range(2000):
        m.step(volts, 1e-3)
    assert abs(m.speed) < 1e-12


def test_motor_saturates_at_10_volts_both_ways() -> None:
    for v, w in ((25.0, 0.964 * 5.3), (-25.0, -0.964 * 6.0)):
        m = MotorModel(ThrusterModel())
        for _ in range(5000):
            m.step(v, 1e-3)
        assert m.speed == pytest.approx(w, rel=1e-6)
        assert m.applied_v == pytest.approx(math.copysign(10.0, v))


def test_motor_mean_speed_matches_the_exact_integral() -> None:
    m = MotorModel(ThrusterModel())
    mean = m.step(8.0, 0.01)
    # The same interval in 10000 sub-steps: the mean of their end speeds.
    fine = MotorModel(ThrusterModel())
    ws = [fine.step(8.0, 1e-6) and fine.speed for _ in range(10000)]
    assert mean == pytest.approx(float(np.mean(ws)), rel=1e-3)
    assert m.speed == pytest.approx(fine.speed, rel=1e-9)


def _cmd(sender: protocol.E2ESender, volts: float, enable: int = 1) -> bytes:
    return sender.protect({"Enable": enable, "T1_Voltage": volts, "T2_Voltage": volts,
                           "T3_Voltage": volts, "T4_Voltage": volts})


def test_driver_applies_valid_commands_and_zeroes_bad_ones() -> None:
    d = EmulatedDriver(2, ThrusterModel())
    tx = protocol.E2ESender("ThrusterCmd")
    d.on_thruster_cmd(_cmd(tx, 8.0), 0.0)
    assert d.volts == pytest.approx(8.0) and d.enabled
    bad = bytearray(_cmd(tx, 8.0))
    bad[0] ^= 0xFF
    d.on_thruster_cmd(bytes(bad), 0.005)
    assert d.volts == 0.0 and not d.enabled and d.flags & FAULT_CMD_E2E
    st = protocol.decode("MotorStatus2", d.status_frame().data)
    assert st["Index"] == 2 and int(st["FaultFlags"]) & FAULT_CMD_E2E
    # Enable = 0 means 0 V whatever the setpoints.
    d2 = EmulatedDriver(1, ThrusterModel())
    d2.on_thruster_cmd(_cmd(protocol.E2ESender("ThrusterCmd"), 9.0, enable=0), 0.0)
    assert d2.volts == 0.0


def test_driver_times_out_to_zero_volts() -> None:
    d = EmulatedDriver(1, ThrusterModel())  # command timeout 50 ms
    d.on_thruster_cmd(_cmd(protocol.E2ESender("ThrusterCmd"), 9.0), 0.0)
    for k in range(50):
        d.step(1e-3, k * 1e-3)
    w_peak = d.motor.speed
    assert w_peak == pytest.approx(0.964 * 4.3 * (1 - math.exp(-0.05 / 0.25)), rel=1e-6)
    assert not d.flags & FAULT_CMD_TIMEOUT
    for k in range(50, 2000):
        d.step(1e-3, k * 1e-3)
    assert abs(d.motor.speed) < 0.001 * w_peak and d.flags & FAULT_CMD_TIMEOUT


def test_status_frames_are_e2e_protected() -> None:
    d = EmulatedDriver(3, ThrusterModel())
    rx = protocol.E2EReceiver("MotorStatus3")
    for _ in range(20):
        assert rx.check(bytes(d.status_frame().data)).accepted


# -- scenario, injection syntax, CLI -------------------------------------------------------------
def test_scenario_splits_plant_firmware_and_runner_settings() -> None:
    sc = load_scenario("paper_helix", ["hsmc.kd.x=321", "thruster.tau_s=0.3",
                                       "sil.duration_s=12"])
    assert sc.duration_s == 12.0 and sc.z0_m == 2.0 and sc.vehicle == "kaxan"
    assert sc.plant == {"current.profile": 1.0, "thruster.tau_s": 0.3}
    assert sc.firmware["hsmc.kd.x"] == 321.0 and sc.firmware["traj.kind"] == 1.0
    with pytest.raises(ScenarioError, match="unknown parameter"):
        load_scenario("paper_helix", ["nope.x=1"])
    with pytest.raises(ScenarioError, match="not a number"):
        load_scenario("paper_helix", ["hsmc.kd.x=abc"])
    with pytest.raises(ScenarioError, match="built-in"):
        load_scenario("no_such_scenario")
    assert load_scenario("paper_helix").current_from_tracking == 1.0
    assert load_scenario("paper_helix", ["sil.current_from_tracking=0"]).current_from_tracking == 0
    with pytest.raises(ScenarioError, match="must be 0 or 1"):
        load_scenario("paper_helix", ["sil.current_from_tracking=0.5"])


def test_inject_syntax() -> None:
    f = inject.parse(["drop=0.1", "corrupt_crc=0.05:all", "delay_ms=20:HilDvl",
                      "heartbeat_stop=30", "freeze=dvl@40", "motor_fail=2@50"])
    assert [(x.kind, x.value, x.target) for x in f.frame] == [
        ("drop", 0.1, "sensors"), ("corrupt_crc", 0.05, "all"), ("delay_ms", 20.0, "HilDvl")]
    assert [(x.kind, x.t_s, x.arg) for x in f.timed] == [
        ("heartbeat_stop", 30.0, ""), ("freeze", 40.0, "dvl"), ("motor_fail", 50.0, "2")]
    # drivers 1..8 (the DBC's) parse; beyond the vehicle's count the run refuses them
    for bad in ("drop=2", "drop=0.1:Nope", "freeze=gps@3", "motor_fail=9@1", "motor_fail=0@1",
                "explode=1", "x"):
        with pytest.raises(inject.InjectError):
            inject.parse([bad])


def test_inject_sensor_fault_syntax() -> None:
    f = inject.parse(["bias=dvl:0.1@8", "scale=depth:1.3@9", "dropout=dvl@8-11",
                      "noise=heading:3@5"])
    assert [(x.kind, x.t_s, x.arg, x.value, x.t_end) for x in f.timed] == [
        ("bias", 8.0, "dvl", 0.1, None), ("scale", 9.0, "depth", 1.3, None),
        ("dropout", 8.0, "dvl", 0.0, 11.0), ("noise", 5.0, "heading", 3.0, None)]
    assert f.specs == ["bias=dvl:0.1@8", "scale=depth:1.3@9", "dropout=dvl@8-11",
                       "noise=heading:3@5"]
    for bad in ("bias=dvl@8", "bias=gps:1@8", "dropout=dvl@11-8", "dropout=dvl@8",
                "noise=depth:0.5@1", "scale=dvl:x@1"):
        with pytest.raises(inject.InjectError):
            inject.parse([bad])


def test_sensor_mods_bias_scale_dropout_noise() -> None:
    tx = SensorTx()
    s = {"dvl_mps": [0.5, -0.2, 0.1], "dvl_valid": 1, "depth_m": 2.0}
    mods = tx.modify("dvl")
    mods.scale, mods.bias = 1.3, 0.1
    sig = protocol.decode("HilDvl", bytes(tx.frames(SENS_DVL, s)[0][1].data))
    assert sig["VelX"] == pytest.approx(0.5 * 1.3 + 0.1, abs=1e-3)
    assert sig["VelY"] == pytest.approx(-0.2 * 1.3 + 0.1, abs=1e-3)
    assert sig["Valid"] == 1
    mods.dropout = True
    assert protocol.decode("HilDvl", bytes(tx.frames(SENS_DVL, s)[0][1].data))["Valid"] == 0
    # depth untouched by the DVL's faults; its own extra noise has the sigma asked for
    d = tx.modify("depth")
    d.noise_sigma, d.rng = {"HilDepth": 0.05}, np.random.default_rng(1)
    z = [protocol.decode("HilDepth", bytes(tx.frames(SENS_DEPTH, s)[0][1].data))["Depth"]
         for _ in range(2000)]
    assert np.mean(z) == pytest.approx(2.0, abs=0.005)
    assert np.std(z) == pytest.approx(0.05, rel=0.1)


def test_injector_counts_match_the_probability() -> None:
    fi = inject.FrameInjector(inject.parse(["drop=0.1", "corrupt_crc=0.05"]).frame, seed=7)
    tx = protocol.E2ESender("HilImuGyro")
    rx = protocol.E2EReceiver("HilImuGyro", max_delta=14)
    n, passed, bad_crc = 20000, 0, 0
    for _ in range(n):
        out, _ = fi.apply("HilImuGyro", tx.protect({"Valid": 1, "GyroX": 0.1, "GyroY": 0.0,
                                                   "GyroZ": 0.0}))
        if out is None:
            continue
        passed += 1
        if rx.check(out) == protocol.E2EStatus.ECRC:
            bad_crc += 1
    assert fi.n_dropped == n - passed
    assert fi.n_dropped == pytest.approx(0.1 * n, rel=0.08)
    assert bad_crc == fi.n_corrupted == pytest.approx(0.05 * passed, rel=0.12)
    # Never touched: HilTick; not targeted by default: commands.
    assert fi.apply("HilTick", b"\0" * 6)[0] is not None
    assert all(fi.apply("ArmCmd", b"\0\0")[0] is not None for _ in range(200))


def test_help_shows_a_real_rig_and_a_rigless_example() -> None:
    text = build_parser()._subparsers._group_actions[0].choices["run"].format_help()  # type: ignore[union-attr]
    assert "--interface socketcan --channel can0" in text
    assert "--spawn-board --emulate motors --lockstep" in text


def test_writer_interpolates_telemetry_between_samples(tmp_path: Path) -> None:
    w = RunLogWriter(tmp_path / "log.csv")
    for k in range(9):
        w.add_row({"t": k * 0.005})
        if k % 4 == 0:
            t = k * 0.005
            w.add_telemetry("NavPosition", t, {"x_hat": t, "y_hat": 0.0, "z_hat": 2.0})
            w.add_telemetry("NavAttitude", t, {"phi_hat": 0.0, "theta_hat": 0.0,
                                               "psi_hat": math.pi - 0.01 + 0.5 * t})
            w.add_telemetry("CtrlTrackErr", t, {"e_x": 0.1, "e_y": 0.0, "e_z": 0.0,
                                                "e_psi": 0.0})
            w.add_telemetry("CtrlSurface", t, {"sr_x": 0.0, "sr_y": 0.0, "sr_z": 0.0,
                                               "sr_psi": 0.0})
    w.close()
    log = load_run(tmp_path)
    np.testing.assert_allclose(log["x_hat"], log["t"], atol=1e-12)
    np.testing.assert_allclose(log["x_d"], log["t"] - 0.1, atol=1e-12)
    # psi crosses +pi: interpolated the short way round, wrapped.
    unwrapped = np.unwrap(log["psi_hat"])
    np.testing.assert_allclose(np.diff(unwrapped), 0.5 * 0.005, atol=1e-9)


# -- the loop against the fake board -------------------------------------------------------------
def _run(tmp_path: Path, name: str, duration: float = 2.0, faults: list[str] | None = None,
         spy: bool = False, **kw: object) -> tuple[dict, FakeBoard, list[can.Message]]:
    ch = f"hil-{name}-{uuid.uuid4().hex[:8]}"
    fb = FakeBoard(ch)
    fb.start()
    bus = can.Bus(interface="virtual", channel=ch)
    spy_bus = can.Bus(interface="virtual", channel=ch) if spy else None
    sc = load_scenario("paper_helix", [f"sil.duration_s={duration}"])
    ids = {k: (3, i) for i, k in enumerate(sc.firmware)}
    cfg = RunConfig(scenario=sc, out_dir=tmp_path / name, lockstep=True, seed=1,
                    param_ids=ids, faults=inject.parse(faults or []), quiet=True, **kw)  # type: ignore[arg-type]
    try:
        m = HilRun(cfg, bus).run()
    finally:
        fb.stop()
        bus.shutdown()
    frames: list[can.Message] = []
    if spy_bus is not None:
        while (msg := spy_bus.recv(0.0)) is not None:
            frames.append(msg)
        spy_bus.shutdown()
    return m, fb, frames


@pytest.mark.parametrize("from_tracking", [1.0, 0.0])
def test_current_schedule_counts_from_the_start_of_tracking(tmp_path: Path,
                                                            from_tracking: float) -> None:
    # As in rov_sil: Eq. 41's t = 0 is the first tracking cycle, plus current.t0_s.
    ch = f"hil-cur-{uuid.uuid4().hex[:8]}"
    fb = FakeBoard(ch)
    fb.start()
    bus = can.Bus(interface="virtual", channel=ch)
    sc = load_scenario("paper_helix", ["sil.duration_s=0.5", "current.t0_s=1.5",
                                       f"sil.current_from_tracking={from_tracking:g}"])
    cfg = RunConfig(scenario=sc, out_dir=tmp_path / "c", lockstep=True, seed=1,
                    param_ids={k: (3, i) for i, k in enumerate(sc.firmware)}, quiet=True)
    try:
        run = HilRun(cfg, bus)
        run.run()
        t0 = run.current_t0_s
    finally:
        fb.stop()
        bus.shutdown()
    assert run.t_track0 is not None and run.t_track0 > 0.0
    assert t0 == pytest.approx(1.5 + (run.t_track0 if from_tracking else 0.0), abs=1e-12)


def test_lockstep_run_writes_the_sil_outputs(tmp_path: Path) -> None:
    m, fb, _ = _run(tmp_path, "a")
    log = load_run(tmp_path / "a")
    assert set(COLUMNS) <= set(log.columns)
    assert log.n == 400 and np.all(np.diff(log.t) > 0)
    np.testing.assert_allclose(np.diff(log.t), 0.005, atol=1e-9)
    for key in ("iae_x", "iae_psi", "mse_z", "max_err_pos", "nav_rmse_pos", "tv_volts",
                "hf_power_frac", "reversals_per_10s", "saturation_frac", "nan_outputs", "sim_s",
                "wall_s", "rt_factor", "controller", "scenario", "seed", "loop_overruns",
                "loop_jitter_p99_us", "bus_load", "bus_frames_per_s", "e2e_errors"):
        assert key in m, key
    saved = json.loads((tmp_path / "a" / "metrics.json").read_text())
    assert saved["controller"] == "hsmc" and saved["scenario"] == "paper_helix"
    assert saved["board_final_mode"] == "DISARMED" and saved["board_final_enable"] is False
    # The fake board pushes 6 V on T1, T2: above the dead zone, so the emulated motors spin up
    # with the 0.25 s lag and the plant moves forward (step_speeds from the drivers' speeds).
    w_ss = 0.964 * (6.0 - 4.7)
    k = int(round(0.25 / 0.005))
    assert log["speed_1"][k] == pytest.approx((1 - math.exp(-1)) * w_ss, rel=0.02)
    assert log["u"][-1] > 0.0 and log["x"][-1] > log["x"][0]
    assert np.all(log["volt_1"] == 6.0) and np.all(np.isnan(log["tau_x"]))
    assert m["tick_timeouts"] == 0 and m["e2e_errors"] == 0 and fb.e2e_errors == 0


def test_lockstep_run_is_deterministic(tmp_path: Path) -> None:
    _run(tmp_path, "r1", duration=1.0)
    _run(tmp_path, "r2", duration=1.0)
    a = (tmp_path / "r1" / "log.csv").read_bytes()
    assert a == (tmp_path / "r2" / "log.csv").read_bytes() and len(a) > 1000


def test_every_host_frame_is_e2e_protected(tmp_path: Path) -> None:
    _, _, frames = _run(tmp_path, "e2e", duration=1.0, spy=True)
    db = protocol.load_database()
    rx: dict[str, protocol.E2EReceiver] = {}
    seen: set[str] = set()
    for f in frames:
        name = db.get_message_by_frame_id(f.arbitration_id).name
        if name in BOARD_SENDS:
            continue
        assert protocol.is_e2e(protocol.message(name)), name
        r = rx.setdefault(name, protocol.E2EReceiver(name))
        st = r.check(bytes(f.data))
        assert st in (protocol.E2EStatus.OK, protocol.E2EStatus.OK_INITIAL), (name, st)
        seen.add(name)
    assert {"HilTick", "HilImuAccel", "HilImuGyro", "HilDvl", "HilDepth", "HilHeading",
            "HostHeartbeat", "ArmCmd", "ModeCmd", "ControllerSel", "ParamSet",
            "MotorStatus1", "MotorStatus4"} <= seen


def test_frame_loss_is_injected_counted_and_logged(tmp_path: Path) -> None:
    m, fb, frames = _run(tmp_path, "drop", duration=2.0, faults=["drop=0.1"], spy=True)
    db = protocol.load_database()
    sensors = [f for f in frames if db.get_message_by_frame_id(f.arbitration_id).name
               in inject.SENSOR_FRAME_NAMES]
    assert m["inject_dropped"] > 0
    total = len(sensors) + m["inject_dropped"]
    assert m["inject_dropped"] / total == pytest.approx(0.1, abs=0.03)
    assert set(m["inject_dropped_by_msg"]) <= inject.SENSOR_FRAME_NAMES
    log = load_run(tmp_path / "drop")
    assert log["inj_dropped"][-1] <= m["inject_dropped"] and log["inj_dropped"][-1] > 0
    assert m["log_rows"] == 400 and m["board_final_mode"] == "DISARMED"


def test_heartbeat_stop_fails_safe_within_300_ms(tmp_path: Path) -> None:
    m, fb, _ = _run(tmp_path, "hb", duration=2.0, faults=["heartbeat_stop=1.5"])
    # the contract (docs/protocol.md): more than one lost heartbeat (50 ms) before, < 300 ms
    assert 0.100 < m["hb_stop_to_zero_cmd_s"] <= 0.300 + 1e-9
    assert m["failsafe_cause"] == "HOST_HEARTBEAT_TIMEOUT"
    events = list(csv.DictReader((tmp_path / "hb" / "events.csv").open()))
    kinds = [(e["kind"], e["detail"]) for e in events]
    assert ("inject", "heartbeat_stop") in kinds
    assert any(k == "board_mode" and d.startswith("FAILSAFE") for k, d in kinds)
    log = load_run(tmp_path / "hb")
    after = log.t > 1.5 + 0.3
    assert np.all(log["volt_1"][after] == 0.0) and np.all(log["enable"][after] == 0)


def test_motor_fail_is_injected_and_the_board_sees_it(tmp_path: Path) -> None:
    m, fb, _ = _run(tmp_path, "mf", duration=2.0, faults=["motor_fail=2@1.5"])
    assert m["board_final_mode"] == "DISARMED"
    events = (tmp_path / "mf" / "events.csv").read_text()
    assert "motor_fail 2" in events and "FAILSAFE cause=MOTOR_FAULT" in events
    (f,) = m["faults"]
    assert f["spec"] == "motor_fail=2@1.5" and f["cause"] == "MOTOR_FAULT"
    assert f["inject_t"] == pytest.approx(1.5, abs=0.006)
    # the fake board fails safe in the next cycle; the host sees it in the next heartbeat
    assert 0.0 < f["detect_latency_s"] <= 0.1 + 0.006
    assert f["detect_t"] == pytest.approx(f["inject_t"] + f["detect_latency_s"])
    assert math.isfinite(f["max_err_pos_after_fault"])
    assert f["failsafe_t"] >= f["inject_t"] and f["max_abs_volt_after_failsafe"] == 0.0
    assert f["board_mode_end"] == "FAILSAFE"


def test_fault_entries_measure_against_the_commanded_reference() -> None:
    # A synthetic log: TRACKING to 1 s, the degraded HOLD to 2 s (its held reference), then
    # FAILSAFE (Enable 0), where x_d is only the estimate; the heartbeat reports it one row
    # late; a (wrong) -0.5 V in FAILSAFE is what max_abs_volt_after_failsafe shows.
    t = np.arange(0.0, 3.0, 0.5)
    mode = np.array([MODE_TRACKING, MODE_TRACKING, MODE_HOLD, MODE_HOLD, MODE_HOLD,
                     MODE_FAILSAFE], dtype=float)
    cols = {"t": t, "board_mode": mode, "enable": np.array([1.0, 1.0, 1.0, 1.0, 0.0, 0.0]),
            "x": np.array([0.0, 0.1, 0.5, 0.2, 5.0, 9.0]),
            "x_d": np.array([0.0, 0.0, 0.1, 0.1, 0.0, 0.0]),
            "y": np.zeros(6), "y_d": np.full(6, 0.3), "z": np.zeros(6), "z_d": np.zeros(6),
            "volt_1": np.array([1.0, 2.0, -3.0, 1.0, 0.0, -0.5]),
            "volt_2": np.array([1.0, 2.0, 3.0, 1.0, 0.0, 0.0])}
    assert max_err_pos_commanded(cols) == pytest.approx(0.5)  # at 1.0 s, in HOLD: hypot(.4, .3)
    ft = FaultTracker()
    ft.injected("freeze=imu@0.9", 0.9)
    ft.on_heartbeat(Heartbeat(t=1.95, mode=MODE_FAILSAFE, controller=0, ins_ok=False,
                              sensors_ok=True, host_ok=True, motors_ok=True, params_ok=True,
                              cause=5, e2e_errors=0, dropped_frames=0), 1.95)
    (f,) = ft.entries(cols)
    assert f["detect_latency_s"] == pytest.approx(1.05) and f["failsafe_t"] == 2.5
    assert f["max_err_pos_after_fault"] == pytest.approx(np.hypot(9.0, 0.3))
    assert f["max_abs_volt_after_failsafe"] == 0.5 and f["board_mode_end"] == "FAILSAFE"
    assert max_err_pos_commanded({"t": t}) != max_err_pos_commanded({"t": t})  # NaN: no Enable


def test_stop_request_disarms_and_leaves_a_complete_log(tmp_path: Path) -> None:
    ch = f"hil-stop-{uuid.uuid4().hex[:8]}"
    fb = FakeBoard(ch)
    fb.start()
    bus = can.Bus(interface="virtual", channel=ch)
    sc = load_scenario("paper_helix", ["sil.duration_s=30"])
    cfg = RunConfig(scenario=sc, out_dir=tmp_path / "stop", lockstep=True, seed=1,
                    param_ids={k: (3, i) for i, k in enumerate(sc.firmware)}, quiet=True)
    run = HilRun(cfg, bus, stop_requested=lambda: run.tracking_rows >= 100)
    try:
        m = run.run()
    finally:
        fb.stop()
        bus.shutdown()
    assert m["interrupted"] and m["log_rows"] == 100
    assert m["board_final_mode"] == "DISARMED" and fb.mode == 0
    log = load_run(tmp_path / "stop")
    assert log.n == 100 and np.all(np.isfinite(log["x_hat"]))


def test_realtime_run_holds_the_schedule_and_records_timing(tmp_path: Path) -> None:
    ch = f"hil-rt-{uuid.uuid4().hex[:8]}"
    fb = FakeBoard(ch, realtime=True)
    fb.start()
    bus = can.Bus(interface="virtual", channel=ch)
    sc = load_scenario("paper_helix", ["sil.duration_s=1.5"])
    cfg = RunConfig(scenario=sc, out_dir=tmp_path / "rt", lockstep=False, seed=1,
                    param_ids={k: (3, i) for i, k in enumerate(sc.firmware)}, quiet=True,
                    heartbeat_hz=20.0)
    try:
        m = HilRun(cfg, bus).run()
    finally:
        fb.stop()
        bus.shutdown()
    assert m["mode"] == "hil-realtime" and m["error"] is None
    # Plant time follows the wall clock: never far ahead of it (a free-running loop would
    # reach hundreds); the margin above 1 is disarm advancing the clock 10 ms per wait, even a
    # short one (1.26 measured once at load 10). Below 1 the wall time includes start-up and disarm, seconds on a loaded machine
    # (CI measured 0.596 beside other tests), so the floor only rules out a stalled schedule.
    # The tight real-time goals are measured in make bench (tools/bench.d/hil_rt.sh).
    assert 0.25 <= m["rt_factor"] <= 1.5
    # Most steps start on time (a loaded machine delays some, never the median by a period).
    assert 0.0 <= m["loop_jitter_p50_us"] < 1000.0
    assert m["loop_jitter_p99_us"] >= m["loop_jitter_p50_us"]
    assert isinstance(m["loop_overruns"], int) and m["loop_overruns"] < 0.5 * 1.5e3
    # What the real-time settings were (granted here: root; or the reason they were not).
    assert set(m["rt_sched"]) >= {"sched_fifo", "mlockall", "timerslack_ns"}
    # One row per board cycle (the fake board's own 200 Hz wall clock) for 1.5 s: never more,
    # fewer when the board's thread is starved on a loaded machine.
    assert 0.3 * 300 <= m["log_rows"] <= 1.05 * 300
    assert m["board_final_mode"] == "DISARMED"
    log = load_run(tmp_path / "rt")
    assert np.all(np.diff(log.t) > 0)


@pytest.mark.parametrize("board_thrusters, reason, missing, extra",
                         [(6, "MOTORS_MISSING", "5,6", "-"), (3, "MOTORS_EXTRA", "-", "4")])
def test_hil_refuses_to_arm_when_the_drivers_do_not_match(
        tmp_path: Path, board_thrusters: int, reason: str, missing: str, extra: str) -> None:
    # The host emulates the drivers of its vehicle (Kaxan: 1..4); a board built for another
    # vehicle never reports MotorsOk: the host asks with an ARM, the board answers ArmRefused,
    # and the run stops with the reason instead of waiting for ever.
    ch = f"hil-mm-{uuid.uuid4().hex[:8]}"
    fb = FakeBoard(ch, n_thrusters=board_thrusters)
    fb.start()
    bus = can.Bus(interface="virtual", channel=ch)
    sc = load_scenario("paper_helix", ["sil.duration_s=1"])
    out = tmp_path / "mm"
    cfg = RunConfig(scenario=sc, out_dir=out, lockstep=True, seed=1,
                    param_ids={k: (3, i) for i, k in enumerate(sc.firmware)}, quiet=True)
    try:
        with pytest.raises(HilError, match=rf"refuses to arm: {reason} missing={missing} "
                                           rf"extra={extra}"):
            HilRun(cfg, bus).run()
    finally:
        fb.stop()
        bus.shutdown()
    with (out / "events.csv").open() as f:
        rows = [r for r in csv.DictReader(f) if r["kind"] == "arm_refused"]
    assert rows and rows[0]["detail"] == f"{reason} missing={missing} extra={extra}"
    m = json.loads((out / "metrics.json").read_text())
    assert m["arm_refused"] == rows[0]["detail"] and m["log_rows"] == 0
    assert m["n_thrusters"] == 4 and m["vehicle"] == "kaxan"


def test_no_board_on_the_bus_is_a_clear_error(tmp_path: Path) -> None:
    bus = can.Bus(interface="virtual", channel=f"hil-none-{uuid.uuid4().hex[:8]}")
    sc = load_scenario("paper_helix", ["sil.duration_s=1"])
    cfg = RunConfig(scenario=sc, out_dir=tmp_path / "none", lockstep=True, tick_timeout_s=0.05,
                    param_ids={k: (3, i) for i, k in enumerate(sc.firmware)}, quiet=True)
    try:
        with pytest.raises(Exception, match="no ThrusterCmd in reply to HilTick"):
            HilRun(cfg, bus).run()
    finally:
        bus.shutdown()
    m = json.loads((tmp_path / "none" / "metrics.json").read_text())
    assert "no ThrusterCmd" in m["error"] and m["log_rows"] == 0


def test_cli_rejects_bad_arguments(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from rovhil.hil.cli import main

    assert main(["run", "--interface", "virtual", "--out", str(tmp_path / "x"),
                 "--inject", "explode=1"]) == 2
    assert "unknown kind" in capsys.readouterr().err
    assert main(["run", "--interface", "virtual", "--out", str(tmp_path / "x"),
                 "--inject", "motor_fail=2@5"]) == 2
    assert "needs --emulate motors" in capsys.readouterr().err
    assert main(["run", "--interface", "virtual", "--out", str(tmp_path / "x"),
                 "--scenario", "nope"]) == 2
