"""``rov-tune``: tune one controller's gains by the same procedure and budget as the others.

Procedure (docs/campaigns.md, "Tuning"):

- Objective of one SIL run (noisy INS/KF in the loop, never truth feedback)::

      J = (iae_x + iae_y + iae_z) / (3 * IAE_REF)  +  W_PSI * iae_psi / PSI_REF
          +  W_TV * tv_volts / TV_REF  +  W_SAT * saturation_frac
          [ +  W_ATT * (rms_roll + rms_pitch) / (2 * ATT_REF) ]

  with IAE_REF = 0.02 m, PSI_REF = 0.01 rad and TV_REF = 40 V/s (about the nominal HSMC's
  values on paper_helix, so the terms are of order one), W_PSI = 0.25, W_TV = 0.25,
  W_SAT = 2 (all flags). The yaw term is a deviation from issue 10 (see Objective). The
  bracketed attitude term (rms roll and pitch error in rad, ATT_REF = 0.01 rad, W_ATT = 0.25)
  is there only for a vehicle that controls roll and pitch (its ``[control] dofs`` has phi and
  theta, e.g. bluerov2_heavy): a 4-DOF vehicle such as Kaxan leaves them to its restoring
  moment, so its J and its study names are what they were without the term. A run
  that fails or has non-finite outputs scores J_FAIL = 100. A trial's value is the mean (or
  median) of J over the tuning seeds.
- Search space: each controller's three main gain families, HSMC ``kd, alpha, gamma``, STA
  ``k1, k2, lambda``, PID ``kp, ki, kd``, as log-space *multipliers* of the nominal gains:
  ``grouped`` (default) has one multiplier for the translational axes x, y, z (keeping the
  nominal ratios between axes) and one for yaw psi: 6 dimensions for every controller;
  ``axes`` one for x and y, one for heave z and one for yaw (9); ``per-dof`` one per axis
  (12). A vehicle that controls roll and pitch adds their gains: one multiplier per family
  for phi and theta together (``grouped``, ``axes``; both are held at zero and have similar
  inertias) or one each (``per-dof``). Multipliers lie in [1/SPAN, SPAN] (SPAN = 30), narrowed so every gain stays inside rov_sil's range. (SPAN = 10 was too tight for PID: HSMC's
  equivalent PID gains kp = Kd (alpha + gamma), ki = Kd alpha gamma reach much further than
  x10 of PID's own nominal gains, and PID's ki ended at the edge of that box); a zero
  nominal gain is replaced by the geometric mean of the family's FALLBACK bounds. HSMC's k and phi (switching gain, boundary layer),
  STA's vmax and the integrator limits stay at their nominal values.
- Optimiser: Optuna's TPE sampler (multivariate, seeded); the first trial is the nominal
  gains (multiplier 1); trials are asked in fixed batches (default 8), evaluated in parallel
  on the Dask client and told back in order, so the result does not depend on the number of
  workers.
- Budget: a number of SIL evaluations (trials x seeds), the same for every controller.
- Afterwards the nominal gains are evaluated on the tuning seeds, and the nominal and the best
  gains on held-out validation seeds (outside the budget, the same for every controller).

Outputs in OUT (default build/tune/CONTROLLER): gains.ini (rov_sil --gains), tune.json (the
full record: objective, budget, seeds, space, every trial, best and validation) and tune.md.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import math
import shutil
import statistics
import sys
import time
import warnings
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Any, Sequence

from .cluster import Client, open_client
from .params import ParamInfo, fmt_value, list_params
from .orchestrate import execute_runs
from .sil_job import STATUS_OK, binary_identity
from .spec import CONTROLLERS, RunSpec, parse_seeds

MAIN_GAINS = {"hsmc": ("kd", "alpha", "gamma"), "sta": ("k1", "k2", "lambda"),
              "pid": ("kp", "ki", "kd")}
TRANS, YAW = ("x", "y", "z"), ("psi",)
ATT = ("phi", "theta")  # roll and pitch: in the space only if the vehicle controls them
# How the axes share a multiplier per gain family. ``axes`` separates heave from the
# horizontal plane: z has its own thruster (T4), about three times the added mass of x and y
# and no coupling to yaw, so one translational gain set is a compromise between them.
GROUPINGS: dict[str, list[tuple[str, tuple[str, ...]]]] = {
    "grouped": [("trans", TRANS), ("psi", YAW)],
    "axes": [("xy", ("x", "y")), ("z", ("z",)), ("psi", YAW)],
    "per-dof": [(a, (a,)) for a in TRANS + YAW],
}
# The groups a vehicle that controls roll and pitch adds (inserted before psi, eta's order).
ATT_GROUPS: dict[str, list[tuple[str, tuple[str, ...]]]] = {
    "grouped": [("rp", ATT)], "axes": [("rp", ATT)], "per-dof": [(a, (a,)) for a in ATT],
}
# Log-space bounds used when a gain's nominal value is zero (or missing): (low, high).
FALLBACK = {
    "hsmc.kd": (10.0, 5000.0), "hsmc.alpha": (0.05, 20.0), "hsmc.gamma": (0.005, 10.0),
    "sta.k1": (1.0, 1000.0), "sta.k2": (1.0, 5000.0), "sta.lambda": (0.05, 20.0),
    "pid.kp": (10.0, 10000.0), "pid.ki": (0.5, 2000.0), "pid.kd": (10.0, 5000.0),
}
J_FAIL = 100.0


@dataclass
class Objective:
    iae_ref: float = 0.02  # m
    tv_ref: float = 40.0  # V/s
    w_tv: float = 0.25
    # Deviation from issue 10's "IAE over x, y, z": a yaw term. Without it the yaw gains are
    # in the search space but only the chattering term sees them, and the tuner cut HSMC's yaw
    # gains until its yaw IAE was 3x PID's (Lambda psi +178 %, docs/campaigns.md).
    psi_ref: float = 0.01  # rad
    w_psi: float = 0.25
    w_sat: float = 2.0
    j_fail: float = J_FAIL
    aggregate: str = "mean"  # over seeds: mean or median
    # Only for vehicles that control roll and pitch (attitude=True, set from the vehicle's
    # dofs): without it the tuner can trade the attitude gains (in the space for such a vehicle)
    # for smoothness alone. RMS roll and pitch error in rad over their reference (about the
    # hand-set HSMC's 0.4 deg = 0.007 rad on the Heavy, so the term is of order one like the
    # others), with the yaw term's weight: the other rotational tracking term.
    attitude: bool = False
    att_ref: float = 0.01  # rad
    w_att: float = 0.25

    def formula(self) -> str:
        att = (f" + {self.w_att:g} * (rms_roll + rms_pitch) / (2 * {self.att_ref:g} rad)"
               if self.has_attitude() else "")
        return (f"J = (iae_x + iae_y + iae_z) / (3 * {self.iae_ref:g} m) + {self.w_psi:g} * "
                f"iae_psi / {self.psi_ref:g} rad + {self.w_tv:g} * "
                f"tv_volts / {self.tv_ref:g} V/s + {self.w_sat:g} * saturation_frac{att}; "
                f"failed or non-finite run: J = {self.j_fail:g}; {self.aggregate} over seeds")

    def has_attitude(self) -> bool:
        return self.attitude and self.w_att != 0.0

    def spec(self) -> dict[str, Any]:
        """The fields that define J: without the attitude ones when J has no attitude term,
        so a 4-DOF vehicle's study names and records are those from before the term."""
        d = asdict(self)
        if not self.has_attitude():
            for k in ("attitude", "att_ref", "w_att"):
                del d[k]
        return d

    def run_value(self, row: dict[str, Any]) -> float:
        if row.get("status") != STATUS_OK:
            return self.j_fail
        try:
            iae = sum(float(row[f"iae_{a}"]) for a in TRANS) / (3.0 * self.iae_ref)
            if self.w_psi:
                iae += self.w_psi * float(row["iae_psi"]) / self.psi_ref
            j = iae + self.w_tv * float(row["tv_volts"]) / self.tv_ref \
                + self.w_sat * float(row["saturation_frac"])
            if self.has_attitude():  # metrics.json gives them in degrees
                rp = math.radians(float(row["rms_roll_deg"]) + float(row["rms_pitch_deg"]))
                j += self.w_att * rp / (2.0 * self.att_ref)
        except (KeyError, TypeError, ValueError):
            return self.j_fail
        return j if math.isfinite(j) else self.j_fail

    def combine(self, values: Sequence[float]) -> float:
        if self.aggregate == "median":
            return float(statistics.median(values))
        return float(statistics.fmean(values))


