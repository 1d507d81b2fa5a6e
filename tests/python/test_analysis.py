"""rovhil.runlog and rovhil.analysis on synthetic logs whose metrics have analytic values.

Every log goes through log.csv on disk (write_run -> load_run), as a rov_sil or HIL log would.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from synth_runs import helix_columns, make_columns, time_base

from rovhil.analysis import (
    ALL_KEYS,
    check_metrics,
    compute_metrics,
    count_reversals,
    main,
    wrap_pi,
)
from rovhil.runlog import COLUMNS, RunLogError, load_run, write_run


def roundtrip(tmp_path: Path, cols: dict, metrics: dict | None = None, name: str = "run") -> dict:
    run = load_run(write_run(tmp_path / name, cols, metrics))
    return compute_metrics(run)


# ---------------------------------------------------------------- runlog


def test_roundtrip_keeps_every_column_exactly(tmp_path: Path) -> None:
    t = time_base(2.0)
    cols = helix_columns(t, 1.0)
    cols["ins_health"] = np.full_like(t, 5.0)
    run = load_run(write_run(tmp_path / "r", cols, {"controller": "sta", "seed": 3}))
    assert set(COLUMNS) <= set(run.columns)
    for c in COLUMNS:
        np.testing.assert_array_equal(run[c], cols[c], err_msg=c)
    assert run.controller == "sta" and run.label == "sta" and run.n == t.size
    assert run.metrics == {"controller": "sta", "seed": 3}


def test_missing_column_raises_clear_error(tmp_path: Path) -> None:
    cols = make_columns(time_base(1.0))
    del cols["speed_3"]
    d = write_run(tmp_path / "r", cols)
    with pytest.raises(RunLogError, match=r"missing column\(s\): speed_3"):
        load_run(d)


def test_missing_files_raise_clear_errors(tmp_path: Path) -> None:
    with pytest.raises(RunLogError, match="run directory not found"):
        load_run(tmp_path / "nope")
    (tmp_path / "empty").mkdir()
    with pytest.raises(RunLogError, match="no log.csv"):
        load_run(tmp_path / "empty")
    with pytest.raises(RunLogError, match="neither log.csv nor metrics.json"):
        load_run(tmp_path / "empty", need_log=False)


def test_malformed_logs_raise(tmp_path: Path) -> None:
    d = tmp_path / "r"
    d.mkdir()
    header = ",".join(COLUMNS)
    zeros = ",".join(["0"] * (len(COLUMNS) - 1))
    (d / "log.csv").write_text(f"{header}\n0,{zeros}\n0.1,{zeros}\n0.1,{zeros}\n")
    with pytest.raises(RunLogError, match="not strictly increasing at line 4"):
        load_run(d)
    (d / "log.csv").write_text(f"{header}\n0,{zeros}\n0.1,{zeros},7\n")
    with pytest.raises(RunLogError, match="line 3 has"):
        load_run(d)
    (d / "log.csv").write_text(f"{header}\n0,{zeros}\n0.1,{zeros[:-1]}x\n")
    with pytest.raises(RunLogError, match="non-numeric"):
        load_run(d)
    (d / "log.csv").write_text("")
    with pytest.raises(RunLogError, match="empty file"):
        load_run(d)
    (d / "log.csv").write_text(f"{header}\n0,{zeros}\n0.1,{zeros}\n")
    (d / "metrics.json").write_text("{not json")
    with pytest.raises(RunLogError, match="not valid JSON"):
        load_run(d)


def test_metrics_json_with_c_style_nan_loads(tmp_path: Path) -> None:
    d = write_run(tmp_path / "r", make_columns(time_base(1.0)))
    (d / "metrics.json").write_text(
        '{\n  "rmse_pos": nan,\n  "max_err_pos": -nan,\n  "tv_volts": inf,\n'
        '  "scenario": "nan",\n  "seed": 1\n}\n'
    )
    m = load_run(d).metrics
    assert m is not None and math.isnan(m["rmse_pos"]) and math.isnan(m["max_err_pos"])
    assert m["tv_volts"] == math.inf and m["scenario"] == "nan" and m["seed"] == 1


def test_missing_column_in_compute_metrics_is_clear() -> None:
    cols = make_columns(time_base(1.0))
    del cols["volt_2"]
    with pytest.raises(RunLogError, match="no column 'volt_2'"):
        compute_metrics(cols)


# ---------------------------------------------------------------- tracking metrics


def test_constant_error_gives_iae_equal_to_error(tmp_path: Path) -> None:
    t = time_base(40.0)
    m = roundtrip(
        tmp_path,
        make_columns(t, x=1.5, x_d=1.0, y=-0.25, z_d=0.1, psi=0.2, psi_d=0.3),
    )
    assert m["iae_x"] == pytest.approx(0.5, rel=1e-12)
    assert m["iae_y"] == pytest.approx(0.25, rel=1e-12)
    assert m["iae_z"] == pytest.approx(0.1, rel=1e-12)
    assert m["iae_psi"] == pytest.approx(0.1, rel=1e-9)
    assert m["mse_x"] == pytest.approx(0.25, rel=1e-12)
    assert m["mse_psi"] == pytest.approx(0.01, rel=1e-9)
    expected_norm = math.sqrt(0.25 + 0.0625 + 0.01)
    assert m["rmse_pos"] == pytest.approx(expected_norm, rel=1e-12)
    assert m["max_err_pos"] == pytest.approx(expected_norm, rel=1e-12)


def test_sine_error_iae_and_mse(tmp_path: Path) -> None:
    # e = A sin(2 pi t / 2) over 50 whole periods: IAE = 2A/pi, MSE = A^2/2.
    t = time_base(100.0)
    a = 0.3
    m = roundtrip(tmp_path, make_columns(t, y=a * np.sin(math.pi * t)))
    assert m["iae_y"] == pytest.approx(2 * a / math.pi, rel=1e-4)
    assert m["mse_y"] == pytest.approx(a * a / 2, rel=1e-3)
    assert m["iae_x"] == 0.0 and m["mse_x"] == 0.0


def test_rmse_pos_uses_only_t_from_20s_and_max_uses_whole_run(tmp_path: Path) -> None:
    t = time_base(40.0)
    early = t < 20.0
    cols = make_columns(
        t,
        x=np.where(early, 1.0, 0.3),
        y=np.where(early, 1.0, 0.4),
        z=np.where(early, 1.0, 0.0),
    )
    m = roundtrip(tmp_path, cols)
    assert m["rmse_pos"] == pytest.approx(0.5, rel=1e-12)
    assert m["max_err_pos"] == pytest.approx(math.sqrt(3.0), rel=1e-12)


def test_rmse_pos_is_nan_for_a_run_shorter_than_20s(tmp_path: Path) -> None:
    m = roundtrip(tmp_path, make_columns(time_base(5.0), x=1.0))
    assert math.isnan(m["rmse_pos"])


def test_psi_error_is_wrapped(tmp_path: Path) -> None:
    t = time_base(10.0)
    # True heading just below +pi, desired just above -pi: the error is -0.02 rad, not 2 pi - 0.02.
    m = roundtrip(tmp_path, make_columns(t, psi=math.pi - 0.01, psi_d=-math.pi + 0.01))
    assert m["iae_psi"] == pytest.approx(0.02, rel=1e-6)
    assert m["mse_psi"] == pytest.approx(4e-4, rel=1e-6)


def test_wrap_pi_half_open_interval() -> None:
    w = wrap_pi(np.array([math.pi, -math.pi, 3 * math.pi, 0.5, -0.5 - 2 * math.pi, -1e-18]))
    np.testing.assert_allclose(w, [-math.pi, -math.pi, -math.pi, 0.5, -0.5, -1e-18], atol=1e-12)
    assert np.all(w >= -math.pi) and np.all(w < math.pi)


def test_nav_rmse_compares_estimate_with_truth(tmp_path: Path) -> None:
    t = time_base(10.0)
    x = np.sin(t)  # truth moves; the estimate is offset by (0.1, -0.2, 0.2): norm 0.3
    cols = make_columns(t, x=x, x_d=x, x_hat=x + 0.1, y_hat=-0.2, z_hat=0.2)
    m = roundtrip(tmp_path, cols)
    assert m["nav_rmse_pos"] == pytest.approx(0.3, rel=1e-12)
    assert m["iae_x"] == 0.0  # tracking uses the truth, not the estimate


# ---------------------------------------------------------------- actuator metrics


def test_hf_power_frac_of_5hz_sine_is_one_and_of_03hz_is_zero(tmp_path: Path) -> None:
    t = time_base(100.0)
    fast = 3.0 * np.sin(2 * math.pi * 5.0 * t) + 2.0  # the offset is removed before the FFT
    slow = 6.0 * np.sin(2 * math.pi * 0.3 * t)
    m_fast = roundtrip(tmp_path, make_columns(t, volt_1=fast, volt_2=-fast), name="fast")
    m_slow = roundtrip(tmp_path, make_columns(t, volt_1=slow, volt_3=slow), name="slow")
    assert m_fast["hf_power_frac"] == pytest.approx(1.0, abs=5e-3)
    assert m_slow["hf_power_frac"] == pytest.approx(0.0, abs=5e-3)
    # Equal power at 0.3 Hz on one thruster and 5 Hz on another: half the sum is above 2 Hz.
    amp = 3.0
    half = make_columns(
        t,
        volt_1=amp * np.sin(2 * math.pi * 0.3 * t),
        volt_2=amp * np.sin(2 * math.pi * 5.0 * t),
    )
    assert compute_metrics(half)["hf_power_frac"] == pytest.approx(0.5, abs=5e-3)


def test_hf_power_frac_cutoff_is_2hz() -> None:
    t = time_base(60.0)
    below = make_columns(t, volt_2=np.sin(2 * math.pi * 1.6 * t))
    above = make_columns(t, volt_2=np.sin(2 * math.pi * 2.4 * t))
    assert compute_metrics(below)["hf_power_frac"] == pytest.approx(0.0, abs=1e-2)
    assert compute_metrics(above)["hf_power_frac"] == pytest.approx(1.0, abs=1e-2)


def test_hf_power_frac_of_constant_voltages_is_zero() -> None:
    assert compute_metrics(make_columns(time_base(5.0), volt_4=3.0))["hf_power_frac"] == 0.0


def test_tv_volts_of_ramp_and_steps(tmp_path: Path) -> None:
    t = time_base(20.0)
    # volt_1 ramps at 0.5 V/s (TV = 0.5 T); volt_2 jumps +8.7 V and back at fixed times (17.4 V).
    cols = make_columns(
        t, volt_1=0.5 * t - 5.0, volt_2=np.where((t >= 5.0) & (t < 12.0), 4.7, -4.0)
    )
    m = roundtrip(tmp_path, cols)
    assert m["tv_volts"] == pytest.approx(0.5 + 17.4 / 20.0, rel=1e-9)


def test_reversals_of_square_wave_speed(tmp_path: Path) -> None:
    t = time_base(40.0)
    # Square waves with half-periods 2 s, 5 s and 10 s, starting positive, sampled on [0, 40] s
    # inclusive: they flip at 2, 4, ..., 40 s (20), 5, ..., 40 s (8) and 10, ..., 40 s (4);
    # speed_4 never moves. Per 10 s per thruster: (20 + 8 + 4 + 0) / 40 * 10 / 4 = 2.
    sq = {h: np.where(np.floor(t / h + 1e-9) % 2 == 0, 2.0, -2.0) for h in (2.0, 5.0, 10.0)}
    for h, n in ((2.0, 20), (5.0, 8), (10.0, 4)):
        assert count_reversals(sq[h]) == n
    cols = make_columns(t, speed_1=sq[2.0], speed_2=sq[5.0], speed_3=sq[10.0])
    m = roundtrip(tmp_path, cols)
    assert m["reversals_per_10s"] == pytest.approx(2.0, rel=1e-12)


def test_reversals_ignore_stopped_samples() -> None:
    assert count_reversals(np.array([1.0, 0.0, 0.0, -1.0])) == 1  # through a stop: one
    assert count_reversals(np.array([1.0, 0.0, 1.0])) == 0  # stop and same direction: none
    assert count_reversals(np.array([1.0, -5e-4, 1.0, 9e-4, -1.0])) == 1  # |s| < 1e-3 ignored
    assert count_reversals(np.array([1e-3, -1e-3])) == 1  # the threshold itself counts
    assert count_reversals(np.zeros(10)) == 0


def test_saturation_fraction(tmp_path: Path) -> None:
    t = time_base(10.0)  # 2001 samples
    n = t.size
    v1 = np.zeros(n)
    v1[:500] = 10.0
    v2 = np.zeros(n)
    v2[:100] = -9.999  # the threshold counts
    v3 = np.full(n, 9.998)  # just below: not saturated
    m = roundtrip(tmp_path, make_columns(t, volt_1=v1, volt_2=v2, volt_3=v3))
    assert m["saturation_frac"] == pytest.approx(600 / (4 * n), rel=1e-12)


def test_nan_outputs_counted_and_propagated(tmp_path: Path) -> None:
    t = time_base(2.0)
    v = np.zeros(t.size)
    v[10] = np.nan
    v[20] = np.inf
    m = roundtrip(tmp_path, make_columns(t, volt_3=v, volt_1=1.0))
    assert m["nan_outputs"] == 2
    assert math.isnan(m["tv_volts"]) and math.isnan(m["hf_power_frac"])
    assert roundtrip(tmp_path, make_columns(t), name="clean")["nan_outputs"] == 0


# ---------------------------------------------------------------- keys, meta, check


def test_every_metrics_json_key_is_produced_with_meta(tmp_path: Path) -> None:
    t = np.arange(4001) / 200.0  # 0 .. 20 s of 200 Hz cycles
    meta = {"controller": "hsmc", "scenario": "paper_helix", "seed": 7, "wall_s": 0.01,
            "rt_factor": 2000.0}
    m = roundtrip(tmp_path, helix_columns(t, 1.0), meta)
    assert set(m) == set(ALL_KEYS)
    assert m["sim_s"] == pytest.approx(20.0, rel=1e-12)
    assert (m["controller"], m["scenario"], m["seed"]) == ("hsmc", "paper_helix", 7)
    assert m["rt_factor"] == 2000.0
    bare = compute_metrics(helix_columns(t, 1.0))
    assert bare["controller"] is None and bare["wall_s"] is None


def test_check_metrics_and_cli(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    t = time_base(30.0, 50.0)
    cols = helix_columns(t, 1.0)
    good = compute_metrics(cols)
    assert check_metrics(good, good) == []
    bad = dict(good, iae_x=good["iae_x"] * 1.01)
    del bad["nan_outputs"]
    problems = check_metrics(good, bad)
    assert any(p.startswith("iae_x:") for p in problems)
    assert any(p.startswith("nan_outputs: missing") for p in problems)

    write_run(tmp_path / "ok", cols, good)
    write_run(tmp_path / "off", cols, bad)
    assert main(["--check", str(tmp_path / "ok")]) == 0
    assert main(["--check", str(tmp_path / "off")]) == 1
    assert "iae_x" in capsys.readouterr().out
    assert main([str(tmp_path / "ok")]) == 0
    printed = json.loads(capsys.readouterr().out)
    assert printed["iae_x"] == pytest.approx(good["iae_x"])
