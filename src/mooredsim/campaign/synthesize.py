"""The synthetic prototype campaign: the solver run from a hidden truth, then measured.

Without field records, the workflow makes a campaign that stands in for the paper's
one-month IMU campaign (Section 2.1): for every berthing hour of the hours table, the
solver runs the *truth* — mooring parameters off the catalog grid, the paper's physics
plus the truth's own effects (by default one the paper-configured model lacks), its own
sea-state seed and a finer time step — and the ship's motion goes through the IMU sensor
model (noise, drift, heave high-pass, sampling rate).  The result is written in the
campaign format of ``docs/measurements.md``, so every later stage reads it exactly as it
would read real data.

The truth file (``campaign.truth_file``) is read here and by the after-the-fact
``truth_recovery`` report only; no calibration or diagnosis code reads it.
"""

from __future__ import annotations

import copy
import logging
import time
from pathlib import Path

import numpy as np
import xarray as xr
import yaml

from mooredsim.catalog.design import flatten_spec
from mooredsim.config.hours import hour_record, selected_hours
from mooredsim.conventions import HOUR_COLUMNS

from .sensor import SENSOR_DEFAULTS, imu_measure
from .write import write_campaign

TRUTH_KEYS = {"seed", "record_duration_s", "dt_s", "mooring", "effects", "sensor"}
#: random stream of the sensor noise (conventions: one stream per random process)
SENSOR_STREAM = 101

logger = logging.getLogger("mooredsim")


class TruthError(ValueError):
    """A malformed truth file (the message names the key)."""


def load_truth(path) -> dict:
    """Read and check a truth file (``config/truth.yaml`` form)."""
    path = Path(path)
    try:
        truth = yaml.safe_load(path.read_text())
    except FileNotFoundError:
        raise TruthError(f"campaign.truth_file: {path} does not exist") from None
    if not isinstance(truth, dict):
        raise TruthError(f"{path}: a truth file is a mapping with keys {sorted(TRUTH_KEYS)}")
    unknown = sorted(set(truth) - TRUTH_KEYS)
    missing = sorted(TRUTH_KEYS - set(truth) - {"dt_s"})
    if unknown:
        raise TruthError(f"{path}: unknown key(s) {unknown}; known: {sorted(TRUTH_KEYS)}")
    if missing:
        raise TruthError(f"{path}: missing key(s) {missing}")
    if not isinstance(truth["seed"], int) or truth["seed"] < 0:
        raise TruthError(f"{path}: seed must be a non-negative integer, got {truth['seed']!r}")
    if not truth["record_duration_s"] > 0:
        raise TruthError(f"{path}: record_duration_s must be > 0, got {truth['record_duration_s']!r}")
    if not isinstance(truth["effects"], dict) or not truth["effects"]:
        raise TruthError(f"{path}: effects must name at least one effect")
    unknown_sensor = sorted(set(truth["sensor"] or {}) - set(SENSOR_DEFAULTS))
    if unknown_sensor:
        raise TruthError(f"{path}: sensor has unknown key(s) {unknown_sensor}; known: {sorted(SENSOR_DEFAULTS)}")
    return truth


def truth_config(cfg: dict, truth: dict) -> dict:
    """The configuration the truth runs with: the study case with the truth's physics."""
    tcfg = copy.deepcopy(cfg)
    sim = tcfg["simulation"]
    sim["effects"] = copy.deepcopy(truth["effects"])
    sim["duration_s"] = float(truth["record_duration_s"])
    if truth.get("dt_s"):
        sim["dt_s"] = float(truth["dt_s"])
    return tcfg


def hidden_effects(cfg: dict, truth: dict) -> list[str]:
    """Effects of the truth that the model configuration does not have."""
    return sorted(set(truth["effects"]) - set(cfg["simulation"]["effects"]))


