"""``mooredsim compare``: model runs against a measured record — scores, noise floor, figures.

    mooredsim compare --measured FILE.nc|FILE.csv --model RUN1.nc [RUN2.nc …] --out DIR
                      [--config config/config.yaml [overlay.yaml …]] [--base-dir DIR]
                      [--sampling-rate-hz FS] [--label TEXT] [--no-figures]
    mooredsim compare --manifest hours.csv --out DIR [...]     (an event or the campaign)

The numbers are those of the workflow's skill stage for the same pair
(:mod:`mooredsim.catalog.skill`), by the same functions:

- the measured file is a motion file of the campaign format (``docs/measurements.md``),
  read and processed by :func:`mooredsim.campaign.load.read_motion_file` as the
  campaign loader processes it: the time axis is the file's ``time_s`` (never an
  assumed rate), checked against ``--sampling-rate-hz`` (the manifest's
  ``sensor.sampling_rate_hz``) when given; gaps interpolated or split by
  ``campaign.max_gap_s``; resampled (anti-aliasing FIR) to the step of the model runs;
  a record with long gaps is analysed on its longest gap-free segment;
- each ``--model`` file is one run (one seed) as the solver writes it (``motion``
  (time, dof), ``acceleration_sensor`` (time, axis), a ``time`` coordinate in s), seen
  through the deterministic sensor chain ``campaign.sensor`` and summarised as a
  catalog job does (:func:`mooredsim.catalog.jobs.summarise_run_arrays`);
- the scores are :func:`mooredsim.catalog.skill.score_pair` (band cut at
  ``analysis.f_max_hz``, model summaries at the store's precision).

The settings (``analysis``, ``campaign.sensor``, ``campaign.max_gap_s``,
``campaign.min_duration_s``) come from ``--config`` (validated, merged in order, as
the workflow's ``--configfile``), else from the schema's defaults (``campaign.sensor``
empty: the sensor model's defaults, :data:`mooredsim.campaign.sensor.SENSOR_DEFAULTS`).
Writes into DIR:

- ``scores.csv``: metric, item, value, noise_mean, noise_std (noise columns empty with
  one run) — the table of :func:`mooredsim.analysis.skill.score_table`;
- ``scores.nc``: the score Dataset with each metric's noise floor beside it;
- ``summaries_model.nc``, ``summary_measured.nc``: the summaries the scores come from
  (cut at ``f_max_hz``);
- ``spectra.png``, ``pdfs.png``, ``joint_measured.png``, ``joint_model.png`` (unless
  ``--no-figures``).
With ``--manifest`` (columns hour_id, measured, model; one row per run) each hour goes
to ``DIR/<hour_id>/`` and ``DIR/scores_by_hour.csv``, ``DIR/scores_summary.csv``
aggregate them (:func:`run_compare_hours`).
The noise floor is the leave-one-seed-out spread of the runs (through the same sensor
chain), each pseudo-measurement cut to the measured duration when the runs are longer
(:mod:`.noise`).
"""

from __future__ import annotations

import argparse
import logging
import sys
from pathlib import Path

import numpy as np
import xarray as xr

from mooredsim.analysis import noise, skill, stats
from mooredsim.io.atomic import write_csv, write_netcdf

log = logging.getLogger("mooredsim.compare")


class CompareError(ValueError):
    """Input ``mooredsim compare`` cannot use (names the file and what is wrong)."""


def compare_settings(config_paths=None, base_dir=None) -> dict:
    """The settings of a comparison: ``analysis`` (the config section), ``sensor``
    (``campaign.sensor``), ``max_gap_s``, ``min_duration_s`` and ``source`` (where they
    come from).  ``config_paths``: configuration files merged in order and validated
    (:func:`mooredsim.config.load_config`, table paths relative to ``base_dir``); None:
    the schema's defaults (:func:`mooredsim.config.validate.fill_defaults`)."""
    from mooredsim.config.validate import fill_defaults, load_config

    if config_paths:
        paths = [config_paths] if isinstance(config_paths, (str, Path)) else list(config_paths)
        cfg = load_config(*paths, base_dir=base_dir)
        source = " + ".join(str(p) for p in paths)
    else:
        cfg = fill_defaults({"analysis": {}, "campaign": {"source": "synthetic"}})
        source = "the schema's defaults"
    camp = cfg["campaign"]
    return {"analysis": dict(cfg["analysis"]), "sensor": camp.get("sensor"),
            "max_gap_s": float(camp["max_gap_s"]), "min_duration_s": float(camp["min_duration_s"]),
            "source": source}


