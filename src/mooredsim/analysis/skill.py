"""Model–measurement skill of the paper (Section 2.3.2), from time series or summaries.

A **summary** (:func:`summarise`) is what a store keeps of one record instead of its time
series: the 27 binned PDFs of the zero up-crossing series (``pdf`` (series, bin),
``n_values`` (series)), the 9 Welch spectra (``spectrum`` (channel, f)), the PIANC
parameters (``A_s``, ``T_s``, ``A_max``, ``T_max`` per channel, :mod:`.stats`) and the
channel ``mean`` and ``std``.  A few kB per record, fixed size for given
``analysis`` settings (``pdf_n_bins``, ``segment_s``, ``f_max_hz``).

:func:`score_from_summaries` combines the summaries of the model seeds with the measured
summary: mean numerical PDF (mean over seeds, :func:`pdfs.mean_pdf`) and mean numerical
spectrum (mean over seeds) against the measured ones, giving

- ``bha`` (series): Bhattacharyya coefficient of each of the 27 series, ``bha_joint``
  (their mean, = the coefficient of the 27 concatenated PDFs weighted 1/27);
- ``rmse``, ``nrmse``, ``corr`` (channel) and ``nrmse_joint``, ``corr_joint`` — see
  :mod:`.spectra` for the exact definitions (x = model, y = measurement).

:func:`score` on the time series is exactly ``score_from_summaries`` of the per-seed
summaries (tested), so a catalog can store summaries only.
"""

from __future__ import annotations

import numpy as np
import xarray as xr

from mooredsim import versions
from mooredsim.analysis import pdfs, spectra, stats
from mooredsim.analysis.crossings import check_record, record_dt, wave_series
from mooredsim.conventions import CHANNEL_NAMES, CHANNEL_UNITS

#: Defaults equal to the paper's values (config ``analysis``, Section 2.3.2).
DEFAULT_ANALYSIS = {
    "bin_width_motion": 0.05,
    "bin_width_acc_ms2": 0.025,
    "bin_width_tzz_motion_s": 2.5,
    "bin_width_tzz_acc_s": 1.5,
    "f_max_hz": 0.33,
    "segment_s": 600.0,
    "pdf_n_bins": pdfs.DEFAULT_N_BINS,
}

SCORE_VARIABLES = ("bha", "bha_joint", "rmse", "nrmse", "nrmse_joint", "corr", "corr_joint")


REQUIRED_KEYS = ("bin_width_motion", "bin_width_acc_ms2", "bin_width_tzz_motion_s",
                 "bin_width_tzz_acc_s", "f_max_hz", "segment_s")


def check_analysis_cfg(analysis_cfg: dict) -> None:
    """Raise KeyError naming every missing key of the ``analysis`` config section."""
    missing = [k for k in REQUIRED_KEYS if k not in analysis_cfg]
    if missing:
        raise KeyError(f"analysis config lacks keys {missing} (have {sorted(analysis_cfg)})")


def summarise(record: xr.DataArray, analysis_cfg: dict) -> xr.Dataset:
    """Summary of one (channel, time) record (SI values; see the module docstring)."""
    check_analysis_cfg(analysis_cfg)
    check_record(record)
    if record.ndim != 2:
        raise ValueError(f"summarise takes one (channel, time) record; got dims {record.dims} "
                         "(use summarise_seeds for a seed dimension)")
    dt = record_dt(record)
    x = np.ascontiguousarray(record.values, dtype=np.float64)
    return summary_dataset(summary_arrays(x, dt, analysis_cfg), dt, x.shape[1], analysis_cfg)


