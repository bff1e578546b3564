"""Skill tables of the catalog: every stored (configuration, hour) against the measurements.

For each hour of the campaign the measured record is summarised once
(:func:`measured_summaries`, the same :func:`mooredsim.analysis.skill.summarise` and
settings as the stores).  For each configuration and hour the stored per-seed summaries
are scored with :func:`mooredsim.analysis.skill.score_from_summaries` — the paper's
Section 2.3.2: mean numerical PDF and spectrum over the seeds against the measured
ones — giving

- ``joint_bha`` (config, hour): the joint Bhattacharyya coefficient of the 27 PDFs;
- ``joint_nrmse`` (config, hour) in 1/Hz: RMSE of the 9 unit-area spectra concatenated;
- ``joint_corr`` (config, hour): the bisector CORR of Mazzaretto et al. (2022) of the
  9 spectra concatenated (x = model, y = measurement);
- per-series ``bha`` (config, hour, series) and per-channel ``nrmse``, ``corr``
  (config, hour, channel);
- ``n_seeds`` (config, hour): the number of non-failed seeds scored; 0 (and NaN scores)
  when every seed failed or the pair was not simulated (``protocol: paper``).

Spectra in the stores reach :data:`mooredsim.catalog.store.STORE_F_MAX_HZ`; both model
and measured spectra are cut here at ``analysis.f_max_hz`` (0.33 Hz in the paper: "spectral
values above 0.33 Hz have been disregarded").

Noise floor: per hour, :func:`mooredsim.analysis.noise.noise_floor_from_summaries`
(leave-one-seed-out: one seed plays the measurement, the mean of the others the model)
on up to ``n_noise`` configurations spread evenly over the stored ones; reported as the
mean and standard deviation of the per-configuration floors.  It says which score
differences are sampling noise.
"""

from __future__ import annotations

import logging
from pathlib import Path

import numpy as np
import pandas as pd
import xarray as xr

from mooredsim.catalog.store import STORE_F_MAX_HZ, open_store
from mooredsim.io.atomic import write_csv, write_json, write_netcdf
from mooredsim.io.logs import Progress, setup_logging

log = logging.getLogger("mooredsim.catalog")

JOINT = {"joint_bha": "bha_joint", "joint_nrmse": "nrmse_joint", "joint_corr": "corr_joint"}
SUMMARY_VARS = ("pdf", "n_values", "spectrum")
#: the layout of the store variables the stage reads (docs/catalog.md, store layout)
STORE_DIMS = {"pdf": ("config", "hour", "seed", "series", "bin"), "n_values": ("config", "hour", "seed", "series"),
              "spectrum": ("config", "hour", "seed", "channel", "f"), "failed": ("config", "hour", "seed")}


class SkillError(ValueError):
    """Stores and measured summaries that cannot be compared (names the hour/key)."""


def cut_band(summary: xr.Dataset, f_max_hz: float) -> xr.Dataset:
    """Keep the spectral bins ``f ≤ f_max_hz`` of a summary (model or measured)."""
    f = summary["f"].values
    if f_max_hz > STORE_F_MAX_HZ:
        raise SkillError(f"analysis.f_max_hz = {f_max_hz} Hz exceeds the stored band ({STORE_F_MAX_HZ} Hz)")
    return summary.isel(f=np.nonzero(f <= f_max_hz + 1e-12)[0])