def read_run(path) -> xr.Dataset:
    """A model run file (the solver's Dataset), loaded, with its time axis checked.

    The file must hold ``motion`` and ``acceleration_sensor`` and a ``time`` coordinate
    in s, uniform (:func:`mooredsim.analysis.crossings.record_dt`) and consistent with
    the ``dt_s`` attribute when there is one; a run the solver flagged ``failed`` is
    refused.  Errors name the file."""
    from mooredsim.analysis.crossings import record_dt

    path = Path(path)
    if not path.is_file():
        raise CompareError(f"model run file {path} does not exist")
    try:
        with xr.open_dataset(path) as ds:
            ds = ds.load()
    except (OSError, ValueError) as err:
        raise CompareError(f"model run file {path}: cannot be read as netCDF: {err}") from None
    missing = [v for v in ("motion", "acceleration_sensor") if v not in ds]
    if missing:
        raise CompareError(f"model run file {path}: lacks {missing} (has {sorted(ds.data_vars)}); "
                           "give a run written by `mooredsim simulate` or `mooredsim regenerate`")
    if "time" not in ds.coords or "time" not in ds.indexes:
        raise CompareError(f"model run file {path}: no 'time' coordinate (s): its time axis is unknown")
    unit = ds["time"].attrs.get("units")
    if unit is not None and str(unit).strip() not in ("s", "second", "seconds"):
        raise CompareError(f"model run file {path}: time in {unit!r}; expected s")
    try:
        dt = record_dt(ds)
    except ValueError as err:
        raise CompareError(f"model run file {path}: {err}") from None
    stated = ds.attrs.get("dt_s")
    if stated is not None and abs(float(stated) - dt) > 1e-6 * dt:
        raise CompareError(f"model run file {path}: the time coordinate's step {dt:g} s disagrees with "
                           f"its attribute dt_s = {float(stated):g} s")
    flag = ds.attrs.get("failed", False)
    if isinstance(flag, str):  # netCDF has no boolean attributes: written as text
        if flag.strip().lower() not in ("true", "false", "1", "0", ""):
            raise CompareError(f"model run file {path}: attribute failed = {flag!r} is not a boolean")
        flag = flag.strip().lower() in ("true", "1")
    ds.attrs["failed"] = bool(np.asarray(flag).item())
    if ds.attrs["failed"]:
        raise CompareError(f"model run file {path}: the solver flagged this run failed "
                           f"({ds.attrs.get('failure_reason', '')}); it has no record to compare")
    for name in ("dof", "axis"):
        if name not in ds.indexes:
            raise CompareError(f"model run file {path}: no {name!r} coordinate (labels of "
                               f"{'motion' if name == 'dof' else 'acceleration_sensor'})")
    return ds


def run_step(runs: dict) -> float:
    """The common time step (s) of the model runs (``path → Dataset``); runs with
    different steps are refused, naming them."""
    from mooredsim.analysis.crossings import record_dt

    steps = {str(p): record_dt(r) for p, r in runs.items()}
    ref = next(iter(steps.values()))
    odd = {p: d for p, d in steps.items() if abs(d - ref) > 1e-9 * ref}
    if odd:
        raise CompareError(f"model runs have different time steps (s): {steps}")
    return ref


def read_measured(path, dt_s: float, settings: dict, sampling_rate_hz: float | None = None) -> xr.DataArray:
    """The measured record of a motion file as the skill stage analyses it: read and
    resampled to ``dt_s`` by :func:`mooredsim.campaign.load.read_motion_file` (loader
    limits ``settings["max_gap_s"]``, ``settings["min_duration_s"]``), the longest
    gap-free segment when it has long gaps.  Warnings are logged; errors raise
    :class:`~mooredsim.campaign.format.CampaignError` naming the file."""
    from mooredsim.campaign.load import read_motion_file
    from mooredsim.catalog.skill import longest_gap_free

    record, segments, problems = read_motion_file(path, dt_s, sampling_rate_hz=sampling_rate_hz,
                                                  max_gap_s=settings["max_gap_s"],
                                                  min_duration_s=settings["min_duration_s"])
    for p in problems:
        log.warning("%s", p)
    return longest_gap_free(record, segments, str(path))


