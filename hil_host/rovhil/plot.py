"""Figures like the paper's Figs. 9-19 from one or more run directories (``rov-plot``).

Each run directory (``rov_sil --out DIR`` or a HIL log) is one curve in every figure, labelled by
the controller in its metrics.json (else by the directory name). Matplotlib runs headless (Agg).

Figures (file names in :data:`FIGURES`):

* ``fig09_position``   x, y, z of the vehicle (truth) vs. the reference, all runs overlaid
* ``fig10_error``      tracking errors e = true - desired in x, y, z
* ``fig11_heading``    heading psi vs. psi_d (unwrapped, deg) and the wrapped heading error
* ``fig12_path3d``     3-D path in NED (z down), reference and every run
* ``fig13_disturbance`` errors in zoom windows around the current steps (default 20 s and 50 s)
* ``fig14_direction``  the sudden change of direction (:mod:`rovhil.direction`); drawn by
  default only when the reference turns back (the ``direction_change`` scenario)
* ``fig15_sliding``    sliding surfaces s_x, s_y, s_z, s_psi (solid) and s_r (dotted)
* ``fig16_voltage``    armature voltages of T1 and T2 with the dead zone and the +/-10 V limit
* ``fig17_speed``      motor speeds of T1 and T2 (V_tach)
* ``fig18_spectrum_m1``, ``fig19_spectrum_m2``  amplitude spectrum of motor 1 / 2 speed, 10-20 s

Figs. 16-19 follow the run's vehicle (metrics.json ``vehicle``, :func:`actuator_axes`): on a
vehicle with ESCs (``thruster.kind`` esc, e.g. bluerov2_heavy) ``volt_i`` is the normalised ESC
command in [-1, 1] with the ESC's own dead band, and ``speed_i`` the plant's actuator state,
the lagged thrust in N (docs/plant.md), so the axes say that instead of volts and V_tach.
* ``nav_error``        navigation error, estimate - truth, in x, y, z (m) and psi (deg)
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402  (after the backend is chosen)
import numpy as np  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from rovhil import direction, protocol  # noqa: E402
from rovhil.analysis import nav_error, tracking_error  # noqa: E402
from rovhil.runlog import RunLog, RunLogError, common_parent, load_run  # noqa: E402

#: Figure stem -> what it shows (also the --help text).
FIGURES: dict[str, str] = {
    "fig09_position": "x, y, z vs. desired (Fig. 9)",
    "fig10_error": "tracking errors x, y, z (Fig. 10)",
    "fig11_heading": "heading vs. desired and heading error (Fig. 11)",
    "fig12_path3d": "3-D path vs. reference (Fig. 12)",
    "fig13_disturbance": "errors around the current steps, zoomed (Fig. 13)",
    "fig14_direction": "sudden change of direction, detail of the turn (Fig. 14; runs that turn)",
    "fig15_sliding": "sliding surfaces s and s_r (Fig. 15)",
    "fig16_voltage": "armature voltages of T1, T2 (Fig. 16)",
    "fig17_speed": "motor speeds of T1, T2 (Fig. 17)",
    "fig18_spectrum_m1": "speed spectrum of motor 1 over 10-20 s (Fig. 18)",
    "fig19_spectrum_m2": "speed spectrum of motor 2 over 10-20 s (Fig. 19)",
    "nav_error": "navigation error, estimate - truth",
}

#: Fixed colours so a controller looks the same in every figure.
#: (the controllers from the DBC, in code order; a new one gets a colour of OTHER_COLOURS)
CONTROLLER_COLOURS: dict[str, str] = dict(zip(protocol.controller_names(),
                                             ("tab:blue", "tab:orange", "tab:green")))
OTHER_COLOURS = ("tab:red", "tab:purple", "tab:brown", "tab:pink", "tab:olive", "tab:cyan")
REF_STYLE = {"color": "black", "linestyle": "--", "linewidth": 1.0, "label": "desired", "zorder": 5}

DEFAULT_STEPS_S = (20.0, 50.0)
ZOOM_BEFORE_S = 2.0
ZOOM_AFTER_S = 10.0
SPECTRUM_WINDOW_S = (10.0, 20.0)
SPECTRUM_FMAX_HZ = 10.0


@dataclass(frozen=True)
class ActuatorAxes:
    """What the actuator columns of a run mean on its vehicle, for the axes of Figs. 16-19."""

    esc: bool  # thruster.kind esc: normalised command, state = lagged thrust
    band: tuple[float, float]  # (lower, upper) edge of the dead zone / ESC dead band
    vmax: float  # command saturation
    command: str  # what volt_i is
    band_label: str
    limit_label: str
    state_name: str  # what speed_i is: the motor speed, or the ESC thruster's lagged thrust
    state_unit: str


#: The labels of ActuatorAxes by actuator kind (esc or not).
_ACTUATOR_LABELS = {
    True: {"command": "ESC command (normalised)", "band_label": "ESC dead band",
           "limit_label": "command limit", "state_name": "thrust state", "state_unit": "N"},
    False: {"command": "armature voltage (V)", "band_label": "dead zone",
            "limit_label": "DAC limit", "state_name": "speed", "state_unit": "V_tach"},
}


def actuator_axes(vehicle: str | None = None) -> ActuatorAxes:
    """The plant's thruster parameters of ``vehicle`` (None or a vehicle that is no committed
    file: the default vehicle), so the figures draw what the plant does rather than a copy of
    its numbers. A DC motor's dead zone in V (both widths non-negative, docs/architecture.md);
    an ESC's dead band on the normalised command, its curve's first point (docs/plant.md)."""
    from rovhil import vehicles
    from rovhil.plant import Plant

    if vehicle not in vehicles.names():
        vehicle = vehicles.DEFAULT
    with Plant(vehicle) as p:
        if p.get("thruster.kind") > 0.5:
            edge = p.get("thruster.esc.cmd.1")
            return ActuatorAxes(True, (-edge, edge), p.get("thruster.vmax"),
                                **_ACTUATOR_LABELS[True])
        dead_zone = (-p.get("thruster.deadzone_neg_v"), p.get("thruster.deadzone_pos_v"))
        return ActuatorAxes(False, dead_zone, p.get("thruster.vmax"), **_ACTUATOR_LABELS[False])


def thruster_limits(vehicle: str | None = None) -> tuple[tuple[float, float], float]:
    """((lower, upper) edge of the dead zone, saturation) of the actuator command of
    ``vehicle`` (:func:`actuator_axes`)."""
    a = actuator_axes(vehicle)
    return a.band, a.vmax


class Run:
    """A loaded run with its legend label and colour."""

    def __init__(self, log: RunLog, label: str, colour: str) -> None:
        self.log = log
        self.label = label
        self.colour = colour

    @property
    def t(self) -> np.ndarray:
        return self.log.t

    def style(self, **kw: object) -> dict[str, object]:
        return {"color": self.colour, "label": self.label, "linewidth": 1.1, **kw}


def label_runs(logs: Sequence[RunLog]) -> list[Run]:
    """Legend labels (the controller, else the directory name; made unique) and colours."""
    base = [log.label for log in logs]
    others = iter(OTHER_COLOURS * (1 + len(logs)))
    runs = []
    for log, name in zip(logs, base):
        if base.count(name) == 1:
            label, colour = name, CONTROLLER_COLOURS.get(name) or next(others)
        else:
            suffix = log.path.name if log.path.name != name else f"{log.path.parent.name}/{name}"
            label, colour = f"{name} ({suffix})", next(others)
        runs.append(Run(log, label, colour))
    return runs


def where(runs: Sequence[Run]) -> str:
    """The 'where' of a title: scenario(s) and source directories."""
    scenarios = sorted({r.log.scenario for r in runs if r.log.scenario})
    scen = ", ".join(scenarios) if scenarios else "scenario unknown"
    parents = sorted({str(r.log.path.parent) for r in runs})
    src = parents[0] if len(parents) == 1 else f"{len(parents)} directories"
    return f"{scen} — {src}"


def _finish(fig: Figure, title: str, runs: Sequence[Run]) -> Figure:
    fig.suptitle(f"{title}\n{where(runs)}", fontsize=11)
    for ax in fig.axes:
        if ax.get_legend_handles_labels()[0] and ax is fig.axes[0]:
            ax.legend(loc="best", fontsize=8)
    fig.tight_layout()
    return fig


def _ref_run(runs: Sequence[Run]) -> Run:
    return runs[0]


def fig_position(runs: Sequence[Run]) -> Figure:
    fig, axes = plt.subplots(3, 1, figsize=(9, 8), sharex=True)
    ref = _ref_run(runs)
    for ax, a in zip(axes, ("x", "y", "z")):
        ax.plot(ref.t, ref.log[f"{a}_d"], **REF_STYLE)
        for r in runs:
            ax.plot(r.t, r.log[a], **r.style())
        ax.set_ylabel(f"{a} (m)")
        ax.grid(True, alpha=0.3)
    axes[-1].set_xlabel("time (s)")
    return _finish(fig, "Fig. 9: position x, y, z (NED, truth) vs. desired", runs)


def fig_error(runs: Sequence[Run]) -> Figure:
    fig, axes = plt.subplots(3, 1, figsize=(9, 8), sharex=True)
    for ax, a in zip(axes, ("x", "y", "z")):
        for r in runs:
            ax.plot(r.t, tracking_error(r.log, a), **r.style())
        ax.axhline(0.0, color="black", linewidth=0.6)
        ax.set_ylabel(f"e_{a} (m)")
        ax.grid(True, alpha=0.3)
    axes[-1].set_xlabel("time (s)")
    return _finish(fig, "Fig. 10: tracking error e = true - desired, x, y, z", runs)


def fig_heading(runs: Sequence[Run]) -> Figure:
    fig, axes = plt.subplots(2, 1, figsize=(9, 6.5), sharex=True)
    ref = _ref_run(runs)
    axes[0].plot(ref.t, np.degrees(np.unwrap(ref.log["psi_d"])), **REF_STYLE)
    for r in runs:
        axes[0].plot(r.t, np.degrees(np.unwrap(r.log["psi"])), **r.style())
        axes[1].plot(r.t, np.degrees(tracking_error(r.log, "psi")), **r.style())
    axes[0].set_ylabel("psi, unwrapped (deg)")
    axes[1].set_ylabel("e_psi, wrapped (deg)")
    axes[1].axhline(0.0, color="black", linewidth=0.6)
    axes[1].set_xlabel("time (s)")
    for ax in axes:
        ax.grid(True, alpha=0.3)
    return _finish(fig, "Fig. 11: heading psi (truth) vs. desired, and heading error", runs)


def fig_path3d(runs: Sequence[Run]) -> Figure:
    fig = plt.figure(figsize=(8, 7))
    ax = fig.add_subplot(projection="3d")
    ref = _ref_run(runs)
    ax.plot(ref.log["x_d"], ref.log["y_d"], ref.log["z_d"], **REF_STYLE)
    for r in runs:
        ax.plot(r.log["x"], r.log["y"], r.log["z"], **r.style())
    ax.set_xlabel("x north (m)")
    ax.set_ylabel("y east (m)")
    ax.set_zlabel("z down (m)")
    ax.invert_zaxis()  # NED: depth increases downwards
    ax.legend(loc="upper left", fontsize=8)
    fig.suptitle(f"Fig. 12: 3-D path (NED, z down) vs. reference\n{where(runs)}", fontsize=11)
    return fig


def detect_current_steps(run: Run, min_jump: float = 1e-2, min_gap_s: float = 1.0) -> list[float]:
    """Times where the logged ocean current jumps by more than ``min_jump`` m/s in one sample."""
    cur = np.vstack([run.log[c] for c in ("cur_n", "cur_e", "cur_d")])
    jump = np.max(np.abs(np.diff(cur, axis=1)), axis=0)
    times: list[float] = []
    for k in np.nonzero(jump > min_jump)[0]:
        tk = float(run.t[k + 1])
        if not times or tk - times[-1] >= min_gap_s:
            times.append(tk)
    return times


def fig_disturbance(runs: Sequence[Run], steps: Sequence[float] | None = None) -> Figure:
    """Errors in windows [step - 2 s, step + 10 s] around each current step, plus the current."""
    ref = _ref_run(runs)
    t0, t1 = float(ref.t[0]), float(ref.t[-1])
    if steps is None:
        steps = detect_current_steps(ref) or list(DEFAULT_STEPS_S)
    # A step in the last second (e.g. the current ending at t = 100 s) has nothing to show.
    steps = [s for s in steps if t0 <= s <= t1 - 1.0] or [t0]
    ncol = len(steps)
    fig, axes = plt.subplots(4, ncol, figsize=(4.5 * ncol + 1, 9), squeeze=False, sharex="col")
    for j, step in enumerate(steps):
        lo, hi = step - ZOOM_BEFORE_S, step + ZOOM_AFTER_S
        for i, a in enumerate(("x", "y", "z")):
            ax = axes[i][j]
            for r in runs:
                sel = (r.t >= lo) & (r.t <= hi)
                ax.plot(r.t[sel], tracking_error(r.log, a)[sel], **r.style())
            ax.axvline(step, color="grey", linestyle=":", linewidth=1.0)
            ax.axhline(0.0, color="black", linewidth=0.6)
            ax.set_ylabel(f"e_{a} (m)")
            ax.grid(True, alpha=0.3)
        ax = axes[3][j]
        sel = (ref.t >= lo) & (ref.t <= hi)
        for c, style in (("cur_n", "-"), ("cur_e", "--"), ("cur_d", ":")):
            ax.plot(ref.t[sel], ref.log[c][sel], color="black", linestyle=style, label=c)
        ax.axvline(step, color="grey", linestyle=":", linewidth=1.0)
        ax.set_ylabel("current (m/s)")
        ax.set_xlabel("time (s)")
        ax.grid(True, alpha=0.3)
        ax.legend(loc="best", fontsize=7)
        axes[0][j].set_title(f"current step at {step:.1f} s", fontsize=10)
    axes[0][0].legend(loc="best", fontsize=8)
    fig.suptitle(
        "Fig. 13: disturbance response, tracking error around the ocean-current steps "
        f"(window -{ZOOM_BEFORE_S:g} s .. +{ZOOM_AFTER_S:g} s)\n{where(runs)}",
        fontsize=11,
    )
    fig.tight_layout()
    return fig


def fig_sliding(runs: Sequence[Run]) -> Figure:
    fig, axes = plt.subplots(4, 1, figsize=(9, 9.5), sharex=True)
    units = {"x": "m/s", "y": "m/s", "z": "m/s", "psi": "rad/s"}
    for ax, a in zip(axes, ("x", "y", "z", "psi")):
        for r in runs:
            ax.plot(r.t, r.log[f"s_{a}"], **r.style())
            ax.plot(r.t, r.log[f"sr_{a}"], **r.style(linestyle=":", label=f"{r.label} s_r"))
        ax.axhline(0.0, color="black", linewidth=0.6)
        ax.set_ylabel(f"s_{a} ({units[a]})")
        ax.grid(True, alpha=0.3)
    axes[-1].set_xlabel("time (s)")
    return _finish(fig, "Fig. 15: sliding surfaces s_eta (solid) and s_r (dotted)", runs)


def _actuator(runs: Sequence[Run]) -> ActuatorAxes:
    return actuator_axes(_ref_run(runs).log.vehicle)


def fig_voltage(runs: Sequence[Run]) -> Figure:
    fig, axes = plt.subplots(2, 1, figsize=(9, 6.5), sharex=True)
    act = _actuator(runs)
    for ax, i in zip(axes, (1, 2)):
        ax.axhspan(*act.band, color="grey", alpha=0.15, label=act.band_label)
        for lim in (-act.vmax, act.vmax):
            ax.axhline(lim, color="red", linewidth=0.7, linestyle="--")
        for r in runs:
            ax.plot(r.t, r.log[f"volt_{i}"], **r.style(linewidth=0.7, alpha=0.85))
        ax.set_ylabel(f"T{i} {act.command}")
        ax.set_ylim(-act.vmax * 1.1, act.vmax * 1.1)
        ax.grid(True, alpha=0.3)
    axes[-1].set_xlabel("time (s)")
    what = "ESC commands" if act.esc else "armature voltage commands"
    return _finish(fig, f"Fig. 16: {what} of T1, T2 (grey: {act.band_label}, red: "
                        f"{act.limit_label})", runs)


def fig_speed(runs: Sequence[Run]) -> Figure:
    fig, axes = plt.subplots(2, 1, figsize=(9, 6.5), sharex=True)
    act = _actuator(runs)
    for ax, i in zip(axes, (1, 2)):
        for r in runs:
            ax.plot(r.t, r.log[f"speed_{i}"], **r.style(linewidth=0.7, alpha=0.85))
        ax.axhline(0.0, color="black", linewidth=0.6)
        who = f"T{i}" if act.esc else f"motor {i}"
        ax.set_ylabel(f"{who} {act.state_name} ({act.state_unit})")
        ax.grid(True, alpha=0.3)
    axes[-1].set_xlabel("time (s)")
    what = ("thruster states of T1, T2 (lagged thrust, N, before efficiency)" if act.esc
            else "motor speeds of T1, T2 (true, tachometer volts)")
    return _finish(fig, f"Fig. 17: {what}", runs)


def speed_spectrum(
    run: Run, motor: int, window: tuple[float, float] = SPECTRUM_WINDOW_S
) -> tuple[np.ndarray, np.ndarray]:
    """Single-sided amplitude spectrum of motor speed over ``window`` (DC kept, no padding).

    Amplitude: ``|rfft(w)| / n`` for DC, ``2 |rfft(w)| / n`` elsewhere, so a sine of amplitude A
    shows as A and a constant speed c as c at 0 Hz. Empty arrays if the window has < 4 samples.
    """
    t = run.t
    sel = (t >= window[0]) & (t <= window[1])
    w = run.log[f"speed_{motor}"][sel]
    if w.size < 4:
        return np.array([]), np.array([])
    dt = float(np.median(np.diff(t[sel])))
    amp = np.abs(np.fft.rfft(w)) / w.size
    amp[1:] *= 2.0
    return np.fft.rfftfreq(w.size, d=dt), amp


def fig_spectrum(runs: Sequence[Run], motor: int) -> Figure:
    fig, ax = plt.subplots(1, 1, figsize=(9, 5))
    lo, hi = SPECTRUM_WINDOW_S
    for r in runs:
        f, amp = speed_spectrum(r, motor)
        if f.size:
            ax.plot(f, amp, **r.style(marker=".", markersize=3))
    if not ax.lines:
        ax.text(0.5, 0.5, f"no samples in {lo:g}-{hi:g} s", transform=ax.transAxes, ha="center")
    ax.set_xlim(0.0, SPECTRUM_FMAX_HZ)
    ax.set_xlabel("frequency (Hz)")
    act = _actuator(runs)
    who = f"T{motor}" if act.esc else f"motor {motor}"
    ax.set_ylabel(f"{who} {act.state_name} amplitude ({act.state_unit})")
    ax.grid(True, alpha=0.3)
    n = 18 if motor == 1 else 19
    return _finish(fig, f"Fig. {n}: amplitude spectrum of {who} {act.state_name} over "
                        f"{lo:g}-{hi:g} s", runs)


def fig_nav_error(runs: Sequence[Run]) -> Figure:
    fig, axes = plt.subplots(4, 1, figsize=(9, 9.5), sharex=True)
    for ax, a in zip(axes[:3], ("x", "y", "z")):
        for r in runs:
            e = nav_error(r.log, a)
            ax.plot(r.t, e, **r.style(label=f"{r.label} (RMS {np.sqrt(np.mean(e**2)):.3g} m)"))
        ax.set_ylabel(f"{a}_hat - {a} (m)")
        ax.legend(loc="best", fontsize=7)
    for r in runs:
        axes[3].plot(r.t, np.degrees(nav_error(r.log, "psi")), **r.style())
    axes[3].set_ylabel("psi_hat - psi (deg)")
    axes[3].set_xlabel("time (s)")
    for ax in axes:
        ax.axhline(0.0, color="black", linewidth=0.6)
        ax.grid(True, alpha=0.3)
    fig.suptitle(f"Navigation error: firmware estimate - truth\n{where(runs)}", fontsize=11)
    fig.tight_layout()
    return fig


def builders(steps: Sequence[float] | None) -> dict[str, Callable[[Sequence[Run]], Figure]]:
    return {
        "fig09_position": fig_position,
        "fig10_error": fig_error,
        "fig11_heading": fig_heading,
        "fig12_path3d": fig_path3d,
        "fig13_disturbance": lambda runs: fig_disturbance(runs, steps),
        "fig14_direction": direction.fig_direction,
        "fig15_sliding": fig_sliding,
        "fig16_voltage": fig_voltage,
        "fig17_speed": fig_speed,
        "fig18_spectrum_m1": lambda runs: fig_spectrum(runs, 1),
        "fig19_spectrum_m2": lambda runs: fig_spectrum(runs, 2),
        "nav_error": fig_nav_error,
    }


def plot_runs(
    dirs: Sequence[str | Path],
    out_dir: str | Path | None = None,
    fmt: str = "png",
    steps: Sequence[float] | None = None,
    only: Sequence[str] | None = None,
    dpi: int = 120,
) -> list[Path]:
    """Load the runs, draw every figure of :data:`FIGURES` (or ``only``); returns the files."""
    logs = [load_run(d) for d in dirs]
    runs = label_runs(logs)
    out = Path(out_dir) if out_dir is not None else common_parent(dirs)
    out.mkdir(parents=True, exist_ok=True)
    written = []
    for name, build in builders(steps).items():
        if only and name not in only:
            continue
        if not only and name == "fig14_direction" and direction.find_turn(logs[0]) is None:
            continue  # a run without a turn has no Fig. 14
        fig = build(runs)
        path = out / f"{name}.{fmt}"
        fig.savefig(path, format=fmt, dpi=dpi)
        plt.close(fig)
        written.append(path)
    return written


def build_parser() -> argparse.ArgumentParser:
    figs = "\n".join(f"  {k + '.FMT':<24}{v}" for k, v in FIGURES.items())
    parser = argparse.ArgumentParser(
        prog="rov-plot",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        description=(
            "Draw the paper's figures (Figs. 9-19 of Hosseini et al. 2023) from run directories.\n"
            "Each DIR is one run, as written by `rov_sil --out DIR` or by the HIL host: it must\n"
            "hold log.csv (all columns of rovhil.runlog.COLUMNS) and may hold metrics.json,\n"
            "whose \"controller\" labels the run in every legend (else the directory name).\n"
            "All runs are overlaid in each figure, so pass one run per controller."
        ),
        epilog=(
            f"files written to OUTDIR:\n{figs}\n\n"
            "examples:\n"
            "  rov-plot build/sil/hsmc build/sil/sta build/sil/pid      # -> build/sil/*.png\n"
            "  rov-plot build/hil/run1 --out /tmp/figs --format svg\n"
            "  rov-plot build/sil/hsmc --steps 30 --only fig13_disturbance"
        ),
    )
    parser.add_argument(
        "dirs", nargs="+", metavar="DIR", help="run directory (log.csv [+ metrics.json])"
    )
    parser.add_argument(
        "--out",
        metavar="OUTDIR",
        help=(
            "directory for the figures (created if needed); "
            "default: the common parent of the DIRs"
        ),
    )
    parser.add_argument(
        "--format",
        default="png",
        choices=("png", "pdf", "svg"),
        help="image format (default: png)",
    )
    parser.add_argument(
        "--steps",
        metavar="S",
        type=float,
        nargs="+",
        help=(
            "times (s) of the current steps to zoom on in fig13; default: detected from the "
            "logged current (cur_n, cur_e, cur_d), else 20 and 50"
        ),
    )
    parser.add_argument(
        "--only", metavar="NAME", nargs="+", choices=list(FIGURES), help="draw only these figures"
    )
    parser.add_argument("--dpi", type=int, default=120, help="resolution of raster images (120)")
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        written = plot_runs(args.dirs, args.out, args.format, args.steps, args.only, args.dpi)
    except RunLogError as exc:
        print(f"rov-plot: error: {exc}", file=sys.stderr)
        return 2
    for p in written:
        print(p)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