def measured_summaries(records: dict, hours: pd.DataFrame, analysis_cfg: dict) -> xr.Dataset:
    """Summaries of the measured records of the hours in ``hours``, stacked on ``hour``.

    ``records`` maps hour id → DataArray (channel, time) in SI (a campaign's records);
    ``hours`` is the hourly table (columns ``hour_id``, ``event``, ``plan``).  Summaries
    are computed with the store settings (:func:`mooredsim.catalog.jobs.store_analysis_cfg`).
    Hours of the table without a record raise, naming them.
    """
    missing = [h for h in hours["hour_id"] if h not in records]
    if missing:
        raise SkillError(f"the campaign has no measured record for hours {missing}")
    parts = [measured_summary(records[h], analysis_cfg) for h in hours["hour_id"]]
    ds = xr.concat(parts, dim="hour", coords="minimal", compat="override", join="override",
                   combine_attrs="drop_conflicts")
    return ds.assign_coords(hour=("hour", hours["hour_id"].astype(str).to_numpy()),
                            event=("hour", hours["event"].astype(str).to_numpy()),
                            plan=("hour", hours["plan"].astype(str).to_numpy()))


def measured_summary(record: xr.DataArray, analysis_cfg: dict) -> xr.Dataset:
    """The summary of one measured record (channel, time; SI, on the model step) as the
    skill stage makes it: :func:`mooredsim.analysis.skill.summarise` with the store
    settings (:func:`mooredsim.catalog.jobs.store_analysis_cfg`: spectra up to
    :data:`~mooredsim.catalog.store.STORE_F_MAX_HZ`, cut at ``analysis.f_max_hz`` when
    scored)."""
    from mooredsim.analysis.skill import summarise
    from mooredsim.catalog.jobs import store_analysis_cfg

    return summarise(record, store_analysis_cfg(analysis_cfg))


def longest_gap_free(record: xr.DataArray, segments, name: str) -> xr.DataArray:
    """The part of a loaded record to analyse: the whole record when gap-free, else its
    longest gap-free segment (the loader splits records at gaps > ``max_gap_s``);
    ``name`` (the hour or the file) is named in the warning and the error."""
    if np.isfinite(record.values).all():
        return record
    segs = list(segments or [])
    if not segs:
        raise SkillError(f"{name}: the measured record has gaps and no gap-free segment")
    best = max(segs, key=lambda s: s.sizes["time"])
    log.warning("%s: record has gaps; analysing its longest gap-free segment (%.0f s)", name,
                best.sizes["time"] * float(best["time"].values[1] - best["time"].values[0]))
    return best


def usable_record(campaign, hour_id: str) -> xr.DataArray:
    """The record of an hour to analyse (:func:`longest_gap_free` of the campaign's record)."""
    return longest_gap_free(campaign.records[hour_id], campaign.segments.get(hour_id), f"hour {hour_id!r}")


def at_store_precision(summaries: xr.Dataset) -> xr.Dataset:
    """Model summaries as the skill stage reads them from a catalog store: the
    floating-point variables rounded to the store's float32
    (:class:`mooredsim.catalog.store.ChunkAccumulator`) and read back as float64."""
    out = summaries.copy()
    for name, var in summaries.data_vars.items():
        if np.issubdtype(var.dtype, np.floating):
            out[name] = var.astype(np.float32).astype(np.float64)
    return out


def score_pair(model_summaries: xr.Dataset, measured: xr.Dataset, analysis_cfg: dict) -> xr.Dataset:
    """The skill stage's score of one (configuration, hour) cell, as a score Dataset
    (:func:`mooredsim.analysis.skill.score_from_summaries`' variables).

    ``model_summaries``: the per-seed summaries of the runs (``seed`` dim), computed as a
    catalog job computes them (:func:`mooredsim.catalog.jobs.summarise_run`: the runs
    through the deterministic sensor chain, store settings); ``measured``: the hour's
    :func:`measured_summary`.  Both are cut at ``analysis.f_max_hz`` (:func:`cut_band`),
    the model's held at the store's precision (:func:`at_store_precision`), then
    scored by the same analysis functions as :func:`score_stores`' cells
    (:func:`score_arrays`; the catalog's fast :func:`score_cells` equals it).  So
    ``mooredsim compare`` of a run and a measured file gives the skill table's numbers.
    """
    from mooredsim.analysis.skill import score_from_summaries

    fmax = float(analysis_cfg["f_max_hz"])
    model = at_store_precision(cut_band(model_summaries, fmax))
    meas = cut_band(measured, fmax)
    return score_from_summaries(model, meas)


