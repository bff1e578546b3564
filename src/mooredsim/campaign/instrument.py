"""The instrument's own noise: where it comes from, how it is estimated, what it adds.

The stochastic part of an IMU's error follows the model of IEEE Std 952-1997 (*IEEE
Standard Specification Format Guide and Test Procedure for Single-Axis Interferometric
Fiber Optic Gyros*, Annex C, the Allan-variance terms) and IEEE Std 1293-1998 (the
same terms for accelerometers):

- **white noise** (angle / velocity random walk): a flat one-sided PSD ``n²`` in the
  channel's unit²/Hz, ``n`` the *noise density* (channel units /√Hz); its Allan
  deviation falls as ``n / √τ``;
- **random-walk drift** (rate random walk): a Wiener process of diffusion ``q``
  (channel units /√s), ``std[b(t + τ) − b(t)] = q √τ``; one-sided PSD
  ``q² / (2π² f²)``, Allan deviation rising as ``q √(τ/3)``.

(Bias instability, the flat part of the Allan curve, and quantisation are the other
terms; quantisation is applied to synthetic truths only, :mod:`mooredsim.campaign.chain`.)

The model's sensor chain carries these terms (:func:`mooredsim.campaign.chain.model_record`),
each channel's value taken, in order, from

1. the campaign's ``manifest.yaml`` (``sensor.noise_density`` / ``sensor.drift_density``,
   the instrument's own calibration sheet, docs/measurements.md);
2. the configuration's ``campaign.sensor.noise_density`` / ``drift_density`` (a
   datasheet figure, config/README.md);
3. for the white noise only, an estimate from the measured records' own flat
   high-frequency floor (:func:`estimate_noise_density`), unless
   ``campaign.sensor.noise_estimate.enabled`` is false.  A drift cannot be seen in the
   high-frequency floor and is never estimated.

:func:`instrument_noise` applies that order; :func:`band_noise_energy` is the energy the
terms put into a frequency band (the instrument's floor of the diagnosis).

Estimator of the white-noise density
------------------------------------
Above the ship's first-order response and below the loader's anti-aliasing pass-band
edge (half the Nyquist frequency of the record's step,
:func:`mooredsim.campaign.format.antialias_fir`) a record's PSD is the instrument's
white floor ``n²`` plus what is left of the response's tail, which falls steeply with
frequency.  Per channel, the Welch PSD (Hann, 50 % overlap, segments of ``segment_s``)
on the band ``[f_lo_hz, f_hi_hz]`` (default ``[0.6 Hz, 0.45 f_Nyquist]``: 0.6–1.125 Hz at
0.2 s) is fitted by ``P(f) = n² + A f^-α`` (``n², A ≥ 0``; α from 2 to 12, the one of
least residual), in relative error, since the χ² scatter of a PSD estimate is
proportional to its mean (weights 1/P, then 1/fit).  ``n`` is the estimate; where the
tail still exceeds the floor at the band's top the floor cannot be separated and no
estimate is made (the result says why).  A drift cannot be seen in a high-frequency
floor and is never estimated.

Measured (``tests/test_instrument.py``): on a 1-h record at 0.2 s with the synthetic
campaign's densities (40 realisations) the estimate has a mean of 0.99 and a standard
deviation of 1.5–1.9 % of the planted density, held to 6 % (about 3 σ) by the test.  On
the study's own model runs (15-min records of two energetic hours) the acceleration
response still reaches into the band: the estimates were 0.92–1.07 of the planted
density for eight channels and 1.31 for acc_y, whose tail is strongest.  Give the
datasheet or calibration figure where it exists.
"""

from __future__ import annotations

import logging

import numpy as np

from mooredsim.conventions import CHANNEL_NAMES

log = logging.getLogger("mooredsim")

#: sensor keys of the instrument's stochastic terms (channel → value, SI)
NOISE_KEYS = ("noise_density", "drift_density")
#: random stream of the model's instrument noise (conventions: one fixed stream per
#: random process; seeded from (seed, hour index, stream) like the waves)
SENSOR_STREAM = 9
#: default lower edge of the estimator's band (Hz): periods under 1.7 s, where the
#: ship has no first-order response
F_ESTIMATE_LO_HZ = 0.6
#: default upper edge of the estimator's band as a fraction of the record's Nyquist
#: frequency: below the loader's anti-aliasing pass-band edge (0.5)
F_ESTIMATE_HI_NYQUIST = 0.45


class InstrumentError(ValueError):
    """Instrument noise that cannot be resolved (names the key or channel)."""


def noise_rng(seed: int, hour_index: int) -> np.random.Generator:
    """The generator of the instrument noise of one model run: a function of the run's
    (seed, hour index) only, so the same numbers whatever the job partitioning, and the
    same draws for every configuration and effect of that (hour, seed) (common random
    numbers)."""
    ss = np.random.SeedSequence([int(seed), int(hour_index), SENSOR_STREAM])
    return np.random.Generator(np.random.PCG64(ss))