def compare_pair(measured_path, run_paths, settings: dict, sampling_rate_hz: float | None = None) -> dict:
    """Everything a comparison computes, by the skill stage's functions.

    Returns a dict: ``scores`` (:func:`mooredsim.catalog.skill.score_pair`),
    ``model_summaries`` (seed, …) and ``measured_summary`` (store settings, uncut),
    ``measured`` (the analysed measured record, on the runs' step) and ``models`` (the
    runs' records through the sensor chain), ``dt_s``.
    """
    from mooredsim.analysis.records import make_record
    from mooredsim.analysis.skill import stack_summaries, summary_dataset
    from mooredsim.catalog.jobs import SensorChain, store_analysis_cfg, summarise_run_arrays
    from mooredsim.catalog.skill import measured_summary, score_pair

    if not Path(measured_path).is_file():
        raise CompareError(f"measured file {measured_path} does not exist")
    run_paths = [Path(p) for p in run_paths]
    if not run_paths:
        raise CompareError("compare needs at least one model run (--model RUN.nc …)")
    runs = {p: read_run(p) for p in run_paths}
    dt = run_step(runs)
    measured = read_measured(measured_path, dt, settings, sampling_rate_hz)
    acfg = settings["analysis"]
    skill.check_analysis_cfg(acfg)
    store_cfg = store_analysis_cfg(acfg)
    chain = SensorChain(settings["sensor"])
    parts, models = [], []
    for p, run in runs.items():
        # the catalog job's path: the sensor chain, then the summary arrays
        arr = summarise_run_arrays(run, store_cfg, chain=chain)
        parts.append(summary_dataset(arr, chain.record_dt(run), int(run.sizes["time"]), store_cfg))
        models.append(make_record(chain.values(run), run["time"].values, name=p.name))
    model_sum = stack_summaries(parts, np.arange(len(parts)))
    meas_sum = measured_summary(measured, acfg)
    return {"scores": score_pair(model_sum, meas_sum, acfg), "model_summaries": model_sum,
            "measured_summary": meas_sum, "measured": measured, "models": models, "dt_s": dt}


def run_compare(measured_path, run_paths, out_dir: str | Path, settings: dict, label: str = "",
                figures: bool = True, sampling_rate_hz: float | None = None) -> xr.Dataset:
    """Score the model runs (files, one seed each) against the measured motion file
    (:func:`compare_pair`) and write the outputs listed in the module docstring into
    ``out_dir``.  ``settings``: :func:`compare_settings`.

    Returns the score Dataset (with ``<metric>_noise_mean/_std`` when ≥ 2 runs).
    """
    from mooredsim.catalog.skill import cut_band

    res = compare_pair(measured_path, run_paths, settings, sampling_rate_hz)
    acfg = settings["analysis"]
    fmax = float(acfg["f_max_hz"])
    scores, measured, runs = res["scores"], res["measured"], res["models"]
    model_sum, meas_sum = cut_band(res["model_summaries"], fmax), cut_band(res["measured_summary"], fmax)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    floor = None
    if len(runs) >= 2:
        n = min(r.sizes["time"] for r in runs)
        stacked = xr.concat([r.isel(time=slice(0, n)).assign_coords(time=runs[0]["time"].values[:n]) for r in runs],
                            dim="seed").assign_coords(seed=np.arange(len(runs)))
        duration = measured.sizes["time"] * res["dt_s"]
        piece = duration if duration < n * res["dt_s"] else None
        floor = noise.noise_floor(stacked, acfg, duration_s=piece)
        scores = noise.with_noise_floor(scores, floor)
    write_csv(skill.score_table(scores, floor), out / "scores.csv")
    write_netcdf(scores, out / "scores.nc")
    write_netcdf(model_sum, out / "summaries_model.nc")
    write_netcdf(meas_sum, out / "summary_measured.nc")
    if not figures:
        return scores
    from mooredsim.plots import compare as plots

    plots.plot_spectra(model_sum, meas_sum, out / "spectra.png", scores=scores, title=label)
    plots.plot_pdfs(model_sum, meas_sum, out / "pdfs.png", scores=scores, title=label)
    dofs = ("surge", "sway", "heave", "roll", "pitch", "yaw")
    plots.plot_joint(stats.joint_amplitude_period(measured, acfg, channels=dofs),
                     stats.pianc_parameters(measured), out / "joint_measured.png", title=f"{label} measured")
    plots.plot_joint(stats.joint_amplitude_period(runs[0], acfg, channels=dofs),
                     stats.pianc_parameters(runs[0]), out / "joint_model.png", title=f"{label} model, first run")
    return scores


def run_compare_hours(hours: dict, out_dir: str | Path, settings: dict, label: str = "",
                      figures: bool = True, sampling_rate_hz: float | None = None):
    """Compare several hours (an event or the campaign): ``hours`` maps hour id →
    ``(measured motion file, [model run files])``.

    Each hour is compared by :func:`run_compare` into ``out_dir/<hour id>/``; then
    ``out_dir/scores_by_hour.csv`` (the hours' score tables with an ``hour_id`` column)
    and ``out_dir/scores_summary.csv`` (per joint metric: mean, std (ddof 1), min, max
    over the hours, and the mean noise floor) are written.  Returns the two tables.
    """
    import pandas as pd

    if not hours:
        raise CompareError("compare needs at least one hour")
    out = Path(out_dir)
    tables = []
    for hid, (meas, runs) in hours.items():
        run_compare(meas, runs, out / str(hid), settings, label=f"{label} {hid}".strip(), figures=figures,
                    sampling_rate_hz=sampling_rate_hz)
        t = pd.read_csv(out / str(hid) / "scores.csv")
        t.insert(0, "hour_id", str(hid))
        tables.append(t)
    by_hour = pd.concat(tables, ignore_index=True)
    rows = []
    for metric in ("bha_joint", "nrmse_joint", "corr_joint"):
        v = by_hour[by_hour.metric == metric]
        rows.append({"metric": metric, "n_hours": len(v), "mean": v.value.mean(),
                     "std": v.value.std(ddof=1) if len(v) > 1 else float("nan"),
                     "min": v.value.min(), "max": v.value.max(),
                     "noise_mean": v["noise_mean"].mean() if "noise_mean" in v else float("nan")})
    summary = pd.DataFrame(rows)
    write_csv(by_hour, out / "scores_by_hour.csv")
    write_csv(summary, out / "scores_summary.csv")
    return by_hour, summary