def summary_dataset(arr: dict, dt: float, n_time: int, analysis_cfg: dict) -> xr.Dataset:
    """The summary Dataset of :func:`summarise` from the arrays of :func:`summary_arrays`
    of a record of ``n_time`` samples at step ``dt`` (s): the same variables, coordinates
    and attributes (``summarise(record) == summary_dataset(summary_arrays(...), …)``)."""
    widths, nb = pdfs.series_widths(analysis_cfg), pdfs.n_bins(analysis_cfg)
    data, coords = pdfs.pdf_parts(arr["pdf"], arr["n_values"], widths, nb)
    seg, fmax = float(analysis_cfg["segment_s"]), float(analysis_cfg["f_max_hz"])
    per_channel = "channel unit (channel_units)"
    coords.update({
        "channel": list(CHANNEL_NAMES), "channel_units": ("channel", list(CHANNEL_UNITS)),
        "f": ("f", arr["f"], {"units": "Hz"}),
        "spectrum_units": ("channel", [f"({u})2 Hz-1" for u in CHANNEL_UNITS]),
    })
    data.update({
        "spectrum": (("channel", "f"), arr["spectrum"], {"units": "channel unit squared per Hz (spectrum_units)",
                                                         "long_name": "one-sided Welch power spectral density"}),
        "A_s": ("channel", arr["A_s"], {"units": per_channel, "long_name": "significant amplitude (mean of highest third of A_ZP)"}),
        "T_s": ("channel", arr["T_s"], {"units": "s", "long_name": "mean T_ZZ of the highest third of A_ZP"}),
        "A_max": ("channel", arr["A_max"], {"units": per_channel, "long_name": "maximum amplitude from the mean position"}),
        "T_max": ("channel", arr["T_max"], {"units": "s", "long_name": "T_ZZ of the wave with the largest A_ZP"}),
        "mean": ("channel", arr["mean"], {"units": per_channel}),
        "std": ("channel", arr["std"], {"units": per_channel, "long_name": "standard deviation (ddof 0)"}),
        "n_waves": ("channel", arr["n_waves"], {"units": "1"}),
    })
    attrs = {
        "dt_s": dt, "duration_s": dt * n_time, "segment_s": seg, "f_max_hz": fmax,
        "pdf_n_bins": nb, "analysis_version": versions.ANALYSIS,
    }
    return xr.Dataset(data, coords=coords, attrs=attrs)


#: the data variables of a summary, in the order of :func:`summarise`
SUMMARY_VARIABLES = ("pdf", "n_values", "spectrum", "A_s", "T_s", "A_max", "T_max", "mean", "std", "n_waves")


def summary_arrays(x: np.ndarray, dt: float, analysis_cfg: dict) -> dict:
    """The numbers of :func:`summarise` as plain arrays, without the Dataset.

    ``x`` (channel, time) finite values in SI, channels in the order of
    :data:`mooredsim.conventions.CHANNEL_NAMES`, uniform step ``dt`` (s); no checks
    (:func:`summarise` checks the record).  Returns :data:`SUMMARY_VARIABLES` (numpy
    arrays, the same values :func:`summarise` wraps) and ``f`` (Hz).  The catalog
    jobs call it for every run once the layout of the summaries is known.
    """
    waves = wave_series(x, dt)
    widths, nb = pdfs.series_widths(analysis_cfg), pdfs.n_bins(analysis_cfg)
    values = [waves[p][c] for p in ("H_PP", "A_ZP", "T_ZZ") for c in range(len(CHANNEL_NAMES))]
    masses, counts = pdfs.histogram_masses(values, widths, nb)
    f, S = spectra.welch_spectra(x, dt, float(analysis_cfg["segment_s"]), float(analysis_cfg["f_max_hz"]))
    pianc = stats.pianc_from_waves(x, waves)
    return {"pdf": masses, "n_values": counts, "spectrum": S, "A_s": pianc["A_s"], "T_s": pianc["T_s"],
            "A_max": pianc["A_max"], "T_max": pianc["T_max"], "mean": np.asarray(waves["mean"]),
            "std": np.asarray(waves["std"]), "n_waves": np.array([w.size for w in waves["T_ZZ"]]), "f": f}


def summarise_seeds(model: xr.DataArray, analysis_cfg: dict) -> xr.Dataset:
    """Summaries of a model record (seed, channel, time), stacked along ``seed``."""
    if model.dims[0] != "seed" or model.ndim != 3:
        raise ValueError(f"model record dims are {model.dims}; expected ('seed', 'channel', 'time')")
    parts = [summarise(model.isel(seed=i, drop=True), analysis_cfg) for i in range(model.sizes["seed"])]
    seeds = model["seed"].values if "seed" in model.coords else np.arange(model.sizes["seed"])
    return stack_summaries(parts, seeds)


