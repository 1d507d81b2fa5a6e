"""Synthetic run directories for the analysis, plot and compare tests.

`make_columns` builds every log.csv column (rovhil.runlog.COLUMNS) for a time base, all zero
unless overridden; `write_synthetic_run` writes one to a directory.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from rovhil.runlog import COLUMNS, write_run

RATE_HZ = 200.0


def time_base(duration_s: float, rate_hz: float = RATE_HZ) -> np.ndarray:
    """t = 0, 1/rate, ..., duration (inclusive), so T = duration exactly."""
    n = int(round(duration_s * rate_hz)) + 1
    return np.arange(n) / rate_hz


def make_columns(t: np.ndarray, **overrides: Any) -> dict[str, np.ndarray]:
    """All columns zero, `t` as given; keyword arguments replace columns (scalars broadcast)."""
    cols = {c: np.zeros_like(t) for c in COLUMNS}
    cols["t"] = np.asarray(t, dtype=float)
    for name, value in overrides.items():
        if name not in cols:
            raise KeyError(f"unknown column {name}")
        cols[name] = np.broadcast_to(np.asarray(value, dtype=float), t.shape).copy()
    return cols


def helix_columns(t: np.ndarray, gain: float, phase: float = 0.0) -> dict[str, np.ndarray]:
    """A plausible run: a helix reference, a lagging vehicle (error ~ gain), currents stepping at
    20 s and 50 s, voltages and speeds with a 0.3 Hz component and reversals."""
    w = 2.0 * math.pi / 40.0
    x_d, y_d, z_d = 2.0 * np.cos(w * t), 2.0 * np.sin(w * t), 0.05 * t
    psi_d = wrap(w * t + math.pi / 2)
    cur_n = np.where((t >= 20) & (t < 50), 0.5, 0.0)
    cur_e = np.where(t >= 50, 0.25, 0.0)
    bump = gain * sum(np.exp(-np.clip(t - s, 0, None)) * (t >= s) for s in (20.0, 50.0))
    x = x_d + gain * 0.1 * np.sin(0.7 * t + phase) + bump
    y = y_d + gain * 0.1 * np.cos(0.5 * t + phase)
    z = z_d + gain * 0.05 * np.sin(0.3 * t)
    psi = wrap(psi_d + gain * 0.02 * np.sin(t))
    v = 6.0 * np.sin(2 * math.pi * 0.3 * t + phase) + gain * 0.5 * np.sin(2 * math.pi * 5 * t)
    speed = 0.964 * np.sign(v) * np.clip(np.abs(v) - 4.35, 0, None)
    rng = np.random.default_rng(int(gain * 1000))

    def noise() -> np.ndarray:
        return rng.standard_normal(t.shape)

    return make_columns(
        t,
        x=x, y=y, z=z, psi=psi, x_d=x_d, y_d=y_d, z_d=z_d, psi_d=psi_d,
        x_hat=x + 0.02 * noise(), y_hat=y + 0.02 * noise(),
        z_hat=z + 0.005 * noise(), psi_hat=wrap(psi + 0.01 * noise()),
        volt_1=v, volt_2=-v, volt_3=0.5 * v, volt_4=np.clip(2 * v, -10, 10),
        speed_1=speed, speed_2=-speed, speed_3=0.5 * speed, speed_4=speed,
        thrust_1=3.831 * np.abs(speed) * speed, thrust_2=-3.831 * np.abs(speed) * speed,
        s_x=x - x_d, s_y=y - y_d, s_z=z - z_d, s_psi=psi - psi_d,
        sr_x=1.1 * (x - x_d), sr_y=1.1 * (y - y_d), sr_z=1.1 * (z - z_d),
        sr_psi=1.1 * (psi - psi_d),
        cur_n=cur_n, cur_e=cur_e,
    )


def wrap(a: np.ndarray) -> np.ndarray:
    return np.mod(a + math.pi, 2 * math.pi) - math.pi


def write_synthetic_run(
    run_dir: Path, cols: dict[str, np.ndarray], metrics: dict[str, Any] | None = None
) -> Path:
    return write_run(run_dir, cols, metrics)


def write_three_runs(root: Path, duration_s: float = 60.0, rate_hz: float = 50.0) -> list[Path]:
    """hsmc, sta, pid runs under root/<controller>, with metrics.json naming the controller."""
    t = time_base(duration_s, rate_hz)
    dirs = []
    for ctrl, gain in (("hsmc", 0.5), ("sta", 1.0), ("pid", 1.5)):
        d = write_run(root / ctrl, helix_columns(t, gain),
                      {"controller": ctrl, "scenario": "synthetic_helix", "seed": 1})
        dirs.append(d)
    return dirs
