"""Comparison scenarios of the paper's Fig. 8 and the optimum's validation runs.

Paper, Section 3.1 (Fig. 8), for events B (validation) and E (principal case):

0. **baseline** — the optimum configuration forced by the hour's partitioned
   (multimodal) spectra, as in the catalog;
1. **jonswap** — the optimum forced by "a theoretical JONSWAP spectrum from the typical
   aggregated parameters (Hm0, Tp, Dm, γ = 3.3 and σ_D = 20°)";
2. **elastic** — "an excessively elastic mooring configuration, with zero initial
   pretension and fender hysteresis values", forced by the same JONSWAP spectrum.

Aggregated parameters of an hour's partitions p (documented choice; the paper does not
define them further):

- ``Hm0 = √(Σ_p Hm0_p²)`` (total energy, m0 = Σ m0_p);
- ``Tp``: the peak period of the partition with the largest Hm0 (the total spectrum's
  peak for the well-separated partitions of Table 2);
- ``Dm``: the energy-weighted circular mean of the partitions' coming-from directions,
  ``atan2(Σ m0_p sin D_p, Σ m0_p cos D_p)`` (Kuik et al., 1988, mean direction).

σ_D = 20° is the circular spread ``spread_deg`` of :mod:`mooredsim.forcing.spreading`.
The elastic configuration is the optimum's catalog row with every ``*_pretension_kN``
and ``*_hysteresis_pct`` set to 0 (diameters, curves and Z positions kept).
"""

from __future__ import annotations

import copy
import logging
import math

import numpy as np
import pandas as pd
import xarray as xr

from mooredsim.catalog import jobs
from mooredsim.catalog.store import ChunkAccumulator, write_store
from mooredsim.io.logs import Progress, setup_logging

log = logging.getLogger("mooredsim.catalog")

SCENARIOS = {0: "baseline", 1: "jonswap", 2: "elastic"}
JONSWAP_GAMMA = 3.3  # paper, Section 3.1
JONSWAP_SPREAD_DEG = 20.0  # paper, Section 3.1 (σ_D)


class ScenarioError(ValueError):
    """An hour or configuration the scenarios cannot be built from (names it)."""


def aggregated_parameters(hour: dict) -> dict:
    """Aggregated ``hm0_m``, ``tp_s``, ``dm_deg`` of an hour's partitions (module doc)."""
    parts = hour.get("partitions") or []
    if not parts:
        raise ScenarioError(f"hour {hour.get('hour_id')!r} has no wave partition to aggregate")
    m0 = np.array([float(p["hm0_m"]) ** 2 / 16.0 for p in parts])
    d = np.deg2rad([float(p["dm_deg"]) for p in parts])
    hm0 = 4.0 * math.sqrt(m0.sum())
    main = int(np.argmax(m0))
    dm = math.degrees(math.atan2(float((m0 * np.sin(d)).sum()), float((m0 * np.cos(d)).sum()))) % 360.0
    return {"hm0_m": hm0, "tp_s": float(parts[main]["tp_s"]), "dm_deg": dm}


def jonswap_hour(hour: dict, gamma: float = JONSWAP_GAMMA, spread_deg: float = JONSWAP_SPREAD_DEG) -> dict:
    """The hour record with its partitions replaced by one JONSWAP of the aggregated
    parameters (wind, sea level and everything else kept)."""
    agg = aggregated_parameters(hour)
    out = copy.deepcopy(hour)
    out["partitions"] = [{"hm0_m": agg["hm0_m"], "tp_s": agg["tp_s"], "dm_deg": agg["dm_deg"],
                          "spread_deg": float(spread_deg), "gamma": float(gamma), "shape": "jonswap"}]
    for k in [k for k in out if "spectr" in k]:  # measured spectra, if any, no longer apply
        del out[k]
    return out