def read_manifest(path: str | Path) -> dict:
    """Hours of a comparison manifest CSV with columns ``hour_id, measured, model``: one
    row per model run; the measured file is repeated on the rows of its hour.  Relative
    paths are taken from the manifest's folder.  Returns hour id → (measured path,
    [run paths])."""
    import pandas as pd

    path = Path(path)
    if not path.is_file():
        raise CompareError(f"manifest {path} does not exist")
    df = pd.read_csv(path, dtype=str)
    missing = [c for c in ("hour_id", "measured", "model") if c not in df.columns]
    if missing:
        raise CompareError(f"manifest {path}: missing columns {missing}")
    hours = {}
    for hid, g in df.groupby("hour_id", sort=False):
        meas = g["measured"].unique()
        if len(meas) != 1:
            raise CompareError(f"manifest {path}: hour {hid!r} names {len(meas)} measured files {list(meas)}")
        hours[hid] = (path.parent / meas[0], [path.parent / m for m in g["model"]])
    return hours


def main(argv: list[str] | None = None) -> int:
    from mooredsim.campaign.format import CampaignError
    from mooredsim.catalog.skill import SkillError
    from mooredsim.config import ConfigError

    parser = argparse.ArgumentParser(prog="mooredsim compare", description=__doc__.split("\n")[0])
    src = parser.add_mutually_exclusive_group(required=True)
    src.add_argument("--measured", help="measured motion file (.nc or .csv, campaign format) of one hour")
    src.add_argument("--manifest", help="CSV (hour_id, measured, model) for an event or the campaign")
    parser.add_argument("--model", nargs="+", help="model run netCDF files of the hour, one per seed")
    parser.add_argument("--out", required=True, help="output directory")
    parser.add_argument("--config", nargs="+", default=None,
                        help="configuration files merged in order, as the workflow's --configfile: their "
                             "analysis section, campaign.sensor and campaign.max_gap_s / min_duration_s are "
                             "used (default: the schema's defaults)")
    parser.add_argument("--base-dir", default=None,
                        help="workflow directory the config's table paths are relative to (default: .)")
    parser.add_argument("--sampling-rate-hz", type=float, default=None,
                        help="the stated sampling rate of the measured files (the campaign manifest's "
                             "sensor.sampling_rate_hz); a time axis that disagrees is refused")
    parser.add_argument("--label", default="", help="title of the figures")
    parser.add_argument("--no-figures", action="store_true", help="write the tables only")
    args = parser.parse_args(argv)
    if args.measured and not args.model:
        parser.error("--measured needs --model RUN.nc [RUN.nc ...]")
    if not logging.getLogger().handlers:
        logging.basicConfig(level=logging.WARNING, format="%(levelname)s: %(message)s", stream=sys.stderr)
    try:
        settings = compare_settings(args.config, base_dir=args.base_dir)
        print(f"settings from {settings['source']}", file=sys.stderr)
        if args.manifest:
            _, summary = run_compare_hours(read_manifest(args.manifest), args.out, settings, label=args.label,
                                           figures=not args.no_figures, sampling_rate_hz=args.sampling_rate_hz)
            print(summary.to_string(index=False))
            return 0
        scores = run_compare(args.measured, args.model, args.out, settings, label=args.label,
                             figures=not args.no_figures, sampling_rate_hz=args.sampling_rate_hz)
    except CampaignError as err:
        print(f"mooredsim compare: {err}", file=sys.stderr)
        return 1
    except (CompareError, SkillError, ConfigError, KeyError) as err:
        print(f"mooredsim compare: {err}", file=sys.stderr)
        return 1
    print(f"joint BHA = {float(scores['bha_joint']):.4f}  joint nRMSE = {float(scores['nrmse_joint']):.4f}  "
          f"joint CORR = {float(scores['corr_joint']):.4f}  → {args.out}")
    return 0
