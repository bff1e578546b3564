"""Where the model fails: features, the seed-to-seed noise floor and the residual map.

Features
--------
Each record (DataArray ``(channel, time)``, SI, channels
:data:`mooredsim.conventions.CHANNEL_NAMES`) is reduced to a vector of *features*:

* ``<channel>|<band>``: the natural log of the channel's energy (variance, in the
  channel's unit squared) in each diagnosis band of :mod:`mooredsim.diagnosis.bands`,
  from the Welch spectrum of :mod:`mooredsim.analysis.spectra` (same segment for
  model and measurement, Section 2.3.2.2 of the paper).  Logs make a missing effect
  multiplicative and the noise homoscedastic: the log of a band energy estimated with
  ν degrees of freedom has a variance ≈ 2/ν whatever the energy (Bendat & Piersol,
  *Random data*, 4th ed., §8.5.4).
* targeted features for pairs of effects the energies confuse:
  ``envelope|coherence`` — the squared-envelope coherence of the wave-frequency vertical
  acceleration with the low-frequency surge and sway (high for slow drift and bound
  long waves, whose forces are the square of the wave envelope; near zero for free long
  waves and gusts, Pinkster 1980); ``sway_yaw|coherence`` — low-frequency sway–yaw
  coherence (wind acts on the lateral windage with a lever arm); ``surge|stick`` — the
  log ratio of the time the (full-band) surge velocity spends near zero to the Gaussian
  value (stick–slip friction holds the ship still, van der Molen et al. 2016).  Coherences enter as
  ``atanh(√γ²)`` (Fisher's transform, variance ≈ 1/(2 n_seg)).

Noise floor and residual
------------------------
With model features ``F[seed, hour, feature]`` from ``n_s`` seeds (common random numbers
across candidates) and measured ``m[hour, feature]``:

* the noise scale σ_f is the seed-to-seed standard deviation pooled over hours,
  ``σ_f² = mean_h var_s F`` (ddof = 1), floored at :data:`SIGMA_FLOOR`;
* the residual in noise-floor units is ``z = (m − mean_s F) / (σ_f √(1 + 1/n_s))`` —
  a measurement is one more realisation, so under "model right" z has unit variance;
* the null residuals (what z looks like when the model is right) are the
  leave-one-seed-out residuals ``(F_j − mean_{s≠j} F) / (σ_{f,−j} √(1 + 1/(n_s − 1)))``,
  cross-validated: σ_{f,−j} is estimated without seed j, as for a measurement.
"""

from __future__ import annotations

import numpy as np
import xarray as xr
from scipy import signal

from mooredsim.conventions import CHANNEL_NAMES

from .bands import Band

#: smallest noise scale of a feature (natural-log units, i.e. 2 % in energy): a
#: deterministic feature (e.g. a band with no random forcing) would otherwise give
#: infinite z for round-off differences.
SIGMA_FLOOR = 0.02
#: energy floor relative to the record's total energy in the analysis range: a band
#: with no energy at all (e.g. a disabled channel) gets log(floor) instead of −∞.
ENERGY_FLOOR = 1e-10
TARGETED = ("envelope|coherence", "sway_yaw|coherence", "surge|stick")
#: bands below the wave-frequency range (their upper edge splits low from wave frequency)
LOW_FREQUENCY_BANDS = ("infragravity", "moored_natural", "long_wave")


class ResidualError(ValueError):
    """Inputs that cannot be compared (mismatched features, hours or seeds)."""


def feature_names(bands: list[Band], *, targeted: bool = True) -> list[str]:
    names = [f"{c}|{b.name}" for c in CHANNEL_NAMES for b in bands]
    return names + (list(TARGETED) if targeted else [])


def feature_coords(names) -> dict:
    """Non-index coordinates ``channel`` and ``band`` along ``feature``."""
    ch, bd = zip(*[n.split("|", 1) for n in names]) if len(names) else ((), ())
    return {"feature": list(names), "feature_channel": ("feature", list(ch)),
            "feature_band": ("feature", list(bd))}


def log_band_energies(energy: xr.DataArray) -> xr.DataArray:
    """Natural log of band energies ``(…, channel, band)`` as features ``(…, feature)``.

    ``energy`` is in each channel's unit squared.  Energies at or below zero are
    floored at :data:`ENERGY_FLOOR` times the channel's total over the bands.
    """
    if "channel" not in energy.dims or "band" not in energy.dims:
        raise ResidualError(f"band energies need dims (channel, band), got {energy.dims}")
    e = energy.astype(float)
    total = e.sum("band")
    floor = xr.where(total > 0, total * ENERGY_FLOOR, np.finfo(float).tiny)
    e = xr.where(e > floor, e, floor)
    e = e.reset_coords(drop=True)
    lead = [d for d in e.dims if d not in ("channel", "band")]
    e = e.transpose(*lead, "channel", "band")
    names = [f"{c}|{b}" for c in e["channel"].values for b in e["band"].values]
    vals = np.log(e.values).reshape(e.shape[:-2] + (len(names),))
    out = xr.DataArray(vals, dims=(*lead, "feature"),
                       coords={**{d: e[d] for d in lead if d in e.coords}, **feature_coords(names)})
    out.attrs.update(units="1", long_name="natural log of band energy (energy in channel unit squared)")
    return out