def _table(value, where: str) -> dict:
    if value is None:
        return {}
    if not isinstance(value, dict):
        raise InstrumentError(f"{where} must map channel names to values, got {value!r}")
    out = {}
    for ch, v in value.items():
        if ch not in CHANNEL_NAMES:
            raise InstrumentError(f"{where}.{ch}: unknown channel; expected one of {list(CHANNEL_NAMES)}")
        try:
            x = float(v)
        except (TypeError, ValueError):
            raise InstrumentError(f"{where}.{ch} must be a number, got {v!r}") from None
        if not (np.isfinite(x) and x >= 0):
            raise InstrumentError(f"{where}.{ch} must be finite and >= 0, got {v!r}")
        out[str(ch)] = x
    return out


def estimate_noise_density(record, *, f_lo_hz: float | None = None, f_hi_hz: float | None = None,
                           segment_s: float = 100.0) -> dict:
    """White-noise density per channel from a record's flat high-frequency floor.

    ``record``: DataArray (channel, time), SI, uniformly sampled and finite.  Returns
    ``{channel: {"density": n (units/√Hz) or None, "flatness": upper/lower-half median
    ratio (1 for white noise), "tail_share": the tail's share of the fit at the band's
    top, "tail_exponent": α, "n_bins": k, "band_hz": [lo, hi], "reason": text or None}}``
    (module docstring).
    """
    from scipy import signal

    t = np.asarray(record["time"].values, dtype=float)
    if t.size < 8:
        raise InstrumentError("noise estimate: the record needs at least 8 samples")
    dt = float(t[1] - t[0])
    fs = 1.0 / dt
    lo = F_ESTIMATE_LO_HZ if f_lo_hz is None else float(f_lo_hz)
    hi = F_ESTIMATE_HI_NYQUIST * 0.5 * fs if f_hi_hz is None else float(f_hi_hz)
    nper = int(min(round(segment_s * fs), t.size))
    out = {}
    if not hi > lo:
        for ch in record["channel"].values:
            out[str(ch)] = {"density": None, "flatness": None, "n_bins": 0, "band_hz": [lo, hi],
                            "reason": f"no band: {lo:g}–{hi:g} Hz is empty at the record's step {dt:g} s"}
        return out
    x = np.asarray(record.transpose("channel", "time").values, dtype=float)
    f, P = signal.welch(x, fs=fs, nperseg=nper, noverlap=nper // 2, axis=-1)
    sel = (f >= lo) & (f <= hi)
    k = int(sel.sum())
    fb = f[sel]
    for i, ch in enumerate(record["channel"].values):
        p = P[i, sel]
        entry = {"density": None, "flatness": None, "tail_share": None, "tail_exponent": None, "n_bins": k,
                 "band_hz": [lo, hi], "reason": None}
        if k < 8:
            entry["reason"] = f"only {k} Welch bins in {lo:g}–{hi:g} Hz"
        elif not np.all(np.isfinite(p)) or not np.all(p > 0):
            entry["reason"] = "non-finite or zero spectrum"
        else:
            half = k // 2
            entry["flatness"] = float(np.median(p[half:]) / np.median(p[:half]))
            n2, a, alpha = _floor_and_tail(fb, p)
            tail_top = a * fb[-1] ** (-alpha)
            entry.update(tail_exponent=alpha, tail_share=float(tail_top / (tail_top + n2)) if n2 + tail_top > 0 else None)
            if not n2 > 0:
                entry["reason"] = f"no white floor under the response's tail in {lo:g}–{hi:g} Hz"
            elif tail_top > n2:
                entry["reason"] = (f"the response's tail (exponent {alpha:g}) exceeds the white floor even at "
                                   f"{fb[-1]:.3g} Hz: the floor cannot be separated ({tail_top:.3g} vs {n2:.3g})")
            else:
                entry["density"] = float(np.sqrt(n2))
        out[str(ch)] = entry
    return out


#: exponents of the response's tail tried by :func:`_floor_and_tail` (f^-α)
TAIL_EXPONENTS = tuple(range(2, 13))


def _floor_and_tail(f: np.ndarray, p: np.ndarray) -> tuple[float, float, float]:
    """Fit ``p ≈ n² + A f^-α`` (n², A ≥ 0) to Welch PSD values on ``f``, in relative
    error (the χ² scatter of a PSD estimate is proportional to its mean): for each α of
    :data:`TAIL_EXPONENTS`, non-negative least squares with weights 1/p, then once more
    with weights 1/fit (removing the downward bias of weighting by the data); the α of
    least weighted residual.  Returns (n², A, α)."""
    from scipy.optimize import nnls

    best = None
    for alpha in TAIL_EXPONENTS:
        basis = np.stack([np.ones_like(f), f ** (-float(alpha))], axis=1)
        w = 1.0 / p
        for _ in range(2):
            coef, _r = nnls(basis * w[:, None], p * w)
            fit = basis @ coef
            if not np.all(fit > 0):
                break
            w = 1.0 / fit
        res = float(np.sum(((p - basis @ coef) * w) ** 2))
        if best is None or res < best[0]:
            best = (res, float(coef[0]), float(coef[1]), float(alpha))
    return best[1], best[2], best[3]


def instrument_noise(sensor_cfg: dict | None, manifest: dict | None = None, records: dict | None = None) -> dict:
    """The instrument's noise terms of the model chain (module docstring for the order).

    ``sensor_cfg``: ``campaign.sensor`` (validated); ``manifest``: the campaign's
    manifest mapping (its ``sensor`` entry); ``records``: hour_id → measured record
    (channel, time), for the estimate.  Returns ``{"noise_density": {ch: n},
    "drift_density": {ch: q}, "source": {"noise_density": {ch: source}, "drift_density":
    {ch: source}}, "estimate": {ch: details} or None}`` with sources ``manifest``,
    ``campaign.sensor`` or ``estimated``.
    """
    cfg = dict(sensor_cfg or {})
    msen = dict((manifest or {}).get("sensor") or {})
    out = {"noise_density": {}, "drift_density": {}, "source": {"noise_density": {}, "drift_density": {}},
           "estimate": None}
    for key in NOISE_KEYS:
        man = _table(msen.get(key), f"manifest.sensor.{key}")
        dat = _table(cfg.get(key), f"campaign.sensor.{key}")
        for ch in CHANNEL_NAMES:
            if ch in man:
                out[key][ch], out["source"][key][ch] = man[ch], "manifest"
            elif ch in dat:
                out[key][ch], out["source"][key][ch] = dat[ch], "campaign.sensor"
    est_cfg = dict(cfg.get("noise_estimate") or {})
    enabled = bool(est_cfg.get("enabled", True))
    lacking = [ch for ch in CHANNEL_NAMES if ch not in out["noise_density"]]
    if enabled and lacking and records:
        per_hour = {h: estimate_noise_density(r, f_lo_hz=est_cfg.get("f_lo_hz"), f_hi_hz=est_cfg.get("f_hi_hz"))
                    for h, r in records.items()}
        est = {}
        for ch in lacking:
            vals = [e[ch]["density"] for e in per_hour.values() if ch in e and e[ch]["density"] is not None]
            reasons = sorted({e[ch]["reason"] for e in per_hour.values() if ch in e and e[ch]["reason"]})
            # the instrument is one: the median over hours of the per-hour estimates
            est[ch] = {"density": float(np.median(vals)) if vals else None, "n_hours": len(vals),
                       "per_hour": {h: e[ch]["density"] for h, e in per_hour.items() if ch in e},
                       "reasons": reasons}
            if vals:
                out["noise_density"][ch] = est[ch]["density"]
                out["source"]["noise_density"][ch] = "estimated"
            else:
                log.warning("instrument noise of %s not estimated: %s", ch, "; ".join(reasons) or "no record")
        out["estimate"] = est
    return out


def chain_with_noise(sensor_cfg: dict | None, noise: dict) -> dict:
    """``sensor_cfg`` with the resolved noise terms of :func:`instrument_noise` (the
    ``noise_estimate`` settings removed: the chain itself does not estimate)."""
    out = {k: v for k, v in (sensor_cfg or {}).items() if k != "noise_estimate"}
    for key in NOISE_KEYS:
        out[key] = dict(noise.get(key) or {})
    return out


def band_noise_energy(sensor_cfg: dict | None, bands) -> dict:
    """Energy (channel unit²) the instrument's terms put into each band: ``{(channel,
    band name): e}`` for ``bands`` (objects with ``name``, ``f_lo``, ``f_hi`` in Hz).

    White noise ``n² (f_hi − f_lo)``; drift ``q² / (2π²) (1/f_lo − 1/f_hi)`` (the
    one-sided PSD of a Wiener process; the record's finite length and demeaning lower it
    in the lowest band, so this is an upper value there).  The heave high-pass of the
    chain is not applied (it leaves the noise above its corner unchanged).
    """
    cfg = sensor_cfg or {}
    n = _table(cfg.get("noise_density"), "sensor.noise_density")
    q = _table(cfg.get("drift_density"), "sensor.drift_density")
    out = {}
    for ch in CHANNEL_NAMES:
        for b in bands:
            e = n.get(ch, 0.0) ** 2 * (b.f_hi - b.f_lo)
            if q.get(ch, 0.0) > 0 and b.f_lo > 0:
                e += q[ch] ** 2 / (2.0 * np.pi ** 2) * (1.0 / b.f_lo - 1.0 / b.f_hi)
            out[(ch, b.name)] = float(e)
    return out