def stack_summaries(parts: list[xr.Dataset], seeds) -> xr.Dataset:
    """Concatenate per-seed summaries along a new ``seed`` dimension (equal settings checked)."""
    if not parts:
        raise ValueError("no model summaries to stack")
    ref = parts[0]
    for i, p in enumerate(parts[1:], start=1):
        _check_compatible(p, ref, f"seed summary {i}", "seed summary 0")
    ds = xr.concat(parts, dim="seed", coords="minimal", compat="override", join="override",
                   combine_attrs="drop_conflicts")
    return ds.assign_coords(seed=np.asarray(seeds))


def check_compatible_arrays(f_a, series_a, width_a, n_bins_a, f_b, series_b, width_b, n_bins_b,
                            name_a: str, name_b: str) -> None:
    """Raise ``ValueError`` naming ``name_a``/``name_b`` unless two sets of summaries can
    be compared: the same spectral frequencies ``f`` (Hz, to 1e-9 relative), the same
    ``series`` (both :data:`mooredsim.analysis.pdfs.SERIES`; ``None`` skips a side) and
    PDFs on the same bins (``n_bins``, ``bin_width`` to 1e-12 relative; ``None`` widths
    skip the width check).  The arrays are plain numpy, so a Dataset and a store read
    without xarray share one check."""
    fa, fb = np.asarray(f_a), np.asarray(f_b)
    if fa.shape != fb.shape or not np.allclose(fa, fb, rtol=1e-9, atol=0):
        raise ValueError(f"{name_a} and {name_b} have different spectral frequencies "
                         f"({fa.size} bins up to {fa[-1]:.4g} Hz vs {fb.size} up to {fb[-1]:.4g} Hz): "
                         "use the same analysis.segment_s and f_max_hz")
    for series, name in ((series_a, name_a), (series_b, name_b)):
        if series is not None and [str(v) for v in series] != list(pdfs.SERIES):
            raise ValueError(f"{name}: series are {[str(v) for v in series]}; expected {list(pdfs.SERIES)}")
    have_w = width_a is not None and width_b is not None
    wa = np.asarray(width_a) if have_w else np.zeros(1)
    wb = np.asarray(width_b) if have_w else np.zeros(1)
    same_n = n_bins_a == n_bins_b and wa.shape == wb.shape
    if not same_n or not np.allclose(wa, wb, rtol=1e-12):
        bad = "number of bins" if not same_n else f"bin width of {pdfs.SERIES[int(np.argmax(np.abs(wa - wb)))]}"
        raise ValueError(f"{name_a} and {name_b} PDFs are on different bins ({bad}): "
                         "use the same analysis bin widths and pdf_n_bins")


def _check_compatible(a: xr.Dataset, b: xr.Dataset, name_a: str, name_b: str) -> None:
    """:func:`check_compatible_arrays` of two summary Datasets."""
    def parts(ds):
        series = ds["series"].values if "series" in ds.coords else None
        width = ds["bin_width"].values if "bin_width" in ds.coords else None
        return ds["f"].values, series, width, ds.sizes["bin"]

    check_compatible_arrays(*parts(a), *parts(b), name_a, name_b)


def score_arrays(pdf_seed, n_seed, spec_seed, pdf_meas, n_meas, spec_meas, df: float) -> dict:
    """The score on plain arrays (the core of :func:`score_from_summaries`, no checks).

    ``pdf_seed`` (seed, series, bin), ``n_seed`` (seed, series), ``spec_seed``
    (seed, channel, f); ``pdf_meas`` (series, bin), ``n_meas`` (series), ``spec_meas``
    (channel, f); ``df`` the frequency step (Hz).  Returns a dict of
    :data:`SCORE_VARIABLES` (numpy arrays / floats).
    """
    p_mean, _ = pdfs.mean_pdf(pdf_seed, n_seed)
    bha = pdfs.bhattacharyya(p_mean, pdf_meas, n_meas)
    out = spectra.spectral_skill(spec_seed.mean(axis=0), spec_meas, df)
    out["bha"] = bha
    out["bha_joint"] = pdfs.joint_bhattacharyya(bha)
    return out