@dataclass
class Dim:
    """One search dimension: a log-space multiplier of the nominal gains ``targets``
    (``value(target) = base[target] * factor``, ``low <= factor <= high``)."""

    name: str  # e.g. hsmc.kd.trans
    targets: list[str]
    base: list[float]  # the targets' nominal values (or the fallback's geometric mean)
    low: float
    high: float


def search_space(controller: str, known: dict[str, ParamInfo], grouping: str = "grouped",
                 span: float = 30.0, attitude: bool = False) -> list[Dim]:
    """The controller's main gains as multipliers of their nominal values: one for x, y, z
    together and one for psi (``grouped``), or one per axis (``per-dof``), each between
    1/span and span and clipped so that every gain stays inside rov_sil's range; with
    ``attitude`` (a vehicle that controls roll and pitch) also roll and pitch's."""
    if controller not in MAIN_GAINS:
        raise ValueError(f"unknown controller {controller!r}")
    if grouping not in GROUPINGS:
        raise ValueError(f"unknown grouping {grouping!r} (one of {', '.join(GROUPINGS)})")
    groups = GROUPINGS[grouping]
    if attitude:
        groups = groups[:-1] + ATT_GROUPS[grouping] + groups[-1:]
    dims = []
    for fam in MAIN_GAINS[controller]:
        for gname, axes in groups:
            targets = [f"{controller}.{fam}.{a}" for a in axes]
            low, high = 1.0 / span, span
            base = []
            for t in targets:
                info = known.get(t)
                nom = float(info.value) if info is not None and isinstance(info.value, float) \
                    else 0.0
                if not nom > 0.0:  # a zero gain has no log-space neighbourhood
                    flo, fhi = FALLBACK[f"{controller}.{fam}"]
                    nom = math.sqrt(flo * fhi) / (1.0 if set(axes) <= set(TRANS) else 10.0)
                base.append(nom)
                if info is not None and info.lo is not None and info.hi is not None:
                    low = max(low, info.lo / nom)
                    high = min(high, info.hi / nom)
            if not 0.0 < low < high:
                raise ValueError(f"{targets[0]}: empty search range [{low}, {high}]")
            dims.append(Dim(f"{controller}.{fam}.{gname}", targets, base, low, high))
    return dims


