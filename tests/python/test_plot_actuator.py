"""Figs. 16-19 follow the run's vehicle: on an ESC vehicle (bluerov2_heavy) the command axis is
the normalised ESC command with the ESC's dead band and the state is the lagged thrust in N;
on Kaxan, volts, its motor dead zone and V_tach as before."""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pytest
from synth_runs import helix_columns, time_base

from rovhil import plot
from rovhil.runlog import load_run, write_run


def test_actuator_axes_are_the_plants_per_vehicle() -> None:
    heavy, kaxan = plot.actuator_axes("bluerov2_heavy"), plot.actuator_axes(None)
    assert heavy.esc and not kaxan.esc
    assert heavy.vmax == 1.0 and kaxan.vmax == 10.0
    # the T200 curve's first point (firmware/vehicles/bluerov2_heavy.ini), Kaxan's dead zone
    assert heavy.band == pytest.approx((-0.07, 0.07)) and kaxan.band == (-4.0, 4.7)
    assert plot.thruster_limits("bluerov2_heavy") == (heavy.band, heavy.vmax)
    assert "ESC" in heavy.command and "V" not in heavy.command.replace("ESC", "")
    assert kaxan.command == "armature voltage (V)" and heavy.state_unit == "N"
    assert kaxan.state_unit == "V_tach"


def _run(tmp_path: Path, vehicle: str | None) -> plot.Run:
    t = time_base(30.0, 50.0)
    cols = helix_columns(t, 0.5)
    cols["volt_1"] = np.clip(cols["volt_1"] / 10.0, -1.0, 1.0)  # an ESC command is in [-1, 1]
    meta = {"controller": "hsmc", "scenario": "synthetic_helix", "seed": 1}
    if vehicle:
        meta["vehicle"] = vehicle
    log = load_run(write_run(tmp_path / (vehicle or "kaxan"), cols, meta))
    return plot.label_runs([log])[0]


@pytest.mark.parametrize("vehicle", ["bluerov2_heavy", None])
def test_the_actuator_figures_label_what_the_columns_are(tmp_path: Path,
                                                         vehicle: str | None) -> None:
    run = _run(tmp_path, vehicle)
    act = plot.actuator_axes(vehicle)
    figs = {"v": plot.fig_voltage([run]), "s": plot.fig_speed([run]),
            "f": plot.fig_spectrum([run], 1)}
    try:
        ax = figs["v"].axes[0]
        assert ax.get_ylim() == pytest.approx((-1.1 * act.vmax, 1.1 * act.vmax))
        assert ax.get_ylabel() == f"T1 {act.command}"
        band = [p for p in ax.patches if p.get_label() == act.band_label]
        assert len(band) == 1  # one band, the vehicle's; never Kaxan's on the Heavy
        r = band[0]  # axhspan: a rectangle, y in data coordinates
        assert (r.get_y(), r.get_y() + r.get_height()) == pytest.approx(act.band)
        assert figs["s"].axes[0].get_ylabel().endswith(f"({act.state_unit})")
        assert figs["f"].axes[0].get_ylabel().endswith(f"amplitude ({act.state_unit})")
        title = figs["v"].get_suptitle()
        assert ("ESC commands" in title) == (vehicle is not None)
        assert ("V_tach" in figs["s"].axes[0].get_ylabel()) == (vehicle is None)
    finally:
        for f in figs.values():
            plt.close(f)