def write_measured_summaries(campaign_folder, dt_s: float, analysis_cfg: dict, out_path,
                             *, max_gap_s: float, min_duration_s: float, log_path=None) -> None:
    """Workflow entry: load the campaign folder (loader limits ``campaign.max_gap_s``,
    ``campaign.min_duration_s``) and write its per-hour summaries (netCDF)."""
    from mooredsim.campaign import load_campaign

    setup_logging(log_path)
    camp = load_campaign(campaign_folder, dt_s, max_gap_s=float(max_gap_s), min_duration_s=float(min_duration_s))
    for p in camp.problems:
        log.warning("campaign: %s", p)
    records = {str(h): usable_record(camp, str(h)) for h in camp.forcing["hour_id"]}
    ds = measured_summaries(records, camp.forcing, analysis_cfg)
    write_netcdf(ds, out_path)


def _empty_scores(config_ids, hour_ids, series, channels) -> dict[str, np.ndarray]:
    nc, nh = len(config_ids), len(hour_ids)
    return {
        "joint_bha": np.full((nc, nh), np.nan), "joint_nrmse": np.full((nc, nh), np.nan),
        "joint_corr": np.full((nc, nh), np.nan), "n_seeds": np.zeros((nc, nh), dtype=np.int64),
        "bha": np.full((nc, nh, len(series)), np.nan),
        "nrmse": np.full((nc, nh, len(channels)), np.nan),
        "corr": np.full((nc, nh, len(channels)), np.nan),
    }


def score_arrays(pdf, n_values, spectrum, q, q_n, y, df: float) -> dict:
    """Scores of one (configuration, hour) from plain arrays, exactly as
    :func:`mooredsim.analysis.skill.score_from_summaries` forms them (same analysis
    functions, without building Datasets): ``pdf`` (seed, series, bin), ``n_values``
    (seed, series), ``spectrum`` (seed, channel, f) of the model; ``q``, ``q_n``, ``y``
    the measured ones; ``df`` (Hz) the spectral step."""
    from mooredsim.analysis import pdfs, spectra

    p_mean, _ = pdfs.mean_pdf(pdf, n_values)
    bha = pdfs.bhattacharyya(p_mean, q, q_n)
    sk = spectra.spectral_skill(spectrum.mean(axis=0), y, df)
    return {"bha": bha, "joint_bha": pdfs.joint_bhattacharyya(bha), "nrmse": sk["nrmse"],
            "joint_nrmse": sk["nrmse_joint"], "corr": sk["corr"], "joint_corr": sk["corr_joint"]}


def _check_against_reference(fast: dict, ref: xr.Dataset, path, cid, hour, tol: float = 1e-6) -> None:
    for k, v in JOINT.items():
        a, b = float(fast[k]), float(ref[v])
        if not (np.isclose(a, b, rtol=tol, atol=tol) or (np.isnan(a) and np.isnan(b))):
            raise SkillError(f"store {path}, configuration {cid}, hour {hour}: {k} = {a} differs from "
                             f"mooredsim.analysis.skill.score_from_summaries ({b})")