def elastic_row(row) -> dict:
    """The catalog row with zero pretension on every line and zero fender hysteresis."""
    r = dict(row)
    cols = [c for c in r if c.endswith("_pretension_kN") or c.endswith("_hysteresis_pct")]
    if not cols:
        raise ScenarioError("catalog row has no *_pretension_kN / *_hysteresis_pct column")
    for c in cols:
        r[c] = 0.0
    return r


def run_scenarios(cfg: dict, optimum_row: dict, hours: list[dict], hydro, *, seeds=None) -> xr.Dataset:
    """Run scenarios 0–2 (module doc) on ``hours``; a store Dataset whose ``config`` dim
    holds the scenario index (0, 1, 2), named by the ``scenario_name`` coordinate, so that
    the skill stage scores it like any catalog store.

    The forcing of each (hour, seed) is prepared once per forcing definition (partitioned
    and JONSWAP) and shared by the scenarios that use it.
    """
    from mooredsim.solver.run import prepare_forcing

    hydro = jobs._hydro(hydro)
    cog = jobs.cog_ship_frame(hydro)
    sensor_B = jobs.sensor_point(cfg, cog)
    seeds = [int(s) for s in (cfg["simulation"]["seeds"] if seeds is None else seeds)]
    base = dict(optimum_row)
    rows = {0: base, 1: base, 2: elastic_row(base)}
    for s, r in rows.items():
        r = dict(r)
        r["config_id"] = s  # scenario index in the store's config dim
        rows[s] = r
    plans = cfg["mooring"]["plans"]
    line_names = jobs._union(plans[str(h["plan"])] for h in hours)
    acc = None
    acfg, sensor = jobs.store_analysis_cfg(cfg["analysis"]), jobs.sensor_config(cfg)
    progress = Progress(len(hours) * len(seeds) * 3, "scenario runs", log)
    for hour in hours:
        systems = jobs.build_systems(cfg, [rows[0], rows[2]], hour, cog)
        jhour = jonswap_hour(hour)
        if acc is None:
            acc = ChunkAccumulator([0, 1, 2], hours, seeds, line_names, list(systems[0].fender_names))
        for seed in seeds:
            f_part = prepare_forcing(cfg, hydro, hour, int(hour["hour_index"]), seed)
            f_jons = prepare_forcing(cfg, hydro, jhour, int(hour["hour_index"]), seed)
            for s, forcing, system in ((0, f_part, systems[0]), (1, f_jons, systems[0]), (2, f_jons, systems[2])):
                run = jobs.run_one(forcing, system, sensor_B)
                if bool(run.attrs.get("failed", False)):
                    log.warning("scenario %s, hour %s, seed %d: run failed (%s)", SCENARIOS[s], hour["hour_id"],
                                seed, run.attrs.get("failure_reason", ""))
                acc.add(s, hour["hour_id"], seed, run, jobs.summarise_run(run, acfg, sensor))
                progress.step()
    if acc is None:
        raise ScenarioError("no hour to run the scenarios on")
    ds = acc.to_dataset({"optimum_config_id": int(optimum_row["config_id"])})
    ds = ds.assign_coords(scenario_name=("config", [SCENARIOS[int(s)] for s in ds["config"].values]))
    agg = [aggregated_parameters(h) for h in hours]
    ds = ds.assign_coords(
        jonswap_hm0_m=("hour", [a["hm0_m"] for a in agg], {"units": "m"}),
        jonswap_tp_s=("hour", [a["tp_s"] for a in agg], {"units": "s"}),
        jonswap_dm_deg=("hour", [a["dm_deg"] for a in agg], {"units": "deg", "convention": "nautical coming-from"}))
    return ds