def _manifest(cfg: dict, truth: dict, fs: float) -> dict:
    sensor = truth.get("sensor") or {}
    hp = sensor.get("highpass") or SENSOR_DEFAULTS["highpass"]
    s = cfg["ship"]["sensor_ship_m"]
    m = {
        "format_version": 1,
        "ship": {"name": str(cfg["ship"]["name"])},
        "berth": {"name": "Berth 3", "port": "Las Palmas"},
        "sensor": {
            "model": "synthetic IMU (mooredsim.campaign.sensor)",
            "position_ship_m": {"x": float(s["x"]), "y": float(s["y"]), "z": float(s["z"])},
            "sampling_rate_hz": float(fs),
            "gravity_compensated": not bool(sensor.get("gravity_leakage", SENSOR_DEFAULTS["gravity_leakage"])),
        },
        "time_zone": "Atlantic/Canary",
        "provenance": ("Synthetic prototype campaign made by mooredsim from a hidden truth "
                       "(campaign stage); not field data."),
    }
    if hp and "heave" in hp.get("channels", []):
        m["sensor"]["heave_highpass_corner_period_s"] = float(hp.get("corner_period_s", 25.0))
    return m


def synthesize_campaign(cfg: dict, truth: dict, hydro, folder, *, fmt: str = "netcdf") -> dict:
    """Run the truth for every selected hour, measure it, write the campaign folder.

    Parameters
    ----------
    cfg : validated configuration (the study case).
    truth : a truth mapping (:func:`load_truth`).
    hydro : the hydrodynamic database (xarray Dataset).
    folder : the campaign folder to write (``docs/measurements.md``).

    Returns a summary dict (hours, record length, sampling rate, per-channel standard
    deviations, hidden effects, run time).
    """
    from mooredsim.solver.run import run_case

    t0 = time.perf_counter()
    tcfg = truth_config(cfg, truth)
    hours = selected_hours(cfg)
    row = {"config_id": -1, **flatten_spec(truth["mooring"])}
    sensor_cfg = truth.get("sensor") or {}
    records, stds, failed = {}, {}, []
    for i, (_, hrow) in enumerate(hours.iterrows()):
        rec = hour_record(hrow)
        run = run_case(tcfg, hydro, rec["plan"], row, rec, int(rec["hour_index"]), int(truth["seed"]))
        if bool(run.attrs.get("failed", False)):
            failed.append(rec["hour_id"])
            raise RuntimeError(f"truth run of hour {rec['hour_id']} failed: {run.attrs.get('failure_reason')}")
        rng = np.random.Generator(np.random.PCG64(np.random.SeedSequence(
            [int(truth["seed"]), int(rec["hour_index"]), SENSOR_STREAM])))
        meas = imu_measure(run["motion"], (0.0, 0.0, 0.0), sensor_cfg, rng=rng,
                           acc_body=run["acceleration_sensor"], keep_sensor_rate=True)
        records[rec["hour_id"]] = meas
        stds[rec["hour_id"]] = {str(c): float(meas.sel(channel=c).std()) for c in meas["channel"].values}
        logger.info("truth hour %s (%d/%d): surge std %.3f m, sway std %.3f m", rec["hour_id"], i + 1,
                    len(hours), stds[rec["hour_id"]]["surge"], stds[rec["hour_id"]]["sway"])
    fs = 1.0 / float(np.diff(next(iter(records.values()))["time"].values[:2])[0])
    forcing_df = hours[[c for c in HOUR_COLUMNS if c in hours.columns]].copy()
    for c in HOUR_COLUMNS:
        if c not in forcing_df:
            forcing_df[c] = np.nan
    write_campaign(folder, _manifest(cfg, truth, fs), forcing_df[list(HOUR_COLUMNS)], records, fmt=fmt)
    return {
        "n_hours": len(records),
        "hours": list(records),
        "record_duration_s": float(truth["record_duration_s"]),
        "sampling_rate_hz": fs,
        "format": fmt,
        "channel_std": stds,
        "truth_effects": sorted(truth["effects"]),
        "run_time_s": time.perf_counter() - t0,
    }


