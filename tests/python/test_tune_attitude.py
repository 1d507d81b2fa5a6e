"""rov-tune on a vehicle that controls roll and pitch (bluerov2_heavy): their gains are in the
search space and J has an attitude term; on a 4-DOF vehicle (Kaxan) neither, so Kaxan's J,
records and study names are what they were. And the Heavy's common starting point
(docs/tuning/bluerov2_heavy/start.ini) is one HSMC design and its PID and STA equivalents."""

from __future__ import annotations

import configparser
import hashlib
import json
import math
import pathlib
from dataclasses import asdict

import pytest

from rovhil import vehicles
from rovhil.campaign import tune
from rovhil.campaign.params import ParamInfo

REPO = pathlib.Path(__file__).resolve().parents[2]
HEAVY = "bluerov2_heavy"
DOFS = ("x", "y", "z", "phi", "theta", "psi")


def _known() -> dict[str, ParamInfo]:
    """Every main gain of every DOF, each with its own value (so a target's base is checkable)
    and rov_sil's range."""
    out = {}
    for ctl, fams in tune.MAIN_GAINS.items():
        for fi, fam in enumerate(fams):
            for ai, a in enumerate(DOFS):
                n = f"{ctl}.{fam}.{a}"
                out[n] = ParamInfo(n, float(1 + fi) * (10.0 + ai), lo=0.0, hi=1e5)
    return out


def test_attitude_gains_join_the_space_only_for_a_vehicle_that_controls_them() -> None:
    known = _known()
    for grouping, n4 in (("grouped", 6), ("axes", 9), ("per-dof", 12)):
        four = tune.search_space("hsmc", known, grouping)
        six = tune.search_space("hsmc", known, grouping, attitude=True)
        assert len(four) == n4
        assert len(six) == n4 + (6 if grouping == "per-dof" else 3)
        assert not any(t.endswith((".phi", ".theta")) for d in four for t in d.targets)
        # the 4-DOF dimensions are all still there, unchanged
        assert all(d in six for d in four)
    axes = tune.search_space("pid", known, "axes", attitude=True)
    assert [d.name for d in axes[:4]] == ["pid.kp.xy", "pid.kp.z", "pid.kp.rp", "pid.kp.psi"]
    rp = axes[2]
    assert rp.targets == ["pid.kp.phi", "pid.kp.theta"]
    assert rp.base == [known["pid.kp.phi"].value, known["pid.kp.theta"].value]
    g = tune.gains_of(axes, {d.name: 3.0 for d in axes})
    assert g["pid.kp.theta"] == pytest.approx(3.0 * known["pid.kp.theta"].value)
    per = [d.name for d in tune.search_space("sta", known, "per-dof", attitude=True)[:6]]
    assert per == [f"sta.k1.{a}" for a in DOFS]


def test_a_zero_attitude_gain_falls_back_like_yaw_not_like_translation() -> None:
    known = {**_known(), "hsmc.gamma.phi": ParamInfo("hsmc.gamma.phi", 0.0, lo=0.0, hi=100.0)}
    rp = next(d for d in tune.search_space("hsmc", known, "per-dof", attitude=True)
              if d.name == "hsmc.gamma.phi")
    lo, hi = tune.FALLBACK["hsmc.gamma"]
    assert rp.base == [pytest.approx(math.sqrt(lo * hi) / 10.0)]


ROW = {"status": "ok", "iae_x": 0.02, "iae_y": 0.02, "iae_z": 0.02, "iae_psi": 0.01,
       "tv_volts": 40.0, "saturation_frac": 0.0, "rms_roll_deg": 0.5, "rms_pitch_deg": 1.5}


def test_the_attitude_term_is_rms_roll_and_pitch_in_rad_and_only_when_controlled() -> None:
    four, six = tune.Objective(), tune.Objective(attitude=True)
    base = 1.0 + 0.25 + 0.25
    assert four.run_value(ROW) == pytest.approx(base)  # roll, pitch in the row are ignored
    assert six.run_value(ROW) == pytest.approx(base + 0.25 * math.radians(2.0) / 0.02)
    assert tune.Objective(attitude=True, w_att=0.0).run_value(ROW) == pytest.approx(base)
    assert tune.Objective(attitude=True, att_ref=0.02, w_att=1.0).run_value(ROW) == \
        pytest.approx(base + math.radians(2.0) / 0.04)
    no_att = {k: v for k, v in ROW.items() if not k.startswith("rms_")}
    assert four.run_value(no_att) == pytest.approx(base)
    assert six.run_value(no_att) == tune.J_FAIL  # a 6-DOF run must report its attitude
    assert "rms_roll" in six.formula() and "rms_roll" not in four.formula()