def run_scenarios_to_store(cfg: dict, optimum_json, hours: list[dict], hydro_path, out_path, *,
                           log_path=None, version: str = "") -> None:
    """Workflow entry of ``validate_scenarios``: the optimum's row from ``optimum.json``
    (:func:`mooredsim.catalog.select.write_selection`), the scenario runs, one store whose
    ``config`` dim holds the scenario index (0 baseline, 1 jonswap, 2 elastic)."""
    import json

    setup_logging(log_path)
    opt = json.loads(open(optimum_json).read())
    row = opt.get("optimum_row")
    if not row or int(row.get("config_id", -1)) != int(opt["optimum_config_id"]):
        raise ScenarioError(f"{optimum_json}: no 'optimum_row' for the optimum configuration")
    ds = run_scenarios(cfg, row, hours, hydro_path)
    ds.attrs["version"] = version
    write_store(ds, out_path)


#: the paper's ranges for the optimum over the 32 hours (Section 3.1)
PAPER_RANGES = {"joint_bha": (0.62, 0.77), "joint_corr": (0.59, 0.69), "joint_nrmse": (0.23, 0.36)}
METRICS = ("joint_bha", "joint_corr", "joint_nrmse")


def optimum_scores(skill: xr.Dataset, scenario_scores: xr.Dataset, optimum_id: int,
                   validation_event: str) -> pd.DataFrame:
    """The optimum's joint scores per hour: the catalog's skill table on the
    calibration events, the baseline scenario (0) on the validation event (which the
    catalog does not run under ``protocol: paper``)."""
    rows = []
    if int(optimum_id) in set(int(c) for c in skill["config"].values):
        cat = skill.sel(config=int(optimum_id))
        for h, ev in zip(cat["hour"].values, cat["event"].values):
            if str(ev) == validation_event:
                continue
            c = cat.sel(hour=h)
            if np.isfinite(float(c["joint_bha"])):
                rows.append({"hour_id": str(h), "event": str(ev), "source": "catalog",
                             **{m: float(c[m]) for m in METRICS}})
    base = scenario_scores.sel(config=0)
    for h, ev in zip(base["hour"].values, base["event"].values):
        if str(ev) == validation_event:
            c = base.sel(hour=h)
            rows.append({"hour_id": str(h), "event": str(ev), "source": "scenario_baseline",
                         **{m: float(c[m]) for m in METRICS}})
    return pd.DataFrame(rows, columns=["hour_id", "event", "source", *METRICS])


def outstanding_hours(scenario_scores: xr.Dataset, validation_event: str) -> list[str]:
    """Hours of the validation event where the elastic mooring (scenario 2) beats the
    JONSWAP forcing (scenario 1) in joint BHA **and** joint CORR.

    The paper's Fig. 8 marks them with red filled symbols: "2 h of event B stand out
    …, in which its prediction, in terms of BHA and CORR (not so in nRMSE), is better
    than that from scenario 1" (Section 3.1).  An hour where either scenario has no
    score (all its runs failed) is not one.
    """
    sc = scenario_scores
    have = {int(c) for c in sc["config"].values}
    if not {1, 2} <= have:
        return []
    out = []
    for h, ev in zip(sc["hour"].values, sc["event"].values):
        if str(ev) != str(validation_event):
            continue
        one, two = sc.sel(config=1, hour=h), sc.sel(config=2, hour=h)
        b1, b2 = float(one["joint_bha"]), float(two["joint_bha"])
        c1, c2 = float(one["joint_corr"]), float(two["joint_corr"])
        if np.isfinite([b1, b2, c1, c2]).all() and b2 > b1 and c2 > c1:
            out.append(str(h))
    return out