def hidden_effect_skill(cfg: dict, truth: dict, hydro, measured: dict, hour_ids) -> dict:
    """How much the truth's hidden effects lower the skill, on the given hours.

    For each hour the truth's own mooring runs over the model seeds with (a) the model's
    physics (``simulation.effects``: the truth's effects but its hidden ones, with the
    model's settings) and (b) the model's physics plus the truth's hidden effects, both
    through the model's sensor chain (``campaign.sensor``), and both are scored against
    the measured record.  (b) is what a perfect calibration of the mooring could reach
    once the missing effect is added; (a) what it reaches without it.
    Returns per-hour joint BHA / nRMSE / CORR of (a) and (b), their means and the effects
    each variant ran with (``variants``).

    ``cfg`` is the model's configuration, its effects included: a configuration without
    any of the truth's effects (e.g. one whose ``simulation.effects`` was emptied) would
    score "without" against a model that has no physics at all, and is refused.
    """
    model_effects = sorted(cfg["simulation"].get("effects") or {})
    hidden = hidden_effects(cfg, truth)
    if not set(model_effects) & set(truth["effects"]):
        raise ValueError(f"hidden_effect_skill: the model's simulation.effects {model_effects} share no effect "
                         f"with the truth's {sorted(truth['effects'])}: pass the model configuration with its "
                         f"own effects, not the campaign's")
    from mooredsim.analysis.skill import score
    from mooredsim.solver.run import run_case

    from .chain import model_record

    hours = selected_hours(cfg).set_index("hour_id")
    row = {"config_id": -1, **flatten_spec(truth["mooring"])}
    with_cfg = copy.deepcopy(cfg)
    for name in hidden_effects(cfg, truth):
        with_cfg["simulation"]["effects"][name] = copy.deepcopy(truth["effects"][name])
    sensor = cfg.get("campaign", {}).get("sensor", {})
    out = {"hours": {}, "hidden_effects": hidden,
           "variants": {"without": model_effects, "with": sorted(with_cfg["simulation"]["effects"])}}
    for hid in hour_ids:
        rec = hour_record(hours.loc[hid].to_dict() | {"hour_id": hid})
        scores = {}
        for variant, c in (("without", cfg), ("with", with_cfg)):
            runs = [model_record(run_case(c, hydro, rec["plan"], row, rec, int(rec["hour_index"]), int(seed)), sensor)
                    for seed in c["simulation"]["seeds"]]
            model = xr.concat(runs, dim="seed")
            sc = score(model, measured[hid], cfg["analysis"])
            scores[variant] = {k: float(sc[k]) for k in ("bha_joint", "nrmse_joint", "corr_joint")}
        out["hours"][hid] = scores
        logger.info("hour %s: joint BHA without hidden effect %.3f, with %.3f", hid,
                    scores["without"]["bha_joint"], scores["with"]["bha_joint"])
    for variant in ("without", "with"):
        for k in ("bha_joint", "nrmse_joint", "corr_joint"):
            out[f"mean_{k}_{variant}"] = float(np.mean([h[variant][k] for h in out["hours"].values()]))
    return out


def synthesize_campaign_files(cfg: dict, truth_path, hydro_path, folder, summary_path) -> dict:
    """The ``campaign_synthesize`` rule: read the truth and the database, write the
    campaign folder and the synthesis summary (``summary_path``).  ``cfg`` needs no
    model effects: the truth runs with its own (:func:`truth_config`)."""
    from mooredsim.hydro.database import load_database
    from mooredsim.io.atomic import write_json

    truth = load_truth(truth_path)
    hydro = load_database(hydro_path)
    summary = synthesize_campaign(cfg, truth, hydro, folder)
    summary["truth_file"] = str(truth_path)
    write_json(summary, summary_path)
    return summary


def campaign_summary_file(cfg: dict, truth_path, hydro_path, folder, synthesis_json, summary_path) -> dict:
    """The ``campaign_summary`` rule: the synthesis summary plus the effects the model
    lacks (``hidden_effects``) and their cost in skill (``hidden_effect_skill``, the
    truth's mooring with the model's physics, without and with the hidden effects).

    ``cfg`` is the model's configuration with its ``simulation.effects``: this rule, not
    the synthesis, reruns when the model's effects change.
    """
    import json

    from mooredsim.hydro.database import load_database
    from mooredsim.io.atomic import write_json

    from .load import load_campaign

    summary = json.loads(Path(synthesis_json).read_text())
    truth = load_truth(truth_path)
    summary["hidden_effects"] = hidden_effects(cfg, truth)
    summary["model_effects"] = sorted(cfg["simulation"].get("effects") or {})
    if summary["hidden_effects"]:
        hydro = load_database(hydro_path)
        camp = load_campaign(folder, float(cfg["simulation"]["dt_s"]),
                             max_gap_s=float(cfg["campaign"].get("max_gap_s", 2.0)),
                             min_duration_s=float(cfg["campaign"].get("min_duration_s", 3000.0)))
        check_hours = cfg["campaign"].get("check_hours") or summary["hours"][:2]
        summary["hidden_effect_skill"] = hidden_effect_skill(cfg, truth, hydro, camp.records, check_hours)
    write_json(summary, summary_path)
    return summary
