"""Scenarios for HIL runs: the same INI files as rov_sil (host_sim/scenarios/*.ini).

``[section] key = value`` is the parameter ``section.key``. Names split three ways, as in
``host_sim/sil/sil.c``: ``sil.*`` are the runner's settings, names the plant knows
(``Plant.get``) are plant parameters, everything else is a firmware parameter (sent to the
board as ParamSet frames, or as ``--set`` to a spawned ``rov_board``).
"""

from __future__ import annotations

import configparser
import math
import subprocess
from dataclasses import dataclass, field
from pathlib import Path
from typing import Iterable

from rovhil.plant import Plant

REPO_ROOT = Path(__file__).resolve().parents[3]
SCENARIO_DIR = REPO_ROOT / "host_sim" / "scenarios"

#: ParamSet.Table per firmware section (docs/protocol.md, ParamSet).
PARAM_TABLES: dict[str, int] = {
    "hsmc": 0, "sta": 1, "pid": 2, "traj": 3, "ins": 4, "alloc": 5, "thrmap": 6, "app": 7,
}
CONTROLLERS: dict[str, int] = {"hsmc": 0, "sta": 1, "pid": 2}


class ScenarioError(ValueError):
    """A scenario or --set that cannot be used (message names the origin)."""


@dataclass
class Scenario:
    name: str
    vehicle: str = "kaxan"
    duration_s: float = 100.0
    rate_hz: float = 200.0
    x0_m: float = 0.0
    y0_m: float = 0.0
    z0_m: float = 2.0
    psi0_deg: float = 0.0
    # 1: the current schedule (Eq. 41, written in the paper's trajectory time) counts from the
    # start of tracking and the plant's current.t0_s is an offset from it, as in rov_sil.
    current_from_tracking: float = 1.0
    plant: dict[str, float] = field(default_factory=dict)
    firmware: dict[str, float] = field(default_factory=dict)

    @property
    def eta0(self) -> list[float]:
        return [self.x0_m, self.y0_m, self.z0_m, 0.0, 0.0, math.radians(self.psi0_deg)]

    def make_plant(self, seed: int) -> Plant:
        p = Plant(self.vehicle, **self.plant)
        p.reset(self.eta0, seed=seed)
        return p


def builtin_names() -> list[str]:
    return sorted(p.stem for p in SCENARIO_DIR.glob("*.ini"))


def _read_ini(path: Path) -> list[tuple[str, str, str]]:
    cp = configparser.ConfigParser(inline_comment_prefixes=(";", "#"), interpolation=None)
    cp.optionxform = str  # type: ignore[assignment,method-assign]  # keys are case-sensitive
    try:
        cp.read_string(path.read_text(), source=str(path))
    except configparser.Error as exc:
        raise ScenarioError(f"{path}: {exc}") from exc
    return [(f"{s}.{k}", v.strip(), str(path)) for s in cp.sections() for k, v in cp[s].items()]


def _number(name: str, text: str, origin: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise ScenarioError(f"{origin}: {name}: {text!r} is not a number") from None
    if not math.isfinite(v):
        raise ScenarioError(f"{origin}: {name}: {text!r} is not finite")
    return v


def load_scenario(name_or_file: str, sets: Iterable[str] = (),
                  gains: str | Path | None = None) -> Scenario:
    """Scenario by built-in name or INI path, then a gains INI (``rov_sil --gains``), then
    ``--set section.key=value`` overrides: rov_sil's order of precedence."""
    path = Path(name_or_file)
    if not path.is_file():
        path = SCENARIO_DIR / f"{name_or_file}.ini"
        if not path.is_file():
            raise ScenarioError(
                f"scenario {name_or_file!r} is neither a readable file nor a built-in name "
                f"(built-in: {' '.join(builtin_names())})"
            )
    items = _read_ini(path)
    if gains is not None:
        gp = Path(gains)
        if not gp.is_file():
            raise ScenarioError(f"cannot open gains file {str(gp)!r}")
        items += _read_ini(gp)
    for s in sets:
        if "=" not in s or s.startswith("="):
            raise ScenarioError(f"--set {s!r}: expected section.key=value")
        k, v = s.split("=", 1)
        items.append((k.strip(), v.strip(), "--set"))
    sc = Scenario(name=path.stem)
    for k, v, origin in items:
        if k == "sil.name":
            sc.name = v
        elif k == "sil.vehicle":
            sc.vehicle = v
    probe = Plant(sc.vehicle)  # ValueError for an unknown vehicle
    try:
        for k, v, origin in items:
            if k in ("sil.name", "sil.vehicle"):
                continue
            val = _number(k, v, origin)
            if k.startswith("sil."):
                key = k[4:]
                if key not in ("duration_s", "rate_hz", "x0_m", "y0_m", "z0_m", "psi0_deg",
                               "current_from_tracking"):
                    raise ScenarioError(f"{origin}: unknown parameter {k!r}")
                if key == "current_from_tracking" and val not in (0.0, 1.0):
                    raise ScenarioError(f"{origin}: {k} must be 0 or 1, not {v!r}")
                setattr(sc, key, val)
                continue
            try:
                probe.get(k)
            except KeyError:
                if k.split(".", 1)[0] not in PARAM_TABLES:
                    raise ScenarioError(f"{origin}: unknown parameter {k!r}") from None
                sc.firmware[k] = val
            else:
                try:
                    probe.set(k, val)
                except ValueError as exc:
                    raise ScenarioError(f"{origin}: {exc}") from None
                sc.plant[k] = val
    finally:
        probe.close()
    return sc


def firmware_param_ids(board: Path | None = None, rov_sil: Path | None = None
                       ) -> dict[str, tuple[int, int]]:
    """name -> (ParamSet.Table, Index).

    From ``rov_board --list-params`` ("table index name value unit min max", the board's own
    table) when the board app is built, else from ``rov_sil --list-params``, whose firmware
    lines come in ``app_param_info`` order: index = position among the names of the same
    section (the rule of ``node_param_lookup``). Either way the board's ParamValue reply echoes
    the value it now holds and the host checks it, so a wrong id cannot pass silently.
    """
    bin_dir = REPO_ROOT / "build" / "native" / "bin"
    board = board or bin_dir / "rov_board"
    if board.exists():
        out = subprocess.run([str(board), "--list-params"], check=True, capture_output=True,
                             text=True).stdout
        ids: dict[str, tuple[int, int]] = {}
        for line in out.splitlines():
            f = line.split()
            if len(f) >= 3 and f[0].isdigit() and f[1].isdigit():
                ids[f[2]] = (int(f[0]), int(f[1]))
        if ids:
            return ids
    exe = rov_sil or bin_dir / "rov_sil"
    if not exe.exists():
        raise ScenarioError(f"neither {board} nor {exe} found: needed to map parameter names "
                            "to ParamSet ids (make native)")
    out = subprocess.run(
        [str(exe), "--scenario", "paper_helix", "--controller", "hsmc", "--list-params"],
        check=True, capture_output=True, text=True,
    ).stdout
    ids = {}
    count: dict[str, int] = {}
    for line in out.splitlines():
        if not line or line.startswith("#"):
            continue
        name = line.split()[0]
        sec = name.split(".", 1)[0]
        if sec not in PARAM_TABLES or "[" not in line:
            continue  # plant parameters carry no range in the list
        ids[name] = (PARAM_TABLES[sec], count.get(sec, 0))
        count[sec] = count.get(sec, 0) + 1
    return ids