def _old_study_name(cfg: tune.TuneConfig, obj: tune.Objective, binary_id: str) -> str:
    """study_name() as it was before the attitude term (the fields of that time only)."""
    spec = {**asdict(cfg), "storage": None, "objective": asdict(obj), "rov_sil": binary_id}
    for k in ("attitude", "att_ref", "w_att"):
        spec.pop(k, None)
        spec["objective"].pop(k, None)
    if cfg.vehicle is None:
        del spec["vehicle"]
    digest = hashlib.sha256(json.dumps(spec, sort_keys=True, default=str).encode()).hexdigest()
    return f"rov-tune-{cfg.controller}-{cfg.sampler}-{digest[:12]}"


def test_a_four_dof_study_keeps_its_name_and_a_six_dof_one_does_not_share_it() -> None:
    cfg = tune.TuneConfig(controller="hsmc", start="build/tune/stage1/gains.ini")
    assert tune.study_name(cfg, tune.Objective(), "b") == _old_study_name(cfg, tune.Objective(),
                                                                          "b")
    heavy = tune.TuneConfig(controller="hsmc", vehicle=HEAVY)
    six = tune.study_name(tune.TuneConfig(controller="hsmc", vehicle=HEAVY, attitude=True),
                          tune.Objective(attitude=True), "b")
    assert six != tune.study_name(heavy, tune.Objective(), "b")


def test_which_vehicles_control_roll_and_pitch() -> None:
    assert tune.controls_attitude(HEAVY)
    assert not tune.controls_attitude(None) and not tune.controls_attitude("kaxan")


KAXAN_RECORDS = sorted((REPO / "docs" / "tuning").glob("*.json")) + \
    sorted((REPO / "docs" / "tuning" / "stage1").glob("*.json"))


@pytest.mark.parametrize("record", KAXAN_RECORDS, ids=lambda p: f"{p.parent.name}-{p.stem}")
def test_kaxans_recorded_j_is_what_the_objective_gives_now(record: pathlib.Path) -> None:
    """Kaxan's committed tuning: every seed's J of the kept gains, recomputed from the
    recorded run with the objective rov-tune builds for Kaxan today, is the recorded J."""
    rec = json.loads(record.read_text())
    assert rec["config"].get("vehicle") is None
    o = rec["objective"]
    obj = tune.Objective(iae_ref=o["iae_ref"], tv_ref=o["tv_ref"], w_tv=o["w_tv"],
                         psi_ref=o["psi_ref"], w_psi=o["w_psi"], w_sat=o["w_sat"],
                         attitude=tune.controls_attitude(None))
    assert obj.formula() == o["formula"]
    js = [obj.run_value(r) for r in rec["best"]["runs"]]
    assert js == pytest.approx(rec["best"]["J_per_seed"], rel=1e-12)


def _ini(path: pathlib.Path) -> dict[str, float]:
    cp = configparser.ConfigParser(inline_comment_prefixes=(";",))
    cp.read(path)
    return {f"{s}.{k}": float(v) for s in cp.sections() for k, v in cp[s].items()}


def test_the_heavys_common_start_is_one_hsmc_design_and_its_equivalents() -> None:
    """PID = HSMC inside the boundary layer (kp = Kd (alpha + gamma), ki = Kd alpha gamma,
    kd = Kd), STA on the same surface (lambda = alpha) with docs/control.md's rule
    k1 = 1.5 sqrt(L) m, k2 = 1.1 L m (L = 0.5) on the vehicle file's masses and inertias."""
    g = _ini(REPO / "docs" / "tuning" / HEAVY / "start.ini")
    v = vehicles.load(HEAVY)
    assert set(v.dofs) == set(DOFS)
    p = v.plant_params
    inertia = {"x": "mass", "y": "mass", "z": "mass", "phi": "inertia.xx",
               "theta": "inertia.yy", "psi": "inertia.zz"}
    for a in DOFS:
        kd, al, ga = (g[f"hsmc.{f}.{a}"] for f in ("kd", "alpha", "gamma"))
        assert g[f"pid.kp.{a}"] == pytest.approx(kd * (al + ga), rel=1e-12), a
        assert g[f"pid.ki.{a}"] == pytest.approx(kd * al * ga, rel=1e-12), a
        assert g[f"pid.kd.{a}"] == kd, a
        assert g[f"sta.lambda.{a}"] == al, a
        m = p[f"vehicle.{inertia[a]}"] + p[f"vehicle.added_mass.{a}"]
        # the file gives them to 3-4 digits
        assert g[f"sta.k1.{a}"] == pytest.approx(1.5 * math.sqrt(0.5) * m, rel=2e-3), a
        assert g[f"sta.k2.{a}"] == pytest.approx(1.1 * 0.5 * m, rel=2e-3), a
    assert len(g) == 3 * 3 * len(DOFS)
