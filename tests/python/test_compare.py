"""rov-compare: Lambda per Eq. 46 for known IAEs, the Markdown rows, missing controllers."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest
from synth_runs import helix_columns, time_base

from rovhil.analysis import NUMERIC_KEYS, compute_metrics
from rovhil.compare import main
from rovhil.runlog import write_run

IAE = {  # per controller, per axis
    "hsmc": {"x": 0.010, "y": 0.020, "z": 0.005, "psi": 0.010},
    "sta": {"x": 0.030, "y": 0.010, "z": 0.005, "psi": 0.020},
    "pid": {"x": 0.020, "y": 0.040, "z": 0.010, "psi": 0.005},
}


def metrics_for(ctrl: str) -> dict:
    m: dict = {k: 0.0 for k in NUMERIC_KEYS}
    for a, v in IAE[ctrl].items():
        m[f"iae_{a}"] = v
        m[f"mse_{a}"] = v * v
    m.update(
        rmse_pos=0.044, max_err_pos=0.31, nav_rmse_pos=0.12, tv_volts=3.25, hf_power_frac=0.015,
        reversals_per_10s=2.5, saturation_frac=0.001, nan_outputs=0, sim_s=100.0, wall_s=0.08,
        rt_factor=1250.0, controller=ctrl, scenario="paper_helix", seed=1,
    )
    return m


def write_metrics_only(root: Path, ctrls: list[str]) -> list[str]:
    dirs = []
    for c in ctrls:
        d = root / c
        d.mkdir(parents=True)
        (d / "metrics.json").write_text(json.dumps(metrics_for(c)))
        dirs.append(str(d))
    return dirs


def eq46(a: float, b: float) -> float:
    return (a - b) / ((a + b) / 2.0) * 100.0


def table_row(text: str, label: str) -> list[str]:
    for line in text.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if cells and cells[0] == label:
            return cells[1:]
    raise AssertionError(f"no row {label!r} in:\n{text}")


def test_lambda_matches_eq46(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    dirs = write_metrics_only(tmp_path / "sil", ["pid", "hsmc", "sta"])
    out = tmp_path / "table.md"
    assert main([*dirs, "--out", str(out)]) == 0
    text = out.read_text()
    assert capsys.readouterr().out == text  # printed and written alike
    for a in ("x", "y", "z", "psi"):
        sta, pid = table_row(text, a)
        assert sta == f"{eq46(IAE['hsmc'][a], IAE['sta'][a]):+.1f} %"
        assert pid == f"{eq46(IAE['hsmc'][a], IAE['pid'][a]):+.1f} %"
    # Spot values: x: (0.01 - 0.03) / 0.02 = -100 %; y vs STA: (0.02 - 0.01) / 0.015 = +66.7 %.
    assert table_row(text, "x")[0] == "-100.0 %"
    assert table_row(text, "y")[0] == "+66.7 %"
    assert table_row(text, "z")[0] == "+0.0 %"
    assert "Positive: B (the second controller) has the lower IAE" in text


def test_markdown_has_expected_rows_and_column_order(tmp_path: Path) -> None:
    dirs = write_metrics_only(tmp_path / "sil", ["pid", "sta", "hsmc"])
    assert main([*dirs, "--quiet"]) == 0
    text = (tmp_path / "sil" / "compare.md").read_text()  # default: common parent
    assert re.search(r"^\| metric \| hsmc \| sta \| pid \|$", text, re.M)
    assert table_row(text, "IAE x (m)") == ["0.01", "0.03", "0.02"]
    assert table_row(text, "MSE y (m^2)") == ["0.0004", "0.0001", "0.0016"]
    assert table_row(text, "IAE psi (rad)") == ["0.01", "0.02", "0.005"]
    for label, cell in (
        ("3-D position RMSE, t >= 20 s (m)", "0.044"),
        ("max 3-D position error (m)", "0.31"),
        ("navigation RMSE, estimate - truth (m)", "0.12"),
        ("voltage total variation (V/s)", "3.25"),
        ("voltage power fraction above 2 Hz", "0.015"),
        ("motor reversals per thruster per 10 s", "2.5"),
        ("saturated fraction (abs(V) >= 9.999 V)", "0.001"),
        ("non-finite voltage commands", "0"),
        ("seed", "1"),
    ):
        assert table_row(text, label) == [cell] * 3, label
    assert "- x: lowest IAE: hsmc (0.01 m)" in text
    assert "- y: lowest IAE: sta (0.01 m)" in text
    assert "- z: lowest IAE: hsmc and sta (0.005 m)" in text
    assert "- psi: lowest IAE: pid (0.005 rad)" in text
    assert "paper_helix" in text.splitlines()[0]


def test_missing_controllers_give_na(tmp_path: Path) -> None:
    dirs = write_metrics_only(tmp_path / "sil", ["hsmc", "pid"])
    out = tmp_path / "t.md"
    assert main([*dirs, "--out", str(out), "--quiet"]) == 0
    text = out.read_text()
    for a in ("x", "y", "z", "psi"):
        sta, pid = table_row(text, a)
        assert sta == "n/a"
        assert pid == f"{eq46(IAE['hsmc'][a], IAE['pid'][a]):+.1f} %"
    assert "Not in this comparison: sta." in text
    # Only STA: both Lambdas n/a, no crash.
    only = write_metrics_only(tmp_path / "only", ["sta"])
    assert main([*only, "--out", str(out), "--quiet"]) == 0
    assert table_row(out.read_text(), "x") == ["n/a", "n/a"]


def test_log_only_runs_are_computed_from_log_csv(tmp_path: Path) -> None:
    t = time_base(30.0, 50.0)
    cols = {c: helix_columns(t, g) for c, g in (("hsmc", 0.5), ("hil_run", 1.0))}
    a = write_run(tmp_path / "hsmc", cols["hsmc"], {"controller": "hsmc"})  # meta only
    b = write_run(tmp_path / "hil_run", cols["hil_run"])  # no metrics.json at all
    out = tmp_path / "t.md"
    assert main([str(a), str(b), "--out", str(out), "--quiet"]) == 0
    text = out.read_text()
    expect = [compute_metrics(cols[c])["iae_x"] for c in ("hsmc", "hil_run")]
    assert table_row(text, "IAE x (m)") == [f"{v:.4g}" for v in expect]
    assert re.search(r"^\| metric \| hsmc \| hil_run \|$", text, re.M)


def test_bad_dir_is_a_clear_error(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    (tmp_path / "empty").mkdir()
    assert main([str(tmp_path / "empty"), "--out", str(tmp_path / "t.md")]) == 2
    assert "neither log.csv nor metrics.json" in capsys.readouterr().err
