"""Noise floor of every skill metric, from the seed-to-seed spread of the model.

A perfect model still scores BHA < 1, nRMSE > 0 and CORR < 1 against a measurement,
because the measurement is one finite realisation of a random sea: two independent 1-h
realisations of the same sea give BHA ≈ 0.995 / 0.988 / 0.982 / 0.970 for 10 / 20 / 30 /
50 occupied bins (project notes, ``diagnosis.md``).  A metric is only meaningful beside
that floor.

Leave-one-seed-out estimate: each seed ``s`` in turn plays the measurement and the mean of
the *other* seeds plays the model, scored exactly as :func:`skill.score_from_summaries`
scores the real comparison (mean numerical PDF and spectrum against one record).  With
``duration_s`` (e.g. the measured record's 3600 s) the left-out seed is cut into
non-overlapping pieces of that duration, each a pseudo-measurement, so the floor has
the measurement's sampling noise and more samples (3 seeds × 3 h → 9 comparisons).  The
floor of metric ``m`` is reported as ``m_mean`` and ``m_std`` (sample standard
deviation, ddof = 1) over the comparisons, with ``n_comparisons``.  It needs ≥ 2 seeds.
"""

from __future__ import annotations

import warnings

import numpy as np
import xarray as xr

from mooredsim.analysis import skill


def floor_stats(scores: list[dict]) -> dict:
    """Mean and std (ddof = 1) over comparisons of score dicts (name → array):
    ``{"<name>_mean": array, "<name>_std": array}`` for :data:`skill.SCORE_VARIABLES`
    (NaN items skipped; std NaN for one comparison)."""
    n = len(scores)
    out = {}
    for name in skill.SCORE_VARIABLES:
        v = np.stack([np.asarray(s[name], dtype=float) for s in scores])
        with warnings.catch_warnings():  # an all-NaN item (no measured wave) stays NaN
            warnings.simplefilter("ignore", RuntimeWarning)
            out[f"{name}_mean"] = np.nanmean(v, axis=0)
            out[f"{name}_std"] = np.nanstd(v, axis=0, ddof=1) if n > 1 else np.full(v.shape[1:], np.nan)
    return out


def _floor(scores: list[dict], ref: xr.Dataset) -> xr.Dataset:
    """:func:`floor_stats` of score dicts, laid out as the score Dataset ``ref``."""
    stats = floor_stats(scores)
    data = {}
    for name in skill.SCORE_VARIABLES:
        dims = ref[name].dims
        data[f"{name}_mean"] = (dims, stats[f"{name}_mean"], dict(ref[name].attrs, long_name=f"noise floor of {name}: mean over leave-one-seed-out comparisons"))
        data[f"{name}_std"] = (dims, stats[f"{name}_std"], dict(ref[name].attrs, long_name=f"noise floor of {name}: standard deviation (ddof=1)"))
    out = xr.Dataset(data, coords={k: v for k, v in ref.coords.items()})
    out["n_comparisons"] = ((), len(scores))
    return out


def _leave_one_out(P: np.ndarray, C: np.ndarray, S: np.ndarray, df: float) -> list[dict]:
    # C-ordered copies (no-ops for C-ordered input): numpy's sums follow the memory
    # layout, so the floor of the same numbers must not depend on how the caller sliced
    # them (a loaded zarr store's arrays are not C-ordered)
    P, C, S = np.ascontiguousarray(P), np.ascontiguousarray(C), np.ascontiguousarray(S)
    n = P.shape[0]
    if n < 2:
        raise ValueError("the noise floor needs model summaries with at least 2 seeds")
    scores = []
    for s in range(n):
        k = [i for i in range(n) if i != s]
        scores.append(skill.score_arrays(P[k], C[k], S[k], P[s], C[s], S[s], float(df)))
    return scores


def floor_arrays(P: np.ndarray, C: np.ndarray, S: np.ndarray, df: float) -> dict:
    """The leave-one-seed-out floor on plain arrays: ``P`` (seed, series, bin) PDFs,
    ``C`` (seed, series) counts, ``S`` (seed, channel, f) spectra, ``df`` (Hz); each seed
    in turn the measurement, the others' mean the model (:func:`skill.score_arrays`),
    summarised by :func:`floor_stats`.  The numbers of
    :func:`noise_floor_from_summaries` (which wraps them), without its Datasets."""
    return floor_stats(_leave_one_out(P, C, S, df))


def noise_floor_from_summaries(model_summaries: xr.Dataset) -> xr.Dataset:
    """Leave-one-seed-out floor from per-seed summaries (seed, …), whole seeds as pseudo-measurements."""
    if "seed" not in model_summaries.dims or model_summaries.sizes["seed"] < 2:
        raise ValueError("the noise floor needs model summaries with at least 2 seeds")
    ref = skill.score_from_summaries(model_summaries.isel(seed=[1]), model_summaries.isel(seed=0, drop=True))
    P = model_summaries["pdf"].transpose("seed", "series", "bin").values
    C = model_summaries["n_values"].transpose("seed", "series").values
    S = model_summaries["spectrum"].transpose("seed", "channel", "f").values
    f = model_summaries["f"].values
    return _floor(_leave_one_out(P, C, S, float(f[1] - f[0])), ref)


def noise_floor(model: xr.DataArray, analysis_cfg: dict, duration_s: float | None = None,
                model_summaries: xr.Dataset | None = None) -> xr.Dataset:
    """Leave-one-seed-out floor of the metrics for a model record (seed, channel, time).

    Parameters
    ----------
    model : DataArray (seed, channel, time), SI.
    analysis_cfg : the ``analysis`` configuration section.
    duration_s : length (s) of each pseudo-measurement cut from the left-out seed
        (non-overlapping pieces from the start); None = the whole seed.
    model_summaries : the per-seed summaries if already computed (saves time).
    """
    if model.dims != ("seed", "channel", "time"):
        raise ValueError(f"model record dims are {model.dims}; expected ('seed', 'channel', 'time')")
    n = model.sizes["seed"]
    if n < 2:
        raise ValueError(f"the noise floor needs at least 2 seeds; the model record has {n}")
    if model_summaries is None:
        model_summaries = skill.summarise_seeds(model, analysis_cfg)
    if duration_s is None:
        return noise_floor_from_summaries(model_summaries)
    dt = float(model["time"].values[1] - model["time"].values[0])
    n_piece = int(round(duration_s / dt))
    if n_piece < 3 or n_piece > model.sizes["time"]:
        raise ValueError(f"noise-floor duration_s = {duration_s} s must be between 3 dt and the "
                         f"model record length {model.sizes['time'] * dt:.1f} s")
    scores = []
    for s in range(n):
        others = model_summaries.isel(seed=[k for k in range(n) if k != s])
        for start in range(0, model.sizes["time"] - n_piece + 1, n_piece):
            piece = model.isel(seed=s, time=slice(start, start + n_piece), drop=True)
            sc = skill.score_from_summaries(others, skill.summarise(piece, analysis_cfg))
            scores.append({name: sc[name].values for name in skill.SCORE_VARIABLES})
    return _floor(scores, sc)


def with_noise_floor(scores: xr.Dataset, floor: xr.Dataset) -> xr.Dataset:
    """The score Dataset with each metric's floor beside it (``<metric>_noise_mean/_std``)."""
    out = scores.copy()
    for name in skill.SCORE_VARIABLES:
        out[f"{name}_noise_mean"] = floor[f"{name}_mean"]
        out[f"{name}_noise_std"] = floor[f"{name}_std"]
    return out