def _bandpass(x: np.ndarray, fs: float, lo: float | None, hi: float | None) -> np.ndarray:
    """Zero-phase 4th-order Butterworth band/low/high-pass (scipy sosfiltfilt)."""
    nyq = 0.5 * fs
    if lo and hi:
        sos = signal.butter(4, [lo / nyq, hi / nyq], btype="band", output="sos")
    elif hi:
        sos = signal.butter(4, hi / nyq, btype="low", output="sos")
    else:
        sos = signal.butter(4, lo / nyq, btype="high", output="sos")
    return signal.sosfiltfilt(sos, x)


def targeted_features(record: xr.DataArray, bands: list[Band], *, coherence_segment_s: float = 200.0) -> xr.DataArray:
    """The three targeted features of the module docstring for one record.

    The low-frequency range is below the upper edge of the low-frequency bands
    (:data:`LOW_FREQUENCY_BANDS`); the wave-frequency range is above it.  Coherences use Welch averaging
    with ``coherence_segment_s`` segments (Hann, 50 % overlap).
    """
    t = record["time"].values
    dt = float(t[1] - t[0])
    fs = 1.0 / dt
    chan = {c: np.nan_to_num(record.sel(channel=c).values - np.nanmean(record.sel(channel=c).values))
            for c in CHANNEL_NAMES}
    low = [b.f_hi for b in bands if b.name.split("_lower")[0] in LOW_FREQUENCY_BANDS]
    if not low:
        raise ResidualError("targeted_features: the bands have no low-frequency band "
                            f"({', '.join(LOW_FREQUENCY_BANDS)})")
    f_swell = max(low)
    f_top = bands[-1].f_hi
    f_low = bands[0].f_lo
    nper = int(min(coherence_segment_s * fs, len(t)))
    # squared envelope of the wave-frequency vertical acceleration, low-passed
    wf = _bandpass(chan["acc_z"], fs, f_swell, min(f_top, 0.45 * fs))
    env = np.abs(signal.hilbert(wf)) ** 2
    env = _bandpass(env - env.mean(), fs, None, f_swell)
    lf = {c: _bandpass(chan[c], fs, None, f_swell) for c in ("surge", "sway", "yaw")}

    def mean_coh(a, b):
        f, c = signal.coherence(a, b, fs=fs, nperseg=nper, noverlap=nper // 2)
        sel = (f >= f_low) & (f < f_swell)
        if not sel.any():
            raise ResidualError("targeted_features: no coherence bin below the swell band; "
                                "record or coherence segment too short")
        c = np.clip(np.nan_to_num(c[sel]), 0.0, 1.0 - 1e-9)
        return float(np.mean(np.arctanh(np.sqrt(c))))

    env_coh = max(mean_coh(env, lf["surge"]), mean_coh(env, lf["sway"]))
    sy_coh = mean_coh(lf["sway"], lf["yaw"])
    # stick: time fraction with |v| < 0.1 σ_v of the full-band surge velocity; for a
    # Gaussian velocity that fraction is erf(0.1/√2) = 0.0797.  Stiction holds the hull
    # when the *total* tangential velocity at the fender vanishes, which the
    # wave-frequency motion dominates, so the velocity is not low-passed (measured on
    # the study's model: a low-passed velocity carried half the stick-slip signal in
    # noise-floor units, docs/diagnosis.md)
    v = np.gradient(chan["surge"], dt)
    sv = np.std(v)
    frac = np.mean(np.abs(v) < 0.1 * sv) if sv > 0 else 1.0
    gauss = 0.07965567455405798
    stick = float(np.log(max(frac, 1.0 / len(v)) / gauss))
    return xr.DataArray(np.array([env_coh, sy_coh, stick]), dims="feature",
                        coords=feature_coords(list(TARGETED)), attrs={"units": "1"})


def noise_scale(model: xr.DataArray, *, floor: float = SIGMA_FLOOR) -> xr.DataArray:
    """Seed-to-seed spread σ_f of each feature, pooled over hours (feature units).

    ``model`` has dims ``(seed, hour, feature)`` with at least two seeds.
    """
    _check_model(model)
    var = model.var("seed", ddof=1).mean("hour", skipna=True)
    sig = np.sqrt(var)
    sig = xr.where(np.isfinite(sig) & (sig > floor), sig, floor)
    sig.attrs.update(units="1", long_name="seed-to-seed spread of the feature (noise floor)")
    return sig


def _check_model(model: xr.DataArray) -> None:
    for d in ("seed", "hour", "feature"):
        if d not in model.dims:
            raise ResidualError(f"model features need dims (seed, hour, feature); got {model.dims}")
    if model.sizes["seed"] < 2:
        raise ResidualError(
            f"the noise floor needs at least 2 seeds; got {model.sizes['seed']} (diagnosis.seeds)")


def residual_z(measured: xr.DataArray, model: xr.DataArray, sigma: xr.DataArray | None = None) -> xr.DataArray:
    """Measured − model-mean residual in units of the noise floor, ``(hour, feature)``."""
    _check_model(model)
    if set(measured.dims) != {"hour", "feature"}:
        raise ResidualError(f"measured features need dims (hour, feature); got {measured.dims}")
    missing_h = set(map(str, measured["hour"].values)) ^ set(map(str, model["hour"].values))
    if missing_h:
        raise ResidualError(f"hours differ between measurement and model: {sorted(missing_h)}")
    missing_f = set(map(str, measured["feature"].values)) ^ set(map(str, model["feature"].values))
    if missing_f:
        raise ResidualError(f"features differ between measurement and model: {sorted(missing_f)[:5]}")
    sigma = noise_scale(model) if sigma is None else sigma
    n = model.sizes["seed"]
    m = measured.sel(hour=model["hour"], feature=model["feature"])
    z = (m - model.mean("seed")) / (sigma * np.sqrt(1.0 + 1.0 / n))
    z.attrs.update(units="1", long_name="residual (measured − model) in noise-floor units")
    return z.transpose("hour", "feature")


def null_residuals(model: xr.DataArray, sigma: xr.DataArray | None = None, *, cross_validated: bool = True) -> xr.DataArray:
    """Leave-one-seed-out residuals ``(seed, hour, feature)``: z when the model is right.

    With ``cross_validated`` (default, needs ≥ 3 seeds) the held-out seed is scaled by
    the noise scale of the *other* seeds, as a measurement is: a σ estimated in-sample
    would make the null too narrow (the measurement is out of sample), and the
    detection thresholds built on it would raise false alarms.  ``sigma`` is then
    ignored.
    """
    _check_model(model)
    n = model.sizes["seed"]
    total = model.sum("seed")
    others = (total - model) / (n - 1)
    if cross_validated and n >= 3:
        parts = []
        for j in range(n):
            rest = model.isel(seed=[i for i in range(n) if i != j])
            sj = noise_scale(rest)
            parts.append((model.isel(seed=j) - others.isel(seed=j)) / (sj * np.sqrt(1.0 + 1.0 / (n - 1))))
        z = xr.concat(parts, "seed").assign_coords(seed=model["seed"].values)
    else:
        sigma = noise_scale(model) if sigma is None else sigma
        z = (model - others) / (sigma * np.sqrt(1.0 + 1.0 / (n - 1)))
    z.attrs.update(units="1", long_name="leave-one-seed-out residual in noise-floor units")
    return z.transpose("seed", "hour", "feature")


def joint_error(z: xr.DataArray) -> float:
    """The joint error: mean of z² over hours and features (1 ≈ at the noise floor)."""
    v = np.asarray(z.values, float)
    v = v[np.isfinite(v)]
    if v.size == 0:
        raise ResidualError("joint_error: no finite residual")
    return float(np.mean(v * v))


def residual_map(z: xr.DataArray, measured: xr.DataArray, model: xr.DataArray, hour_events=None, *,
                 instrument: dict | None = None, sigma: xr.DataArray | None = None) -> xr.Dataset:
    """The band × channel × hour residual map.

    Returns a Dataset with ``z`` (hour, channel, band) in noise-floor units and
    ``log_ratio`` (hour, channel, band) = ln(measured / model-mean energy), plus the
    targeted features' z (hour, targeted).  ``hour_events`` (optional sequence aligned
    with ``hour``) adds an ``event`` coordinate.

    ``instrument`` ({(channel, band): energy}, :func:`mooredsim.campaign.instrument.band_noise_energy`
    of the model's sensor chain) adds ``instrument_energy`` (channel, band) and
    ``above_instrument_z`` (hour, channel, band): ``(ln E_measured − ln E_instrument) /
    (σ_f √(1 + 1/n_s))``, how far the measured energy stands above what the instrument
    alone puts into the cell, in the units of ``z`` (``sigma``: the noise scale, default
    :func:`noise_scale` of ``model``); +inf where the instrument adds nothing.  A cell
    whose measured energy is not above the instrument's by the margin a residual needs
    to count is not evidence about the physics (:mod:`mooredsim.diagnosis.words`).
    """
    band_feats = [f for f in z["feature"].values if str(f) not in TARGETED]
    chans = list(dict.fromkeys(str(f).split("|")[0] for f in band_feats))
    bnames = list(dict.fromkeys(str(f).split("|")[1] for f in band_feats))
    hours = z["hour"].values

    def grid(da):
        arr = np.full((len(hours), len(chans), len(bnames)), np.nan)
        for f in band_feats:
            c, b = str(f).split("|")
            arr[:, chans.index(c), bnames.index(b)] = da.sel(feature=f).values
        return arr

    lr = measured.sel(hour=z["hour"], feature=z["feature"]) - model.mean("seed").sel(feature=z["feature"])
    ds = xr.Dataset(
        {
            "z": (("hour", "channel", "band"), grid(z), {"units": "1", "long_name": "residual in noise-floor units"}),
            "log_ratio": (("hour", "channel", "band"), grid(lr.transpose("hour", "feature")),
                          {"units": "1", "long_name": "ln(measured energy / model energy)"}),
        },
        coords={"hour": hours, "channel": chans, "band": bnames},
    )
    if instrument is not None:
        sig = noise_scale(model) if sigma is None else sigma
        n = model.sizes["seed"]
        e_ins = np.array([[float(instrument.get((c, b), 0.0)) for b in bnames] for c in chans])
        m_log = grid(measured.sel(hour=z["hour"], feature=z["feature"]).transpose("hour", "feature"))
        s_grid = grid(xr.broadcast(sig.sel(feature=z["feature"]), z)[0].transpose("hour", "feature"))
        with np.errstate(divide="ignore", invalid="ignore"):
            above = np.where(e_ins[None] > 0, (m_log - np.log(np.where(e_ins > 0, e_ins, 1.0))[None])
                             / (s_grid * np.sqrt(1.0 + 1.0 / n)), np.inf)
        ds["instrument_energy"] = (("channel", "band"), e_ins,
                                   {"units": "channel unit squared",
                                    "long_name": "energy the instrument's noise terms put into the band"})
        ds["above_instrument_z"] = (("hour", "channel", "band"), above,
                                    {"units": "1", "long_name": "measured energy above the instrument's, in noise-floor units"})
    tf = [f for f in TARGETED if f in set(map(str, z["feature"].values))]
    if tf:
        ds["z_targeted"] = (("hour", "targeted"), z.sel(feature=tf).values, {"units": "1"})
        ds = ds.assign_coords(targeted=tf)
    if hour_events is not None:
        ds = ds.assign_coords(event=("hour", [str(e) for e in hour_events]))
    return ds


def residual_table(rmap: xr.Dataset):
    """The residual map as a long table (pandas): hour, event, channel, band, z, ratio."""
    import pandas as pd

    rows = []
    ev = rmap["event"].values if "event" in rmap.coords else [""] * rmap.sizes["hour"]
    for i, h in enumerate(rmap["hour"].values):
        for c in rmap["channel"].values:
            for b in rmap["band"].values:
                zz = float(rmap["z"].sel(hour=h, channel=c, band=b))
                lr = float(rmap["log_ratio"].sel(hour=h, channel=c, band=b))
                rows.append({"hour": str(h), "event": str(ev[i]), "channel": str(c), "band": str(b),
                             "z": zz, "energy_ratio": float(np.exp(lr))})
    return pd.DataFrame(rows)


def record_features(record: xr.DataArray, bands: list[Band], analysis_cfg: dict, *, targeted: bool = True) -> xr.DataArray:
    """Features (feature) of one record (channel, time), SI.

    Band energies come from the Welch spectra of :func:`mooredsim.analysis.spectra.record_spectra`
    (``analysis_cfg``: ``segment_s``, ``f_max_hz``) integrated by
    :func:`mooredsim.analysis.spectra.band_energy`; targeted features from
    :func:`targeted_features`.  Samples must be finite (use a gap-free segment).
    """
    from mooredsim.analysis.spectra import band_energy, record_spectra

    spec = record_spectra(record, analysis_cfg)
    energy = band_energy(spec, {b.name: (b.f_lo, b.f_hi) for b in bands})
    feats = log_band_energies(energy.drop_vars(["f_lo", "f_hi"], errors="ignore"))
    if targeted:
        feats = xr.concat([feats, targeted_features(record, bands)], "feature")
    return feats


def stack_features(per_hour: dict, *, dim: str = "hour") -> xr.DataArray:
    """Stack ``{hour_id: features(...)}`` along ``hour`` (order of the mapping)."""
    if not per_hour:
        raise ResidualError("no hour to stack")
    hours = list(per_hour)
    return xr.concat([per_hour[h] for h in hours], dim).assign_coords({dim: hours})