def score_cells(pdf, n_values, spectrum, q, q_n, y, df: float) -> dict:
    """:func:`score_arrays` for a stack of cells: the same operations on arrays with one
    leading cell axis (``pdf`` (cell, seed, series, bin), ``n_values`` (cell, seed,
    series), ``spectrum`` (cell, seed, channel, f); the measured ``q`` (cell, series,
    bin), ``q_n`` (cell, series), ``y`` (cell, channel, f)), every cell with the same
    number of seeds.

    Every reduction runs over the same axis, in the same order, as in the one-cell
    functions (sums over bins and frequencies along the contiguous last axis, where
    numpy's pairwise summation is per row; means over seeds element by element; the
    joint metrics over each cell's 9 × n_f values, C-ordered), so each cell's numbers
    equal :func:`score_arrays`' to the last bit (tested on the study case's stores).
    """
    has = (n_values > 0).astype(float)  # (cell, seed, series)
    n_has = has.sum(axis=1)
    summed = np.einsum("cks,cksb->csb", has, pdf)
    p_mean = np.divide(summed, n_has[..., None], out=np.zeros_like(summed), where=n_has[..., None] > 0)
    bha = np.where(q_n == 0, np.nan, np.sqrt(p_mean * q).sum(axis=-1))
    # numpy.nanmean's operations (NaN replaced by 0, summed, divided by the count)
    defined = ~np.isnan(bha)
    n_def = defined.sum(axis=-1)
    with np.errstate(invalid="ignore", divide="ignore"):
        joint_bha = np.where(n_def > 0, np.where(defined, bha, 0.0).sum(axis=-1) / n_def, np.nan)
    x = spectrum.mean(axis=1)  # (cell, channel, f)
    area_x = x.sum(axis=-1, keepdims=True) * df
    area_y = y.sum(axis=-1, keepdims=True) * df
    xu = np.divide(x, area_x, out=np.zeros_like(x), where=area_x > 0)
    yu = np.divide(y, area_y, out=np.zeros_like(y), where=area_y > 0)
    safe = np.where(area_y > 0, area_y, 1.0)
    xs, ys = x / safe, y / safe
    n = x.shape[0]

    def corr(a, b):
        bbar = b.mean(axis=-1, keepdims=True)
        num = ((a - bbar) ** 2).sum(axis=-1)
        den = ((b - a) ** 2).sum(axis=-1) + num
        return np.sqrt(np.divide(num, den, out=np.full(num.shape, np.nan), where=den > 0))

    return {"bha": bha, "joint_bha": joint_bha,
            "nrmse": np.sqrt(((xu - yu) ** 2).mean(axis=-1)),
            "joint_nrmse": np.sqrt(((xu.reshape(n, -1) - yu.reshape(n, -1)) ** 2).mean(axis=-1)),
            "corr": corr(x, y), "joint_corr": corr(xs.reshape(n, -1), ys.reshape(n, -1))}


def _check_store_compatible(path, f, series, bin_width, n_bins, meas: xr.Dataset) -> None:
    """A store's spectral frequencies and PDF bins are the measured summaries'
    (:func:`mooredsim.analysis.skill.check_compatible_arrays`, the check of
    ``score_from_summaries``, on the arrays read without xarray)."""
    from mooredsim.analysis.skill import check_compatible_arrays

    try:
        check_compatible_arrays(f, series, bin_width, n_bins, meas["f"].values, meas["series"].values,
                                meas["bin_width"].values, meas.sizes["bin"], f"store {path}", "the measured summaries")
    except ValueError as err:
        raise SkillError(str(err)) from None