def validation_summary(table: pd.DataFrame, scenario_scores: xr.Dataset, skill: xr.Dataset,
                       optimum_id: int, validation_event: str) -> dict:
    """Headline numbers of the validate stage (``results/summary/validate.json``)."""
    out: dict = {"optimum_config_id": int(optimum_id), "validation_event": validation_event,
                 "paper_ranges_optimum_all_hours": {k: list(v) for k, v in PAPER_RANGES.items()}}
    per_event = {}
    for ev, g in table.groupby("event"):
        ev = str(ev)
        per_event[str(ev)] = {f"{m}_{s}": float(getattr(g[m], s)()) for m in METRICS for s in ("min", "max")}
        per_event[str(ev)]["n_hours"] = int(len(g))
    out["optimum_per_event"] = per_event
    sc = scenario_scores
    scen = {}
    for ev in sorted({str(e) for e in sc["event"].values}):
        hours = [h for h, e in zip(sc["hour"].values, sc["event"].values) if str(e) == ev]
        block = {}
        b0 = sc.sel(config=0, hour=hours)
        ok0 = np.isfinite(b0["joint_bha"].values)
        base = {m: (float(np.mean(b0[m].values[ok0])) if ok0.any() else None) for m in METRICS}
        for s, name in SCENARIOS.items():
            block_s = sc.sel(config=s, hour=hours)
            scored = np.isfinite(block_s["joint_bha"].values)
            vals = {m: (float(np.mean(block_s[m].values[scored])) if scored.any() else None) for m in METRICS}
            vals["n_hours_scored"] = int(scored.sum())  # hours with at least one non-failed run
            vals["n_hours"] = len(hours)
            vals["nrmse_increase_pct"] = (100.0 * (vals["joint_nrmse"] / base["joint_nrmse"] - 1.0)
                                          if vals["joint_nrmse"] is not None and base["joint_nrmse"]
                                          and base["joint_nrmse"] > 0 else None)
            block[name] = vals
        scen[ev] = block
    out["scenarios_mean_per_event"] = scen
    stand_out = outstanding_hours(sc, validation_event)
    out["fig8_outstanding_hours"] = {"hours": stand_out, "n_hours": len(stand_out), "paper_n_hours": 2,
                                     "rule": "validation-event hours where scenario 2 (elastic) beats scenario 1 "
                                             "(JONSWAP) in joint BHA and joint CORR (red filled in Fig. 8)"}
    # consistency: where the catalog also ran the validation event (protocol full), the
    # baseline scenario must reproduce the catalog's scores exactly (same runs)
    if int(optimum_id) in set(int(c) for c in skill["config"].values):
        cat = skill.sel(config=int(optimum_id))
        hours = [h for h, e in zip(cat["hour"].values, cat["event"].values)
                 if str(e) == validation_event and np.isfinite(float(cat["joint_bha"].sel(hour=h)))]
        hours = [h for h in hours if h in set(sc["hour"].values)]
        if hours:
            diff = max(abs(float(cat["joint_bha"].sel(hour=h)) - float(sc["joint_bha"].sel(config=0, hour=h)))
                       for h in hours)
            out["baseline_vs_catalog_max_abs_diff_joint_bha"] = diff
    return out


def write_validation(skill_nc, scenario_nc, optimum_json, validation_event: str, *, fig7_path, fig8_path,
                     table_path, summary_path, log_path=None) -> None:
    """Workflow entry of ``validate_figures``: the optimum's table, Figs. 7–8, summary."""
    import json

    from mooredsim.catalog.skill import load_skill
    from mooredsim.io.atomic import write_csv, write_json
    from mooredsim.plots.catalog import fig7_figure, fig8_figure, save_figure

    logger = setup_logging(log_path)
    skill = load_skill(skill_nc)
    sc = load_skill(scenario_nc)
    opt = int(json.loads(open(optimum_json).read())["optimum_config_id"])
    table = optimum_scores(skill, sc, opt, validation_event)
    write_csv(table, table_path, float_format="%.6g")
    save_figure(fig7_figure(table, validation_event, opt), fig7_path)
    save_figure(fig8_figure(sc, SCENARIOS, highlight=outstanding_hours(sc, validation_event)), fig8_path)
    summ = validation_summary(table, sc, skill, opt, validation_event)
    logger.info("validation: %s", summ)
    write_json(summ, summary_path)