def score_from_summaries(model_summaries: xr.Dataset, measured_summary: xr.Dataset) -> xr.Dataset:
    """Skill of the model (summaries with a ``seed`` dim, or one summary) against the
    measured summary; variables :data:`SCORE_VARIABLES` (see the module docstring)."""
    m = model_summaries if "seed" in model_summaries.dims else model_summaries.expand_dims("seed")
    _check_compatible(m, measured_summary, "model summaries", "measured summary")
    for name, ds, extra in (("model summaries", m, ("seed",)), ("measured summary", measured_summary, ())):
        for var, dims in (("pdf", ("series", "bin")), ("n_values", ("series",)), ("spectrum", ("channel", "f"))):
            if var not in ds or set(ds[var].dims) != set(extra + dims):
                got = ds[var].dims if var in ds else "missing"
                raise ValueError(f"{name}: variable {var!r} has dims {got}; expected {extra + dims}")
    f = measured_summary["f"].values
    sc = score_arrays(m["pdf"].transpose("seed", "series", "bin").values,
                      m["n_values"].transpose("seed", "series").values,
                      m["spectrum"].transpose("seed", "channel", "f").values,
                      measured_summary["pdf"].transpose("series", "bin").values,
                      measured_summary["n_values"].values,
                      measured_summary["spectrum"].transpose("channel", "f").values,
                      float(f[1] - f[0]))
    bha, sk = sc["bha"], sc
    ds = xr.Dataset(
        {
            "bha": ("series", bha, {"units": "1", "long_name": "Bhattacharyya coefficient of the binned PDFs"}),
            "bha_joint": ((), sc["bha_joint"], {"units": "1", "long_name": "mean of the defined per-series BHA"}),
            "rmse": ("channel", sk["rmse"], {"units": "spectrum units (spectrum_units)", "long_name": "RMSE of the Welch spectra"}),
            "nrmse": ("channel", sk["nrmse"], {"units": "Hz-1", "long_name": "RMSE of the unit-area spectra"}),
            "nrmse_joint": ((), sk["nrmse_joint"], {"units": "Hz-1"}),
            "corr": ("channel", sk["corr"], {"units": "1", "long_name": "bisector CORR, x = model, y = measurement"}),
            "corr_joint": ((), sk["corr_joint"], {"units": "1", "long_name": "bisector CORR of the 9 spectra scaled by the measured areas"}),
            "n_seeds": ((), int(m.sizes["seed"])),
        },
        coords={"series": list(pdfs.SERIES), "channel": list(CHANNEL_NAMES),
                "parameter": ("series", [s.split(":")[0] for s in pdfs.SERIES]),
                "series_channel": ("series", [s.split(":")[1] for s in pdfs.SERIES]),
                "spectrum_units": ("channel", [f"({u})2 Hz-1" for u in CHANNEL_UNITS])},
        attrs={"convention": "CORR with x = model (mean over seeds), y = measurement; "
                             "spectra f <= f_max_hz; BHA on fixed bins",
               "f_max_hz": float(measured_summary.attrs.get("f_max_hz", f[-1])), "analysis_version": versions.ANALYSIS})
    return ds


def score(model: xr.DataArray, measured: xr.DataArray, analysis_cfg: dict) -> xr.Dataset:
    """Skill of model runs (seed, channel, time) against a measured (channel, time) record.

    Identical to ``score_from_summaries(summarise_seeds(model), summarise(measured))``.
    A model without a ``seed`` dimension is taken as one seed.
    """
    if "seed" not in model.dims:
        model = model.expand_dims(seed=[0])
    return score_from_summaries(summarise_seeds(model, analysis_cfg), summarise(measured, analysis_cfg))


def score_table(scores: xr.Dataset, noise: xr.Dataset | None = None):
    """Score Dataset (and optional noise floor, :func:`noise.noise_floor`) as a long
    pandas table: columns metric, item, value (and noise_mean, noise_std)."""
    import pandas as pd

    rows = []
    for name in SCORE_VARIABLES:
        da = scores[name]
        items = [("joint", da.values.item())] if da.ndim == 0 else \
            list(zip([str(v) for v in da[da.dims[0]].values], da.values.tolist()))
        for item, value in items:
            row = {"metric": name, "item": item, "value": value}
            if noise is not None:
                nm, ns = noise[f"{name}_mean"], noise[f"{name}_std"]
                row["noise_mean"] = nm.values.item() if nm.ndim == 0 else float(nm.sel({nm.dims[0]: item}))
                row["noise_std"] = ns.values.item() if ns.ndim == 0 else float(ns.sel({ns.dims[0]: item}))
            rows.append(row)
    return pd.DataFrame(rows)