def gains_of(dims: Sequence[Dim], factors: dict[str, float]) -> dict[str, float]:
    out: dict[str, float] = {}
    for d in dims:
        for t, b in zip(d.targets, d.base):
            out[t] = b * float(factors[d.name])
    return out


def write_gains_ini(path: str | Path, gains: dict[str, float], header: str = "") -> Path:
    """INI as rov_sil --gains reads it: ``[hsmc]`` then ``kd.x = 500``."""
    by_sec: dict[str, list[tuple[str, float]]] = {}
    for name, v in sorted(gains.items()):
        sec, key = name.split(".", 1)
        by_sec.setdefault(sec, []).append((key, v))
    lines = [f"# {ln}" for ln in header.splitlines()] if header else []
    for sec, items in by_sec.items():
        if lines:
            lines.append("")
        lines.append(f"[{sec}]")
        lines += [f"{k} = {fmt_value(v)}" for k, v in items]
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("\n".join(lines) + "\n")
    return path


@dataclass
class TuneConfig:
    controller: str
    scenario: str = "paper_helix"
    seeds: list[int] = field(default_factory=lambda: [1, 2, 3])
    validate_seeds: list[int] = field(default_factory=lambda: [101, 102, 103])
    duration: float | None = None
    budget: int = 240  # SIL evaluations for the search
    batch: int = 8
    grouping: str = "grouped"
    span: float = 30.0
    sampler: str = "tpe"
    sampler_seed: int = 0
    timeout: float = 300.0
    fixed: dict[str, float] = field(default_factory=dict)
    # A gains file (rov_sil --gains) whose values replace the nominal gains as the centre of
    # the search box: a second, local stage after a first tuning (make tune).
    start: str | None = None
    # Optuna storage URL (e.g. sqlite:///build/tune/study.db): trials are kept there as they
    # complete, and a re-run with the same settings resumes the study (study_name()).
    storage: str | None = None
    # rov_sil --vehicle (firmware/vehicles/NAME.ini) of every run; None: the scenario's
    vehicle: str | None = None
    # The vehicle controls roll and pitch: their gains are in the search space.
    attitude: bool = False