def score_stores(store_paths, measured: xr.Dataset, analysis_cfg: dict, *, n_noise: int = 8):
    """Score every (configuration, hour) of the stores against ``measured``.

    Returns ``(skill, noise)``: the skill Dataset (module docstring), over the union of
    the stores' configurations and the measured hours, and the per-hour noise floor
    Dataset (``<metric>_noise_mean``, ``<metric>_noise_std`` over ``hour``).

    Each store is read with zarr directly (:func:`mooredsim.catalog.store.
    read_store_arrays`) and its cells whose seeds all ran are scored together
    (:func:`score_cells`, per hour); a cell with a failed seed is scored alone on its
    good seeds (:func:`score_arrays`).  The first cell of the first store is also scored
    by the analysis package's own :func:`mooredsim.analysis.skill.score_from_summaries`
    on the store opened by xarray, and must agree.
    """
    from mooredsim.analysis.noise import floor_arrays
    from mooredsim.analysis.skill import score_from_summaries
    from mooredsim.catalog.store import read_store_arrays

    fmax = float(analysis_cfg["f_max_hz"])
    meas = cut_band(measured, fmax)
    hour_ids = [str(h) for h in meas["hour"].values]
    store_paths = list(store_paths)
    heads = [read_store_arrays(p, ("config", "hour"))[0] for p in store_paths]
    config_ids = sorted({int(c) for head in heads for c in head["config"]})
    if not config_ids:
        raise SkillError("the catalog stores hold no configuration")
    series = meas["series"].values
    channels = meas["channel"].values
    out = _empty_scores(config_ids, hour_ids, series, channels)
    ci = {c: i for i, c in enumerate(config_ids)}
    hi = {h: i for i, h in enumerate(hour_ids)}
    # the measured summaries per hour, once: (hour, series, bin), (hour, series),
    # (hour, channel, f), C-ordered (numpy's sums follow the memory layout; the band
    # cut leaves the netCDF's spectra strided)
    m_pdf = np.ascontiguousarray(meas["pdf"].transpose("hour", "series", "bin").values)
    m_n = np.ascontiguousarray(meas["n_values"].transpose("hour", "series").values)
    m_spec = np.ascontiguousarray(meas["spectrum"].transpose("hour", "channel", "f").values)
    f_meas = meas["f"].values
    df = float(f_meas[1] - f_meas[0])
    noise_cells: dict[str, list] = {h: [] for h in hour_ids}
    progress = Progress(sum(len(h["config"]) * len(h["hour"]) for h in heads), "skill", log)
    names = ("config", "hour", "f", "series", "bin_width", "failed") + SUMMARY_VARS
    noise_every = max(1, len(config_ids) // n_noise) if n_noise > 0 else 0  # 0: no noise floor
    checked = False
    for path, head in zip(store_paths, heads):
        if len(head["config"]) == 0:
            continue
        arrays, dims, attrs = read_store_arrays(path, names)
        for name, want in STORE_DIMS.items():
            if dims[name] != want:
                raise SkillError(f"store {path}: variable {name!r} has dims {dims[name]}; expected {want}")
        store_hours = [str(h) for h in arrays["hour"]]
        n_here = len(arrays["config"]) * len(store_hours)
        if not int(attrs.get("has_summaries", 1)):
            log.warning("store %s: every run failed; no summaries", path)
            progress.step(n_here)
            continue
        unknown = [h for h in store_hours if h not in hi]
        if unknown:
            raise SkillError(f"store {path}: hours {unknown} have no measured summary")
        band = np.nonzero(arrays["f"] <= fmax + 1e-12)[0]
        f_store = arrays["f"][band]
        _check_store_compatible(path, f_store, arrays["series"], arrays["bin_width"], arrays["pdf"].shape[-1], meas)
        pdf32 = arrays["pdf"]
        spec32 = np.ascontiguousarray(arrays["spectrum"][..., band])
        nval = arrays["n_values"]
        pdf = pdf32.astype(np.float64)
        spec = spec32.astype(np.float64)
        df_store = float(f_store[1] - f_store[0])
        failed = arrays["failed"]
        cids = [int(c) for c in arrays["config"]]
        rows = np.array([ci[c] for c in cids])
        for jh, h in enumerate(store_hours):
            j = hi[h]
            q, qn, y = m_pdf[j], m_n[j], m_spec[j]
            full = ~failed[:, jh].any(axis=-1)  # configurations whose seeds all ran
            if full.any():
                k = np.nonzero(full)[0]
                nk = k.size
                sc = score_cells(pdf[k, jh], nval[k, jh], spec[k, jh], np.broadcast_to(q, (nk,) + q.shape),
                                 np.broadcast_to(qn, (nk,) + qn.shape), np.broadcast_to(y, (nk,) + y.shape), df)
                out["n_seeds"][rows[k], j] = failed.shape[2]
                for key in ("joint_bha", "joint_nrmse", "joint_corr", "bha", "nrmse", "corr"):
                    out[key][rows[k], j] = sc[key]
            for ic in np.nonzero(~full)[0]:
                ok = ~failed[ic, jh]
                if not ok.any():
                    continue
                sc = score_arrays(pdf[ic, jh, ok], nval[ic, jh, ok], spec[ic, jh, ok], q, qn, y, df)
                out["n_seeds"][rows[ic], j] = int(ok.sum())
                for key in ("joint_bha", "joint_nrmse", "joint_corr", "bha", "nrmse", "corr"):
                    out[key][rows[ic], j] = sc[key]
            for ic, cid in enumerate(cids):
                ok = ~failed[ic, jh]
                if noise_every and int(ok.sum()) >= 2 and ci[cid] % noise_every == 0:
                    # noise_floor_from_summaries' numbers, on the store's own (float32) arrays
                    noise_cells[h].append(floor_arrays(pdf32[ic, jh, ok], nval[ic, jh, ok],
                                                       spec32[ic, jh, ok], df_store))
            progress.step(len(cids))
        if not checked:
            # one cell through the analysis package's own scorer on the xarray-opened
            # store: the fast path must agree
            ic, jh = next(((a, b) for b in range(len(store_hours)) for a in range(len(cids))
                           if (~failed[a, b]).any()), (None, None))
            if ic is not None:
                ok = np.nonzero(~failed[ic, jh])[0]
                model = cut_band(open_store(path, dask=False)[list(SUMMARY_VARS)].isel(config=ic, hour=jh, seed=ok),
                                 fmax).load()
                fast = {k: out[k][rows[ic], hi[store_hours[jh]]] for k in JOINT}
                _check_against_reference(fast, score_from_summaries(model, meas.sel(hour=store_hours[jh])),
                                         path, cids[ic], store_hours[jh])
                checked = True
    dims2 = ("config", "hour")
    coords = {"config": np.asarray(config_ids, dtype=np.int64), "hour": hour_ids,
              "event": ("hour", meas["event"].values.astype(str)),
              "plan": ("hour", meas["plan"].values.astype(str)),
              "series": series, "channel": channels}
    skill = xr.Dataset({
        "joint_bha": (dims2, out["joint_bha"], {"units": "1", "long_name": "joint BHA of the 27 PDFs"}),
        "joint_nrmse": (dims2, out["joint_nrmse"], {"units": "Hz-1", "long_name": "joint nRMSE of the 9 unit-area spectra"}),
        "joint_corr": (dims2, out["joint_corr"], {"units": "1", "long_name": "joint bisector CORR (x = model)"}),
        "n_seeds": (dims2, out["n_seeds"], {"units": "1", "long_name": "non-failed seeds scored"}),
        "bha": (dims2 + ("series",), out["bha"], {"units": "1"}),
        "nrmse": (dims2 + ("channel",), out["nrmse"], {"units": "Hz-1"}),
        "corr": (dims2 + ("channel",), out["corr"], {"units": "1"}),
    }, coords=coords, attrs={"f_max_hz": fmax, "convention": "x = model (mean over seeds), y = measurement"})
    noise = noise_by_hour(noise_cells, hour_ids)
    return skill, noise


def noise_by_hour(cells: dict, hour_ids) -> xr.Dataset:
    """Mean and std over configurations of the per-hour leave-one-seed-out floors."""
    data = {f"{k}_noise_{s}": np.full(len(hour_ids), np.nan) for k in JOINT for s in ("mean", "std")}
    n_cfg = np.zeros(len(hour_ids), dtype=np.int64)
    for j, h in enumerate(hour_ids):
        floors = cells.get(h, [])
        n_cfg[j] = len(floors)
        if not floors:
            continue
        for k, v in JOINT.items():
            means = np.array([float(f[f"{v}_mean"]) for f in floors])
            stds = np.array([float(f[f"{v}_std"]) for f in floors])
            data[f"{k}_noise_mean"][j] = np.nanmean(means)
            # total spread: within-configuration std pooled with the spread of the means
            data[f"{k}_noise_std"][j] = float(np.sqrt(np.nanmean(stds ** 2) + np.nanvar(means)))
    ds = xr.Dataset({k: ("hour", v, {"units": "Hz-1" if "nrmse" in k else "1"}) for k, v in data.items()},
                    coords={"hour": list(hour_ids)})
    ds["n_configs_noise"] = ("hour", n_cfg, {"units": "1"})
    return ds


def skill_frame(skill: xr.Dataset) -> pd.DataFrame:
    """The skill table a person reads: one row per (configuration, hour)."""
    base = skill[["joint_bha", "joint_nrmse", "joint_corr", "n_seeds"]].to_dataframe().reset_index()
    base = base.rename(columns={"config": "config_id", "hour": "hour_id"})
    for var in ("nrmse", "corr"):
        wide = skill[var].to_dataframe(name=var).reset_index().pivot_table(
            index=["config", "hour"], columns="channel", values=var, dropna=False)
        wide.columns = [f"{var}_{c}" for c in wide.columns]
        wide = wide.reset_index().rename(columns={"config": "config_id", "hour": "hour_id"})
        base = base.merge(wide, on=["config_id", "hour_id"], how="left")
    return base


def skill_summary(skill: xr.Dataset, noise: xr.Dataset) -> dict:
    """Headline numbers for ``results/summary/skill.json``."""
    jb = skill["joint_bha"].values
    fin = np.isfinite(jb)
    out = {
        "n_configs": int(skill.sizes["config"]), "n_hours": int(skill.sizes["hour"]),
        "n_cells_scored": int(fin.sum()),
        "n_cells_unscored": int((~fin).sum()),
        "f_max_hz": float(skill.attrs["f_max_hz"]),
    }
    for k in JOINT:
        v = skill[k].values[fin]
        out[f"{k}_min"] = float(v.min()) if v.size else None
        out[f"{k}_median"] = float(np.median(v)) if v.size else None
        out[f"{k}_max"] = float(v.max()) if v.size else None
        nm = noise[f"{k}_noise_mean"].values
        out[f"{k}_noise_floor_mean"] = float(np.nanmean(nm)) if np.isfinite(nm).any() else None
    return out


def build_skill_tables(store_paths, measured_path, analysis_cfg: dict, out_nc, out_csv,
                       out_noise_csv, *, summary_path=None, log_path=None, n_noise: int = 8) -> None:
    """Workflow entry of the ``skill`` rules: score the stores and write the tables."""
    setup_logging(log_path)
    measured = xr.load_dataset(measured_path)
    skill, noise = score_stores(list(store_paths), measured, analysis_cfg, n_noise=n_noise)
    write_netcdf(xr.merge([skill, noise]), out_nc)
    write_csv(skill_frame(skill), out_csv, float_format="%.6g")
    write_csv(noise.to_dataframe().reset_index().rename(columns={"hour": "hour_id"}), out_noise_csv,
              float_format="%.6g")
    if summary_path:
        write_json(skill_summary(skill, noise), summary_path)


def load_skill(paths) -> xr.Dataset:
    """Open one or several skill netCDF files and combine them (configs × hours).

    Several files (one per protocol phase) are combined cell by cell: a cell scored in
    one file and NaN in the other takes the scored value.
    """
    paths = [paths] if isinstance(paths, (str, Path)) else list(paths)
    out = None
    for p in paths:
        ds = xr.load_dataset(p)
        out = ds if out is None else out.combine_first(ds)
    return out


def write_skill_summary_json(skill_nc, out_path, *, log_path=None) -> None:
    """Headline numbers of a skill netCDF (``results/summary/skill.json``)."""
    setup_logging(log_path)
    ds = load_skill(skill_nc)
    write_json(skill_summary(ds, ds), out_path)
