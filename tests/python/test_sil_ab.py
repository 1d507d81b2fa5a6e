"""tools/sil_ab.py: the A/B comparison of two rov_sil binaries over seeds."""

from __future__ import annotations

import importlib.util
import pathlib

import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]
_spec = importlib.util.spec_from_file_location("sil_ab", REPO / "tools" / "sil_ab.py")
sil_ab = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(sil_ab)


def test_parse_seeds_ranges_and_lists():
    assert sil_ab.parse_seeds("1-3") == [1, 2, 3]
    assert sil_ab.parse_seeds("2,5-6") == [2, 5, 6]
    with pytest.raises(ValueError):
        sil_ab.parse_seeds("x")


def test_compare_reports_seed1_extremes_and_the_mean_change():
    # iae_x: A 1, 2 ; B 1.1, 1.8 -> changes +10 %, -10 %; means 1.5 -> 1.45: -3.33 %.
    m = {("a", "sta", 1): {"iae_x": 1.0}, ("a", "sta", 2): {"iae_x": 2.0},
         ("b", "sta", 1): {"iae_x": 1.1}, ("b", "sta", 2): {"iae_x": 1.8}}
    rows = sil_ab.compare(m, [1, 2], ["sta"])
    assert len(rows) == 1  # keys missing from the runs are left out, not invented
    c, k, first, lo, hi, mean = rows[0]
    assert (c, k) == ("sta", "iae_x")
    assert first == pytest.approx(0.1)
    assert lo == pytest.approx(-0.1) and hi == pytest.approx(0.1)
    assert mean == pytest.approx(1.45 / 1.5 - 1)


def test_same_binary_twice_changes_nothing(rov_sil, tmp_path, capsys):
    # The simulation is deterministic: the same binary against itself is 0 in every cell.
    rc = sil_ab.main([str(rov_sil), str(rov_sil), "--seeds", "1", "--controllers", "pid",
                      "--scenario", "square", "--work", str(tmp_path)])
    assert rc == 0
    out = capsys.readouterr().out
    rows = [line for line in out.splitlines() if line.startswith("| pid |")]
    assert len(rows) == len(sil_ab.KEYS)
    for line in rows:
        cells = [c.strip() for c in line.strip("|").split("|")][2:]
        assert cells == ["+0.00%"] * 4, line


def test_bad_arguments_exit_2(rov_sil, capsys):
    with pytest.raises(SystemExit) as e:
        sil_ab.main([str(rov_sil), "/nonexistent/rov_sil"])
    assert e.value.code == 2
    assert "not an executable" in capsys.readouterr().err