def evaluate(client: Client, exe: str, binary_id: str, cfg: TuneConfig,
              candidates: Sequence[dict[str, float]], seeds: Sequence[int],
              obj: Objective) -> list[tuple[float, list[float], list[dict[str, Any]]]]:
    """(aggregate J, J per seed, rows per seed) for every candidate gain set."""
    jobs, where = [], []
    for ci, gains in enumerate(candidates):
        params = tuple(sorted({**cfg.fixed, **gains}.items()))
        for si, seed in enumerate(seeds):
            run = RunSpec(scenario=cfg.scenario, controller=cfg.controller, seed=int(seed),
                          params=params, duration=cfg.duration, vehicle=cfg.vehicle)
            jobs.append((run, exe, cfg.timeout, binary_id))
            where.append((ci, si))
    rows: list[list[dict[str, Any] | None]] = [[None] * len(seeds) for _ in candidates]
    for i, row in execute_runs(client, [j[0] for j in jobs], exe, cfg.timeout, binary_id):
        ci, si = where[i]
        rows[ci][si] = row
    out = []
    for rs in rows:
        js = [obj.run_value(r or {}) for r in rs]
        out.append((obj.combine(js), js, [r or {} for r in rs]))
    return out


def _sampler(name: str, seed: int, n_trials: int) -> Any:
    import optuna

    if name == "tpe":
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return optuna.samplers.TPESampler(seed=seed, multivariate=True,
                                              n_startup_trials=max(8, n_trials // 5))
    if name == "random":
        return optuna.samplers.RandomSampler(seed=seed)
    if name == "cmaes":
        return optuna.samplers.CmaEsSampler(seed=seed)  # needs the cmaes package
    raise ValueError(f"unknown sampler {name!r} (tpe, random, cmaes)")


def study_name(cfg: TuneConfig, obj: Objective, binary_id: str) -> str:
    """The study's name in the storage: controller, sampler and a digest of everything that
    defines the search (settings, objective, rov_sil build; not the storage itself), so that a
    re-run with the same settings finds its own trials and a changed one starts a new study."""
    spec = {**asdict(cfg), "storage": None, "objective": obj.spec(), "rov_sil": binary_id}
    if cfg.vehicle is None:
        del spec["vehicle"]  # the studies stored before --vehicle existed keep their names
    if not cfg.attitude:
        del spec["attitude"]  # nor do those of 4-DOF vehicles
    digest = hashlib.sha256(json.dumps(spec, sort_keys=True, default=str).encode()).hexdigest()
    return f"rov-tune-{cfg.controller}-{cfg.sampler}-{digest[:12]}"


def _open_study(cfg: TuneConfig, name: str, sampler: Any, dims: Sequence[Dim],
                log: Any) -> tuple[Any, int]:
    """The study (in memory, or created / loaded from cfg.storage) and how many of its trials
    had completed before. Trials a killed run left RUNNING are marked FAIL (their runs are
    redone by new trials): one rov-tune per study at a time."""
    import optuna

    if cfg.storage and cfg.storage.startswith("sqlite:///"):
        Path(cfg.storage[len("sqlite:///"):]).parent.mkdir(parents=True, exist_ok=True)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        study = optuna.create_study(direction="minimize", sampler=sampler, storage=cfg.storage,
                                    study_name=name if cfg.storage else None,
                                    load_if_exists=cfg.storage is not None)
    trials = study.get_trials(deepcopy=False)
    for t in trials:
        if t.state == optuna.trial.TrialState.RUNNING:
            study.tell(t.number, state=optuna.trial.TrialState.FAIL)
    done = sum(t.state == optuna.trial.TrialState.COMPLETE for t in trials)
    if not trials:
        study.enqueue_trial({d.name: min(max(1.0, d.low), d.high) for d in dims})
    elif cfg.storage:
        print(f"rov-tune: {cfg.controller}: resuming study {name} ({cfg.storage}): {done} "
              f"trials done", file=log)
    return study, done


def _record_of(t: Any, dims: Sequence[Dim]) -> dict[str, Any]:
    """A completed trial as a history entry (from its value and user attributes)."""
    return {"trial": t.number, "params": {d.name: float(t.params[d.name]) for d in dims},
            "J": float(t.value), "J_per_seed": t.user_attrs.get("J_per_seed"),
            "failed_runs": t.user_attrs.get("failed_runs")}


def _summ(row: dict[str, Any]) -> dict[str, Any]:
    keys = ["status", "error", "iae_x", "iae_y", "iae_z", "iae_psi", "rmse_pos", "tv_volts",
            "saturation_frac", "nav_rmse_pos", "rms_roll_deg", "rms_pitch_deg"]
    return {k: row.get(k) for k in keys if k in row}


def tune(cfg: TuneConfig, client: Client, exe: str, obj: Objective, out: str | Path,
         log: Any = sys.stderr) -> dict[str, Any]:
    import optuna

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    t0 = time.perf_counter()
    binary_id = binary_identity(exe)
    known = list_params(exe, scenario=cfg.scenario, controller=cfg.controller, gains=cfg.start,
                        vehicle=cfg.vehicle)
    dims = search_space(cfg.controller, known, cfg.grouping, cfg.span, cfg.attitude)
    n_trials = max(1, cfg.budget // len(cfg.seeds))
    dist = {d.name: optuna.distributions.FloatDistribution(d.low, d.high, log=True)
            for d in dims}
    name = study_name(cfg, obj, binary_id)
    study, resumed = _open_study(cfg, name, _sampler(cfg.sampler, cfg.sampler_seed, n_trials),
                                 dims, log)
    history: list[dict[str, Any]] = []
    best: dict[str, Any] | None = None
    for t in sorted(study.get_trials(deepcopy=False,
                                     states=(optuna.trial.TrialState.COMPLETE,)),
                    key=lambda t: t.number)[:n_trials]:
        rec = _record_of(t, dims)
        history.append(rec)
        if best is None or rec["J"] < best["J"]:
            best = {**rec, "runs": t.user_attrs.get("runs", [])}
    print(f"rov-tune: {cfg.controller}: {len(dims)} dims, {n_trials} trials x {len(cfg.seeds)} "
          f"seeds = {n_trials * len(cfg.seeds)} SIL evaluations, batches of {cfg.batch}",
          file=log)
    while len(history) < n_trials:
        b = min(cfg.batch, n_trials - len(history))
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            trials = [study.ask(dist) for _ in range(b)]
        values = [{d.name: float(t.params[d.name]) for d in dims} for t in trials]
        results = evaluate(client, exe, binary_id, cfg, [gains_of(dims, v) for v in values],
                            cfg.seeds, obj)
        for t, v, (j, js, rows) in zip(trials, values, results):
            rec = {"trial": t.number, "params": v, "J": j, "J_per_seed": js,
                   "failed_runs": sum(r.get("status") != STATUS_OK for r in rows)}
            runs = [_summ(r) for r in rows]
            # Kept with the trial, so that a resumed study rebuilds its history and best.
            t.set_user_attr("J_per_seed", js)
            t.set_user_attr("failed_runs", rec["failed_runs"])
            t.set_user_attr("runs", runs)
            study.tell(t, j)
            history.append(rec)
            if best is None or j < best["J"]:
                best = {**rec, "runs": runs}
        print(f"rov-tune: {cfg.controller}: {len(history)}/{n_trials} trials, best J "
              f"{best['J']:.4g}" if best else "", file=log)
    assert best is not None
    nominal_gains = {t: float(known[t].value) for d in dims for t in d.targets
                     if t in known and isinstance(known[t].value, float)}
    best_gains = gains_of(dims, best["params"])
    # The first trial starts from the nominal gains clipped into the search box; the nominal
    # gains themselves (a zero gain lies outside any log box) are evaluated here, outside the
    # search budget, on the tuning seeds and with the best gains on the validation seeds.
    nom = evaluate(client, exe, binary_id, cfg, [nominal_gains], cfg.seeds, obj)[0]
    val = evaluate(client, exe, binary_id, cfg, [nominal_gains, best_gains],
                    cfg.validate_seeds, obj) if cfg.validate_seeds else []
    elapsed = time.perf_counter() - t0
    record = {
        "controller": cfg.controller,
        "procedure": "rov-tune (rovhil.campaign.tune): Optuna " + cfg.sampler.upper()
                     + ", log-space search over the controller's main gains",
        "config": asdict(cfg),
        "objective": {**obj.spec(), "formula": obj.formula()},
        "budget": {"sil_evaluations": n_trials * len(cfg.seeds), "trials": n_trials,
                   "seeds_per_trial": len(cfg.seeds),
                   "baseline_evaluations": len(cfg.seeds),
                   "validation_evaluations": 2 * len(cfg.validate_seeds)},
        "space": [asdict(d) for d in dims],
        "nominal": {"gains": nominal_gains, "J": nom[0], "J_per_seed": nom[1],
                    "runs": [_summ(r) for r in nom[2]],
                    "J_validation": val[0][0] if val else None},
        "start": {"params": history[0]["params"], "J": history[0]["J"]},
        "best": {"trial": best["trial"], "J": best["J"], "J_per_seed": best["J_per_seed"],
                 "params": best["params"], "gains": best_gains, "runs": best["runs"],
                 "J_validation": val[1][0] if val else None,
                 "J_validation_per_seed": val[1][1] if val else None},
        "history": history,
        "study": {"name": name, "storage": cfg.storage, "resumed_trials": resumed},
        "rov_sil": {"path": str(exe), "id": binary_id},
        "wall_s": elapsed,
        "optuna": optuna.__version__,
    }
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    write_gains_ini(out / "gains.ini", best_gains, header=(
        f"{cfg.controller} gains from rov-tune: {obj.formula()}\n"
        f"scenario {cfg.scenario}, vehicle {cfg.vehicle or 'default'}, seeds {cfg.seeds}, "
        f"{n_trials * len(cfg.seeds)} SIL "
        f"evaluations; best J {best['J']:.6g} (nominal {nom[0]:.6g}); "
        f"record: tune.json"))
    (out / "tune.json").write_text(json.dumps(record, indent=2, default=str) + "\n")
    (out / "tune.md").write_text(render_record(record))
    return record


def render_record(rec: dict[str, Any]) -> str:
    cfg, b = rec["config"], rec["budget"]
    lines = [
        f"# rov-tune: {rec['controller']}", "",
        f"- procedure: {rec['procedure']}",
        f"- objective: {rec['objective']['formula']}",
        f"- scenario {cfg['scenario']}, vehicle {cfg.get('vehicle') or 'default'}, duration "
        f"{cfg['duration'] or 'scenario default'}, noisy "
        f"INS/KF feedback; tuning seeds {cfg['seeds']}, validation seeds {cfg['validate_seeds']}",
        f"- budget: {b['trials']} trials x {b['seeds_per_trial']} seeds = {b['sil_evaluations']} "
        f"SIL evaluations (+ {b['baseline_evaluations']} for the nominal gains, "
        f"{b['validation_evaluations']} for validation); batches of "
        f"{cfg['batch']}; sampler {cfg['sampler']} seed {cfg['sampler_seed']}; grouping "
        f"{cfg['grouping']}; span x/÷ {cfg['span']:g}"
        + (f"; centred on the gains in {cfg['start']} (they take the place of the nominal "
           "gains below)" if cfg.get("start") else ""),
        f"- rov_sil {rec['rov_sil']['path']} ({rec['rov_sil']['id']}), Optuna {rec['optuna']}, "
        f"{rec['wall_s']:.0f} s", "",
        "| | J (tuning seeds) | J (validation seeds) |", "| --- | ---: | ---: |",
        f"| nominal gains | {rec['nominal']['J']:.4g} | {_f(rec['nominal']['J_validation'])} |",
        f"| start (trial 0: nominal clipped into the box) | {rec['start']['J']:.4g} | |",
        f"| best (trial {rec['best']['trial']}) | {rec['best']['J']:.4g} | "
        f"{_f(rec['best']['J_validation'])} |", "",
        "Factors multiply each gain's nominal value (log-space search):", "",
        "| dimension (gains) | nominal | low | high | best factor | best gains |",
        "| --- | ---: | ---: | ---: | ---: | ---: |",
    ]
    if rec.get("alternatives"):
        lines[-4:-4] = ["Searches (one per sampler, each with the full budget; the lowest J "
                        "is kept):", "", "| sampler | J (tuning seeds) | J (validation seeds) |",
                        "| --- | ---: | ---: |"] + [
            f"| {a['sampler']} | {a['J']:.4g} | {_f(a['J_validation'])} |"
            for a in rec["alternatives"]] + [""]
    for d in rec["space"]:
        f = rec["best"]["params"][d["name"]]
        lines.append(f"| {d['name']} ({', '.join(d['targets'])}) | "
                     f"{', '.join(f'{b:.4g}' for b in d['base'])} | {d['low']:.4g} | "
                     f"{d['high']:.4g} | {f:.4g} | "
                     f"{', '.join(f'{b * f:.4g}' for b in d['base'])} |")
    lines += ["", "Best run per tuning seed:", "",
              "| seed | status | iae_x | iae_y | iae_z | tv_volts | saturation_frac |",
              "| ---: | --- | ---: | ---: | ---: | ---: | ---: |"]
    for seed, r in zip(cfg["seeds"], rec["best"]["runs"]):
        lines.append(f"| {seed} | {r.get('status')} | {_f(r.get('iae_x'))} | {_f(r.get('iae_y'))}"
                     f" | {_f(r.get('iae_z'))} | {_f(r.get('tv_volts'))} | "
                     f"{_f(r.get('saturation_frac'))} |")
    return "\n".join(lines) + "\n"


def _f(v: Any) -> str:
    try:
        return f"{float(v):.4g}"
    except (TypeError, ValueError):
        return "n/a"


SAMPLERS = ("tpe", "random", "cmaes")


def parse_samplers(text: str) -> list[str]:
    names = [n.strip() for n in text.split(",") if n.strip()]
    bad = [n for n in names if n not in SAMPLERS]
    if not names or bad or len(set(names)) != len(names):
        raise argparse.ArgumentTypeError(
            f"{text!r}: expected one or more of {', '.join(SAMPLERS)}, comma-separated, "
            "each once")
    return names


def tune_best_of(cfg: TuneConfig, samplers: Sequence[str], client: Client, exe: str,
                 obj: Objective, out: str | Path, log: Any = sys.stderr) -> dict[str, Any]:
    """One search per sampler (each with cfg's full budget) into OUT/<sampler>/; the record
    with the lowest J is returned and its files are copied to OUT, with the alternatives
    listed in it."""
    if len(samplers) == 1:
        return tune(replace(cfg, sampler=samplers[0]), client, exe, obj, out, log)
    out = Path(out)
    recs = [tune(replace(cfg, sampler=smp), client, exe, obj, out / smp, log)
            for smp in samplers]
    best = min(recs, key=lambda r: r["best"]["J"])
    best["alternatives"] = [{"sampler": r["config"]["sampler"], "J": r["best"]["J"],
                             "J_validation": r["best"]["J_validation"],
                             "record": str(out / r["config"]["sampler"] / "tune.json")}
                            for r in recs]
    shutil.copyfile(out / best["config"]["sampler"] / "gains.ini", out / "gains.ini")
    (out / "tune.json").write_text(json.dumps(best, indent=2, default=str) + "\n")
    (out / "tune.md").write_text(render_record(best))
    return best


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="rov-tune",
        description="Tune a controller's main gains on rov_sil with a fixed budget and the same "
                    "objective for every controller (noisy INS/KF in the loop, several seeds); "
                    "writes gains.ini (rov_sil --gains), tune.json and tune.md.",
        epilog="examples:\n  rov-tune --controller all\n"
               "  rov-tune --controller pid --budget 300 --seeds 1-5 --out build/tune/pid\n"
               "  rov-sil ... --gains build/tune/gains.ini",
        formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--controller", required=True, choices=[*CONTROLLERS, "all"],
                   help="controller to tune; all = each of them in turn, same settings")
    p.add_argument("--scenario", default="paper_helix", help="scenario (default paper_helix)")
    p.add_argument("--vehicle", metavar="NAME",
                   help="rov_sil --vehicle of every run (firmware/vehicles/NAME.ini; default: "
                        "the scenario's, kaxan)")
    p.add_argument("--seeds", default="1-3", help="tuning seeds (default 1-3)")
    p.add_argument("--validate-seeds", default="101-103",
                   help="held-out seeds for nominal vs best ('' for none; default 101-103)")
    p.add_argument("--duration", type=float, help="rov_sil --duration (default: the scenario's)")
    p.add_argument("--budget", type=int, default=240,
                   help="SIL evaluations for the search = trials x seeds (default 240)")
    p.add_argument("--batch", type=int, default=8, help="trials evaluated together (default 8)")
    p.add_argument("--grouping", choices=list(GROUPINGS), default="grouped",
                   help="grouped: one value for x,y,z and one for psi per gain (default); "
                        "axes: one for x,y, one for z, one for psi; per-dof: one per axis")
    p.add_argument("--span", type=float, default=30.0,
                   help="search nominal/SPAN .. nominal*SPAN in log space (default 30)")
    p.add_argument("--start", metavar="FILE",
                   help="gains file (rov_sil --gains) to centre the search on instead of the "
                        "nominal gains, e.g. a first tuning's build/tune/gains.ini")
    p.add_argument("--sampler", type=parse_samplers, default=["tpe"], metavar="NAME[,NAME...]",
                   help="tpe (default), random or cmaes; a comma list runs one search per "
                        "sampler, each with the full budget, and keeps the lowest J (its "
                        "search lands in OUT/<sampler>/)")
    p.add_argument("--sampler-seed", type=int, default=0)
    p.add_argument("--iae-ref", type=float, default=0.02, help="m (default 0.02)")
    p.add_argument("--tv-ref", type=float, default=40.0, help="V/s (default 40)")
    p.add_argument("--w-tv", type=float, default=0.25, help="weight of tv_volts (default 0.25)")
    p.add_argument("--psi-ref", type=float, default=0.01, help="rad (default 0.01)")
    p.add_argument("--w-psi", type=float, default=0.25,
                   help="weight of iae_psi (default 0.25; 0 = x, y, z only)")
    p.add_argument("--w-sat", type=float, default=2.0,
                   help="weight of saturation_frac (default 2)")
    p.add_argument("--att-ref", type=float, default=0.01,
                   help="rad (default 0.01); the attitude term is in J only for a vehicle that "
                        "controls roll and pitch")
    p.add_argument("--w-att", type=float, default=0.25,
                   help="weight of (rms_roll + rms_pitch) / 2 (default 0.25; 0 = none)")
    p.add_argument("--aggregate", choices=["mean", "median"], default="mean",
                   help="over seeds (default mean)")
    p.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                   help="fixed override for every run (repeatable)")
    p.add_argument("--timeout", type=float, default=300.0, help="per run, s")
    p.add_argument("--out", metavar="DIR", help="default build/tune[/CONTROLLER]")
    p.add_argument("--rov-sil", default="build/native/bin/rov_sil", metavar="PATH")
    p.add_argument("--storage", metavar="URL",
                   help="Optuna storage, e.g. sqlite:///build/tune/study.db: every completed "
                        "trial is stored, and the same command run again resumes the study "
                        "(also after a kill) instead of starting over; optuna-dashboard URL "
                        "shows it. Default: in memory")
    p.add_argument("--scheduler", default="local",
                   help="'local' (LocalCluster), 'serial' or tcp://HOST:8786")
    p.add_argument("--workers", type=int, help="LocalCluster workers (default: one per core)")
    return p


def controls_attitude(vehicle: str | None) -> bool:
    """Does the vehicle (a name or file, None: the default, Kaxan) control roll and pitch?"""
    from .. import vehicles

    return set(ATT) <= set(vehicles.load(vehicle or vehicles.DEFAULT).dofs)


def main(argv: Sequence[str] | None = None) -> int:
    a = build_parser().parse_args(argv)
    try:
        fixed = {}
        for s in a.set:
            k, _, v = s.partition("=")
            fixed[k.strip()] = float(v)
        if a.start and not Path(a.start).is_file():
            raise FileNotFoundError(f"--start {a.start}: no such gains file")
        if not Path(a.rov_sil).is_file():
            raise FileNotFoundError(f"rov_sil not found at {a.rov_sil} (make native)")
        attitude = controls_attitude(a.vehicle)
        obj = Objective(iae_ref=a.iae_ref, tv_ref=a.tv_ref, w_tv=a.w_tv, w_sat=a.w_sat,
                        psi_ref=a.psi_ref, w_psi=a.w_psi, attitude=attitude,
                        att_ref=a.att_ref, w_att=a.w_att,
                        j_fail=J_FAIL, aggregate=a.aggregate)
        ctls = list(CONTROLLERS) if a.controller == "all" else [a.controller]
        base = Path(a.out or "build/tune")
        client = open_client(a.scheduler, a.workers)
        records = []
        try:
            for c in ctls:
                cfg = TuneConfig(controller=c, scenario=a.scenario, seeds=parse_seeds(a.seeds),
                                 validate_seeds=parse_seeds(a.validate_seeds)
                                 if a.validate_seeds else [],
                                 duration=a.duration, budget=a.budget, batch=a.batch,
                                 grouping=a.grouping, span=a.span, sampler=a.sampler[0],
                                 sampler_seed=a.sampler_seed, timeout=a.timeout, fixed=fixed,
                                 start=a.start, storage=a.storage, vehicle=a.vehicle,
                                 attitude=attitude)
                out = base / c if (a.controller == "all" or a.out is None) else base
                rec = tune_best_of(cfg, a.sampler, client, a.rov_sil, obj, out)
                records.append(rec)
                print(f"rov-tune: {c}: best J {rec['best']['J']:.4g} (nominal "
                      f"{rec['nominal']['J']:.4g}); validation {_f(rec['best']['J_validation'])}"
                      f" (nominal {_f(rec['nominal']['J_validation'])}) -> {out / 'gains.ini'}")
        finally:
            client.close()
        if len(records) > 1:
            allg: dict[str, float] = {}
            for r in records:
                allg.update(r["best"]["gains"])
            write_gains_ini(base / "gains.ini", allg, header=(
                "gains of every controller from rov-tune --controller all (same objective, "
                "budget and seeds); records: <controller>/tune.json"))
            (base / "tune.md").write_text("\n".join(render_record(r) for r in records))
            print(f"rov-tune: all gains -> {base / 'gains.ini'}")
    except KeyboardInterrupt:
        print("rov-tune: interrupted", file=sys.stderr)
        return 130
    except (ValueError, FileNotFoundError, RuntimeError, OSError) as e:
        print(f"rov-tune: error: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
