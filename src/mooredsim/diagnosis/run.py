"""The diagnosis loop end to end: where it fails, which effect is missing, add it, watch
the error fall.

:func:`diagnose_campaign` is the one function the Snakemake script and the
``mooredsim diagnose`` command call.  Steps:

1. :func:`build_setup` — the model (config ``simulation.effects``), the hours of the
   campaign's ``forcing.csv``, the seeds, the bands (natural periods from the database
   and the linearised mooring stiffness), the model's sensor chain;
2. :func:`measured_features` — the campaign's records (``mooredsim.campaign.load``),
   nothing else: the synthetic truth is never read here;
3. :func:`diagnose` — baseline features over seeds, noise floor, residual map, the
   27 per-series BHA deficits (paper's metric, :mod:`mooredsim.analysis.skill`) in
   noise-floor units, signatures of the candidates, detection and ranking, calibration
   of the named effect, the history entries and the words;
4. :func:`write_diagnosis` — tables, datasets, figures and ``summary`` through
   :mod:`mooredsim.io.atomic`.
"""

from __future__ import annotations

import copy
import dataclasses
import json
import logging
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import xarray as xr

from mooredsim.io.atomic import write_csv, write_json, write_netcdf

from . import bands as B
from . import history as H
from . import rank as R
from . import residuals as Z
from . import signatures as SG
from . import words as W
from .calibrate import calibrate, error_of
from mooredsim._env import blas_single_thread

log = logging.getLogger("mooredsim")

#: defaults of the diagnosis settings (``diagnosis`` mapping passed by the rule)
DEFAULTS = {
    "n_seeds": 6,  # seeds of the model runs (noise floor and signatures)
    "alpha": 0.01,  # family-wise false-alarm probability of the detection
    "segment_s": None,  # Welch segment; None: analysis.segment_s, at most a quarter of the record
    "calibrate": True,
    "max_evals": 8,  # solver evaluations of the strength calibration (×seeds×hours runs each)
    "max_evals_shape": 12,  # evaluations of the joint search over strength + shape parameters (0: strength only)
    "candidates": None,  # subset of the library (names); None: all not already in the model
    "sensor": None,  # the deterministic sensor chain of the model; None: campaign.sensor's (noise: model_sensor_for)
    "catalog_config_id": None,  # mooring configuration of the model; None: catalog.reference Opt. 1 / row 0
    "min_duration_s": None,  # shortest gap-free record accepted (campaign loader); None: its default
    # step 4 of mooredsim.diagnosis.rank: the top candidate must beat the runner-up
    # (enabled), one-sided level alpha (None: the detection's alpha)
    "separation": {"enabled": True, "alpha": None},
    # step 5: where step 4 does not separate, calibrate the strength of the top
    # candidate and of its non-separated runner-up(s), at most max_candidates, with
    # max_evals Brent evaluations each on the first `seeds` seeds (the screen), and name
    # the one whose calibrated error is lower beyond the noise ("calibrate"; only the
    # winner's shape is then searched), or stop at "unexplained" ("none"); also where
    # step 4 separates but a rival's linear share is at least confirm_share of the
    # top's (the linear shares are first-order: "calibrate" confirms or overturns the
    # linear verdict, "none" keeps it; null: only where step 4 does not separate)
    "tie_break": {"method": "calibrate", "max_candidates": 2, "max_evals": 4, "seeds": 3, "confirm_share": 0.8},
}

#: the values of ``diagnosis.tie_break.method``
TIE_BREAK_METHODS = ("calibrate", "none")


def settings(diag_cfg: dict | None) -> dict:
    """The diagnosis settings: ``DEFAULTS`` updated by ``diag_cfg`` (the nested
    ``separation`` and ``tie_break`` mappings key by key); a ValueError names any
    unknown key or bad value."""
    out = copy.deepcopy(DEFAULTS)
    unknown = set(diag_cfg or {}) - set(DEFAULTS)
    if unknown:
        raise ValueError(f"diagnosis: unknown key(s) {sorted(unknown)}; known: {sorted(DEFAULTS)}")
    for k, v in (diag_cfg or {}).items():
        if k in ("separation", "tie_break"):
            if v is None:
                continue
            if not isinstance(v, dict):
                raise ValueError(f"diagnosis.{k}: a mapping is needed, got {v!r}")
            bad = set(v) - set(DEFAULTS[k])
            if bad:
                raise ValueError(f"diagnosis.{k}: unknown key(s) {sorted(bad)}; known: {sorted(DEFAULTS[k])}")
            out[k].update(v)
        else:
            out[k] = v
    sep, tb = out["separation"], out["tie_break"]
    if not isinstance(sep["enabled"], bool):
        raise ValueError(f"diagnosis.separation.enabled: true or false, got {sep['enabled']!r}")
    if sep["alpha"] is not None and not (isinstance(sep["alpha"], (int, float)) and 0 < float(sep["alpha"]) < 1):
        raise ValueError(f"diagnosis.separation.alpha: a number in (0, 1) or null, got {sep['alpha']!r}")
    if tb["method"] not in TIE_BREAK_METHODS:
        raise ValueError(f"diagnosis.tie_break.method: one of {list(TIE_BREAK_METHODS)}, got {tb['method']!r}")
    mc = tb["max_candidates"]
    if isinstance(mc, bool) or not isinstance(mc, int) or not 2 <= mc <= 3:
        raise ValueError(f"diagnosis.tie_break.max_candidates: an integer 2 or 3, got {mc!r}")
    cs = tb["confirm_share"]
    if cs is not None and (isinstance(cs, bool) or not isinstance(cs, (int, float)) or not 0 < float(cs) <= 1):
        raise ValueError(f"diagnosis.tie_break.confirm_share: a number in (0, 1] or null, got {cs!r}")
    for k, least in (("max_evals", 1), ("seeds", 3)):
        v = tb[k]
        if isinstance(v, bool) or not isinstance(v, int) or v < least:
            raise ValueError(f"diagnosis.tie_break.{k}: an integer >= {least}, got {v!r}")
    return out


def seeds_for(cfg: dict, n: int) -> list[int]:
    """The model seeds: ``simulation.seeds`` first, then 1001, 1002, … up to ``n``."""
    seeds = [int(s) for s in cfg["simulation"].get("seeds", [])][:n]
    k = 1001
    while len(seeds) < n:
        if k not in seeds:
            seeds.append(k)
        k += 1
    return seeds


def build_setup(cfg: dict, hydro: xr.Dataset, hours: list[dict], catalog_row, *, seeds, sensor_cfg=None,
                duration_s: float | None = None, segment_s: float | None = None) -> SG.Setup:
    """A :class:`~mooredsim.diagnosis.signatures.Setup` for these hours (see module doc)."""
    if not hours:
        raise ValueError("diagnosis: no hour to diagnose")
    cfg = copy.deepcopy(cfg)
    sim = cfg["simulation"]
    if duration_s is not None:
        dt = float(sim["dt_s"])
        sim["duration_s"] = float(np.floor(duration_s / dt + 1e-9) * dt)
    ana = dict(cfg["analysis"])
    dt = float(sim["dt_s"])
    seg = float(segment_s or ana["segment_s"])
    seg = min(seg, float(sim["duration_s"]) / 4.0)
    ana["segment_s"] = float(np.floor(seg / dt + 1e-9) * dt)  # a whole number of steps
    setup = SG.Setup(cfg, hydro, list(hours), catalog_row, list(seeds), [], ana, dict(sensor_cfg or {}))
    K = SG.linearised_stiffness(setup, hours[0])
    bands, fn = B.bands_from_database(hydro, K, segment_s=seg, f_max_hz=float(ana["f_max_hz"]))
    setup.bands = bands
    setup.natural_hz = fn  # type: ignore[attr-defined]
    return setup


def campaign_hours(campaign) -> list[dict]:
    """Hour records (:func:`mooredsim.config.hours.hour_record`) of a loaded campaign."""
    from mooredsim.config.hours import hour_record

    return [hour_record(row) for _, row in campaign.forcing.iterrows()]


def measured_features(campaign, setup: SG.Setup) -> xr.DataArray:
    """Features (hour, feature) of the campaign's records (longest gap-free segment)."""
    per_hour = {}
    for h in setup.hour_ids:
        segs = campaign.segments.get(h) or [campaign.records[h]]
        rec = max(segs, key=lambda r: r.sizes["time"])
        per_hour[h] = Z.record_features(rec, setup.bands, setup.analysis_cfg, targeted=setup.targeted)
    return Z.stack_features(per_hour)


@dataclass
class Diagnosis:
    setup: SG.Setup
    measured: xr.DataArray
    baseline: xr.DataArray
    sigma: xr.DataArray
    z: xr.DataArray
    rmap: xr.Dataset
    signatures: xr.DataArray
    candidates: list
    ranking: R.Ranking
    calibration: dict | None
    history: list[dict]
    text: str
    bha: xr.Dataset | None = None
    dosed_error: float | None = None
    summary: dict = field(default_factory=dict)


def bha_deficits(measured_records: dict, model_records: dict, analysis_cfg: dict) -> xr.Dataset:
    """Per-series BHA of the paper's 27 PDFs (Eq. 2) per hour, against its noise floor.

    ``measured_records``: hour_id → record (channel, time); ``model_records``: hour_id →
    {seed: record}.  Returns a Dataset (hour, series) with ``bha`` (measurement vs the
    mean model PDF over seeds, :func:`mooredsim.analysis.skill.score`), ``floor_mean``
    and ``floor_std`` (leave-one-seed-out BHA of the model against itself,
    :func:`mooredsim.analysis.noise.noise_floor`), ``deficit_z = (floor_mean − bha) /
    floor_std`` (noise-floor units; NaN where the floor has no spread), and per hour
    ``bha_joint`` with its floor.
    """
    from mooredsim.analysis.noise import noise_floor
    from mooredsim.analysis.skill import score

    parts = []
    for h, meas in measured_records.items():
        seeds = sorted(model_records[h])
        model = xr.concat([model_records[h][s] for s in seeds], "seed").assign_coords(seed=seeds)
        model = model.transpose("seed", "channel", "time")
        n = min(meas.sizes["time"], model.sizes["time"])
        model = model.isel(time=slice(0, n))
        meas = meas.isel(time=slice(0, n))
        sc = score(model, meas, analysis_cfg)
        fl = noise_floor(model, analysis_cfg)
        parts.append(xr.Dataset({
            "bha": sc["bha"], "floor_mean": fl["bha_mean"], "floor_std": fl["bha_std"],
            "bha_joint": sc["bha_joint"], "bha_joint_floor_mean": fl["bha_joint_mean"],
            "bha_joint_floor_std": fl["bha_joint_std"]}).expand_dims(hour=[h]))
    ds = xr.concat(parts, "hour")
    ds["deficit_z"] = (ds["floor_mean"] - ds["bha"]) / ds["floor_std"].where(ds["floor_std"] > 0)
    for v in ds.data_vars:
        ds[v].attrs["units"] = "1"
    ds["deficit_z"].attrs["long_name"] = "BHA deficit in noise-floor units (floor mean − BHA) / floor std"
    return ds


@dataclass
class Prepared:
    """What the diagnosis computes from the model alone (reusable across measurements)."""

    baseline: xr.DataArray
    sigma: xr.DataArray
    null: xr.DataArray
    signatures: xr.DataArray
    candidates: list
    records: dict | None = None  # hour_id -> {seed: baseline record}, for the BHA


@blas_single_thread
def prepare(setup: SG.Setup, *, library=None, candidate_names=None, user_modules=(), workers: int = 1) -> Prepared:
    """Baseline features over seeds, noise floor, null residuals and candidate signatures.

    ``user_modules`` (``simulation.user_effect_modules``) are imported first, so that
    the effects and candidates they register take part.  ``workers`` > 1 runs the model
    runs on that many processes (:func:`mooredsim.diagnosis.signatures.worker_pool`;
    the same numbers bit for bit).  BLAS runs on one thread inside (docs/diagnosis.md,
    "Determinism").
    """
    with SG.worker_pool(setup, workers):
        return _prepare(setup, library=library, candidate_names=candidate_names, user_modules=user_modules)


def _prepare(setup: SG.Setup, *, library=None, candidate_names=None, user_modules=()) -> Prepared:
    from mooredsim.effects import registry

    registry.load_modules(list(user_modules or ()) + list(setup.cfg["simulation"].get("user_effect_modules") or ()))
    records: dict = {}
    base = SG.simulate_features(setup, user_modules=user_modules, records=records)
    sigma = Z.noise_scale(base)
    null = Z.null_residuals(base)
    cands = SG.candidates_for(setup, library)
    if candidate_names is not None:
        known = {c.name for c in cands}
        bad = sorted(set(candidate_names) - known)
        if bad:
            raise ValueError(f"diagnosis.candidates: {bad} not among the candidates {sorted(known)}")
        cands = [c for c in cands if c.name in set(candidate_names)]
    S, used = SG.compute_signatures(setup, base, cands, sigma=sigma, user_modules=user_modules)
    return Prepared(base, sigma, null, S, used, records)


@blas_single_thread
def diagnose(setup: SG.Setup, measured: xr.DataArray, *, alpha: float = 0.01, do_calibrate: bool = True,
             max_evals: int = 8, max_evals_shape: int = 12, library=None, candidate_names=None, user_modules=(), hour_events=None,
             baseline_label: str = "baseline", prepared: Prepared | None = None,
             measured_records: dict | None = None, workers: int = 1, separation: dict | None = None,
             tie_break: dict | None = None, calibration_seeds: int | None = None) -> Diagnosis:
    """Run step 3 of the module docstring on a setup and measured features
    (``measured_records``, hour_id → record, adds the BHA deficits of the 27 PDFs).

    ``separation`` and ``tie_break``: the mappings of ``diagnosis.separation`` and
    ``diagnosis.tie_break`` (defaults in :data:`DEFAULTS`; steps 4 and 5 of
    :mod:`mooredsim.diagnosis.rank`).  The tie-break calibrates its candidates whatever
    ``do_calibrate`` says (the calibration *is* its experiment); the winner's
    calibration is then the diagnosis's.  ``calibration_seeds``: the calibrations
    (and the tie-break) run on the first that many of the setup's seeds (None: all).

    ``workers`` > 1 runs the model runs (baseline, signatures, calibration evaluations,
    the tie-break's calibrations) on that many processes
    (:func:`mooredsim.diagnosis.signatures.worker_pool`); the result is bit-identical
    to the serial one.  BLAS runs on one thread inside, whatever the caller's thread
    count (docs/diagnosis.md, "Determinism")."""
    st = settings({"separation": separation, "tie_break": tie_break})
    with SG.worker_pool(setup, workers):
        return _diagnose(setup, measured, alpha=alpha, do_calibrate=do_calibrate, max_evals=max_evals,
                         max_evals_shape=max_evals_shape, library=library, candidate_names=candidate_names,
                         user_modules=user_modules, hour_events=hour_events, baseline_label=baseline_label,
                         prepared=prepared, measured_records=measured_records, separation=st["separation"],
                         tie_break=st["tie_break"], calibration_seeds=calibration_seeds)


def _calibration_setup(setup: SG.Setup, calibration_seeds: int | None) -> SG.Setup:
    if calibration_seeds is None or int(calibration_seeds) >= len(setup.seeds):
        return setup
    if int(calibration_seeds) < 1:
        raise ValueError(f"calibration_seeds must be at least 1, got {calibration_seeds}")
    out = copy.copy(setup)
    out.seeds = list(setup.seeds[:int(calibration_seeds)])
    return out


def _diagnose(setup: SG.Setup, measured: xr.DataArray, *, alpha, do_calibrate, max_evals, max_evals_shape,
              library, candidate_names, user_modules, hour_events, baseline_label, prepared,
              measured_records, separation, tie_break, calibration_seeds) -> Diagnosis:
    if prepared is None:
        prepared = _prepare(setup, library=library, candidate_names=candidate_names, user_modules=user_modules)
    base, sigma, null, S, used = (prepared.baseline, prepared.sigma, prepared.null, prepared.signatures,
                                  prepared.candidates)
    z = Z.residual_z(measured, base, sigma)
    from mooredsim.campaign.instrument import band_noise_energy

    rmap = Z.residual_map(z, measured, base, hour_events=hour_events,
                          instrument=band_noise_energy(setup.sensor_cfg, setup.bands), sigma=sigma)
    labels = [str(x) for x in S["candidate"].values]
    ranking = R.detect_and_rank(z, S, null, signed=[lab for lab, c in zip(labels, used) if c.signed], alpha=alpha,
                                separate=bool(separation["enabled"]), separation_alpha=separation["alpha"],
                                max_contenders=int(tie_break["max_candidates"]),
                                confirm_share=tie_break["confirm_share"])
    ranking.table["effect_candidate"] = [SG.base_name(x) for x in ranking.table["candidate"]]
    if ranking.verdict_single not in (None, R.NOTHING, R.UNEXPLAINED):
        ranking.verdict_single = SG.base_name(ranking.verdict_single)
    if ranking.verdict not in (R.NOTHING, R.UNEXPLAINED):
        ranking.verdict_signature = ranking.verdict
        ranking.verdict = SG.base_name(ranking.verdict)
    err0 = Z.joint_error(z)
    floor = float(np.mean([float((null.isel(seed=j) ** 2).mean()) for j in range(null.sizes["seed"])]))
    bha = None
    bha_kw = {}
    if measured_records is not None and prepared.records:
        bha = bha_deficits({h: measured_records[h] for h in setup.hour_ids}, prepared.records, setup.analysis_cfg)
        bha_kw = {"joint_bha": float(bha["bha_joint"].mean()),
                  "joint_bha_floor": float(bha["bha_joint_floor_mean"].mean())}
    hist = [H.entry(baseline_label, setup.effects, err0, floor, extra={"sensor": setup.sensor_cfg}, **bha_kw)]
    calib = None
    dosed = None
    by_label = dict(zip(labels, used))
    cal_setup = _calibration_setup(setup, calibration_seeds)
    losers: dict = {}
    if ranking.contenders and tie_break["method"] == "calibrate":
        calib, losers = _tie_break(cal_setup, measured, sigma, null, ranking, by_label, z,
                                   screen_evals=int(tie_break["max_evals"]), screen_seeds=int(tie_break["seeds"]),
                                   max_evals_shape=max_evals_shape, user_modules=user_modules,
                                   error_before=err0 if cal_setup is setup else None)
    if ranking.verdict not in (R.NOTHING, R.UNEXPLAINED):
        top = by_label[ranking.verdict_signature]
        eff, sen = top.apply(setup.effects, setup.sensor_cfg)
        dosed, _ = error_of(setup, measured, sigma, eff, sen, user_modules=user_modules)
        label = f"+ {top.name}" + (f" ({top.parameter} = {top.dose:.3g})" if top.parameter else "")
        hist.append(H.entry(label, eff, dosed, floor, extra={"sensor": sen}))
        if do_calibrate and calib is None:
            amp = float(ranking.table.iloc[0]["amplitude"])
            calib = calibrate(cal_setup, measured, sigma, top, amplitude=amp,
                              error_before=err0 if cal_setup is setup else None,
                              max_evals=max_evals, max_evals_shape=max_evals_shape, user_modules=user_modules)
        if calib is not None:
            calib["noise_floor"] = floor
            if top.parameter is not None:
                for k, ev in enumerate(calib["evaluations"], start=1):  # every evaluation of the search
                    eff_k, sen_k = top.apply(setup.effects, setup.sensor_cfg, ev["params"][top.parameter],
                                             {n: v for n, v in ev["params"].items() if n != top.parameter})
                    hist.append(H.entry(f"  calibration {k} ({ev['stage']}): + {top.name} ({_params_text(ev['params'])})",
                                        eff_k, ev["error"], floor, extra={"sensor": sen_k}))
                hist.append(H.entry(f"+ {top.name} calibrated ({_params_text(calib['parameters'])})",
                                    calib["effects"], calib["error_after"], floor, extra={"sensor": calib["sensor"]}))
    for lab, c in losers.items():  # the tie-break's other calibrated versions of the model
        name = SG.base_name(lab)
        hist.append(H.entry(f"  tie-break ({len(c['seeds'])} seeds): + {name} calibrated ({_params_text(c['parameters'])})",
                            c["effects"], c["error_after"], floor, extra={"sensor": c["sensor"]}))
    instrument = getattr(setup, "instrument", None)
    text = W.summary_text(rmap, ranking, setup.bands, calib,
                          instrument=(instrument or {}).get("source") if instrument else
                          _configured_sources(setup.sensor_cfg))
    d = Diagnosis(setup, measured, base, sigma, z, rmap, S, used, ranking, calib, hist, text, bha=bha,
                  dosed_error=dosed)
    d.summary = summary_of(d)
    return d


def _tie_break(cal_setup: SG.Setup, measured, sigma, null, ranking: R.Ranking, by_label: dict, z, *,
               screen_evals: int, screen_seeds: int, max_evals_shape: int, user_modules,
               error_before) -> tuple[dict | None, dict]:
    """Step 5 of :mod:`mooredsim.diagnosis.rank`: a screen, then the
    winner's calibration, on the worker pool of the caller.

    1. **Screen**: each of ``ranking.contenders`` is calibrated in its strength alone
       (Brent, ``screen_evals`` evaluations plus the ranking's Gauss–Newton guess,
       :func:`mooredsim.diagnosis.calibrate.calibrate`) on the first ``screen_seeds``
       of the calibration seeds (common random numbers for every contender).
    2. **Comparison** of the screened fits (:func:`mooredsim.diagnosis.rank.compare_calibrated`
       at the separation's α, one parameter each).  The screen's residuals are scaled by
       ``1/(σ √(1 + 1/n_s))`` (n_s screen seeds), the null residuals by ``1/(σ √(1 +
       1/(n − 1)))``; the null is rescaled by ``√((1 + 1/(n − 1)) / (1 + 1/n_s))`` so
       that it stands for the measurement noise in the screen's units.
    3. **Winner**: its shape parameters (and strength) are searched from the screen's
       optimum (``max_evals_shape`` evaluations, on the screen's seeds), and the
       calibrated model is evaluated once on all the calibration seeds, whose error is
       the reported ``error_after`` (comparable with the baseline's); the screen's own
       error is kept as ``error_after_screen``.

    Sets ``ranking.tie_break`` (JSON-ready) and, when one candidate wins, the verdict and
    its signature.  Returns (the winner's calibration or None, the other contenders'
    screen calibrations by label, each with its ``seeds``)."""
    scr = _calibration_setup(cal_setup, screen_seeds)
    n_null, n_s = int(null.sizes["seed"]), len(scr.seeds)
    null_s = null * float(np.sqrt((1.0 + 1.0 / (n_null - 1)) / (1.0 + 1.0 / n_s)))
    cals: dict = {}
    tb = ranking.table
    for lab in ranking.contenders:
        row = tb[tb["candidate"] == lab]
        amp = float(row.iloc[0]["amplitude"]) if len(row) else None
        cals[lab] = calibrate(scr, measured, sigma, by_label[lab], amplitude=amp, error_before=error_before,
                              max_evals=screen_evals, max_evals_shape=0, user_modules=user_modules)
        cals[lab]["seeds"] = list(scr.seeds)
        if error_before is None:
            error_before = cals[lab]["error_before"]
    resid = {lab: (c["residual_z"] if c["residual_z"] is not None else xr.full_like(z, np.nan))
             for lab, c in cals.items()}
    cmp = R.compare_calibrated(resid, null_s, n_params={lab: c["n_parameters"] for lab, c in cals.items()},
                               alpha=float(ranking.separation_alpha))
    cmp["calibrated"] = {lab: {"candidate": c["candidate"], "parameters": c["parameters"],
                               "error_before": c["error_before"], "error_after": c["error_after"],
                               "n_evaluations": len(c["evaluations"])} for lab, c in cals.items()}
    cmp["seeds"] = list(scr.seeds)
    cmp["stage"] = "strength"
    ranking.tie_break = cmp
    winner = cmp["winner"]
    if winner is None:  # no calibrated fit beats the others: "unexplained", naming the top pair
        ranking.ambiguous = tuple(ranking.contenders[:2])
        ranking.verdict = R.UNEXPLAINED
        ranking.verdict_signature = None
        return None, cals
    ranking.verdict_signature = winner
    ranking.verdict = SG.base_name(winner)
    cand = by_label[winner]
    final = cals[winner]
    if cand.shape and int(max_evals_shape) > 0:
        final = calibrate(scr, measured, sigma, cand, error_before=error_before, max_evals_shape=max_evals_shape,
                          user_modules=user_modules, start=cals[winner])
    final["seeds"] = list(scr.seeds)
    if scr is not cal_setup:
        err, F = error_of(cal_setup, measured, sigma, final["effects"], final["sensor"], user_modules=user_modules)
        final["error_after_screen"] = final["error_after"]
        final["error_after"] = float(err)
        # the stage-1 optimum was measured on the screen's seeds only (not comparable)
        final["error_strength_only_screen"] = final["error_strength_only"]
        final["error_strength_only"] = None
        final["residual_z"] = Z.residual_z(measured, F, sigma)
        final["seeds"] = list(cal_setup.seeds)
    return final, {lab: c for lab, c in cals.items() if lab != winner}


def _configured_sources(sensor_cfg: dict) -> dict | None:
    """The noise sources of a setup built without :func:`model_sensor_for` (all given)."""
    nd = {ch: "the model's sensor chain" for ch, v in (sensor_cfg.get("noise_density") or {}).items() if v > 0}
    return {"noise_density": nd} if nd else None


def model_sensor_for(cfg: dict, diagnosis_sensor: dict | None, manifest: dict | None = None,
                     records: dict | None = None) -> tuple[dict, dict]:
    """The diagnosed model's sensor chain and its instrument noise (one source).

    The deterministic chain is ``diagnosis.sensor`` when set, else ``campaign.sensor``'s;
    the instrument's noise terms come from one place,
    :func:`mooredsim.campaign.instrument.instrument_noise` (the manifest, else
    ``campaign.sensor``'s datasheet figures, else the estimate from the measured
    ``records``).  ``diagnosis.sensor`` cannot carry noise terms (a ValueError names the
    key and where it belongs).  Returns (sensor configuration, instrument noise)."""
    from mooredsim.campaign.chain import FIELD_KEYS, deterministic_sensor
    from mooredsim.campaign.instrument import NOISE_KEYS, chain_with_noise, instrument_noise

    base = dict((cfg.get("campaign") or {}).get("sensor") or {})
    if diagnosis_sensor is not None:
        bad = sorted(set(diagnosis_sensor) & set(NOISE_KEYS + FIELD_KEYS + ("noise_estimate",)))
        if bad:
            raise ValueError(f"diagnosis.sensor.{bad[0]}: the instrument's noise and sampling are set in one place, "
                             f"campaign.sensor.{bad[0]} (or the campaign manifest, or estimated from the records); "
                             "diagnosis.sensor holds the deterministic chain only")
    det = deterministic_sensor(diagnosis_sensor if diagnosis_sensor is not None else base)
    noise = instrument_noise(base, manifest, records)
    return chain_with_noise(det, noise), noise


def _params_text(params: dict) -> str:
    return ", ".join(f"{k} = {v:.3g}" for k, v in params.items())


def summary_of(d: Diagnosis) -> dict:
    """Headline numbers (JSON-ready)."""
    out = {
        "verdict": d.ranking.verdict,
        "text": d.text,
        "joint_error_baseline": d.history[0]["joint_error"],
        "noise_floor": d.history[0]["noise_floor"],
        "n_features": d.ranking.n_features,
        "hours": d.setup.hour_ids,
        "seeds": d.setup.seeds,
        "bands": [dataclasses.asdict(b) for b in d.setup.bands],
        "natural_periods_s": {k: 1.0 / v for k, v in getattr(d.setup, "natural_hz", {}).items()},
        "ranking": d.ranking.to_dict(),
        "history": d.history,
    }
    if d.dosed_error is not None:
        out["joint_error_dosed"] = d.dosed_error
    if d.bha is not None:
        z = d.bha["deficit_z"]
        worst = z.where(np.isfinite(z)).mean("hour").to_series().sort_values(ascending=False)
        out["bha_joint_mean"] = float(d.bha["bha_joint"].mean())
        out["bha_joint_floor_mean"] = float(d.bha["bha_joint_floor_mean"].mean())
        out["bha_largest_deficits_z"] = {str(k): float(v) for k, v in worst.head(5).items() if np.isfinite(v)}
    if d.calibration:
        c = {k: v for k, v in d.calibration.items() if k not in ("effects", "sensor", "residual_z")}
        out["calibration"] = c
        out["joint_error_calibrated"] = d.calibration["error_after"]
        out["error_reduction"] = 1.0 - d.calibration["error_after"] / d.history[0]["joint_error"]
    return out


#: the files :func:`write_diagnosis` writes in its folder (the figures with ``figures``);
#: the diagnose rule declares each of them as an output
OUTPUT_FILES = ("residual_map.nc", "residual_table.csv", "ranking.csv", "signatures.nc", "diagnosis.json",
                "diagnosis.txt", "history.csv", "bha_deficits.nc", "bha_deficits.csv")
FIGURE_FILES = ("residual_map.png", "ranking.png", "history.png")


def write_diagnosis(d: Diagnosis, outdir, *, figures: bool = True) -> dict:
    """Write the diagnosis outputs under ``outdir`` (:data:`OUTPUT_FILES`, and
    :data:`FIGURE_FILES` with ``figures``), each atomically.  Nothing is read: the
    ``history.csv`` written is the ledger of this run's model versions
    (:func:`mooredsim.diagnosis.history.run_ledger`); the history across runs is built by
    ``mooredsim diagnosis-history`` from such files."""
    out = Path(outdir)
    paths = {
        "residual_map": out / "residual_map.nc", "residual_table": out / "residual_table.csv",
        "ranking": out / "ranking.csv", "signatures": out / "signatures.nc", "summary": out / "diagnosis.json",
        "text": out / "diagnosis.txt", "history": out / "history.csv",
    }
    rmap = d.rmap.copy()
    rmap.attrs.update(verdict=d.ranking.verdict)
    write_netcdf(rmap, paths["residual_map"])
    write_csv(Z.residual_table(d.rmap), paths["residual_table"])
    write_csv(d.ranking.table, paths["ranking"])
    S = d.signatures.to_dataset(name="signature")
    S = S.drop_vars([c for c in ("feature_channel", "feature_band") if c in S.coords])
    write_netcdf(S, paths["signatures"])
    write_json(d.summary, paths["summary"])
    if d.bha is not None:
        paths["bha_deficits"] = out / "bha_deficits.nc"
        write_netcdf(d.bha, paths["bha_deficits"])
        write_csv(d.bha[["bha", "floor_mean", "floor_std", "deficit_z"]].to_dataframe().reset_index(),
                  out / "bha_deficits.csv")
        paths["bha_table"] = out / "bha_deficits.csv"
    from mooredsim.io.atomic import atomic_path

    with atomic_path(paths["text"]) as tmp:
        tmp.write_text(d.text + "\n")
    hist = H.run_ledger(d.history)
    write_csv(hist, paths["history"])
    if figures:
        from mooredsim.plots import diagnosis as P

        paths["fig_residual_map"] = out / "residual_map.png"
        paths["fig_ranking"] = out / "ranking.png"
        paths["fig_history"] = out / "history.png"
        P.plot_residual_map(d.rmap, paths["fig_residual_map"], bands=d.setup.bands)
        P.plot_ranking(d.ranking, paths["fig_ranking"])
        P.plot_history(hist, paths["fig_history"])
    return {k: str(v) for k, v in paths.items()}


def catalog_row_for(cfg: dict, config_id=None):
    """The mooring configuration of the model: ``config_id`` or the catalog's Opt. 1."""
    from mooredsim.catalog.design import build_catalog

    cat = build_catalog(cfg)
    if config_id is None:
        try:
            from mooredsim.catalog.design import find_config

            ref = (cfg.get("catalog", {}).get("reference") or {})
            spec = ref.get("opt1") or next(iter(ref.values()), None)
            config_id = find_config(cat, spec) if spec else 0
        except Exception as err:  # a missing reference is not fatal: say which row is used
            log.warning("diagnosis: catalog reference not usable (%s); using config_id 0", err)
            config_id = 0
    rows = cat[cat["config_id"] == int(config_id)]
    if rows.empty:
        raise ValueError(f"diagnosis.catalog_config_id = {config_id}: not in the catalog (0..{len(cat) - 1})")
    return rows.iloc[0]


@blas_single_thread
def diagnose_campaign(cfg: dict, hydro_path, campaign_folder, outdir, *, diagnosis_cfg: dict | None = None,
                      summary_path=None, figures: bool = True, optimum_json=None,
                      workers: int = 1) -> dict:
    """Load database and campaign, diagnose, write the outputs; returns the summary.

    The files read are ``hydro_path``, the campaign folder, the tables the
    configuration names (``cfg`` as loaded by :func:`mooredsim.config.load_config`) and
    ``optimum_json``; nothing under ``outdir`` or elsewhere is read, so the outputs
    depend on these inputs only (the ``timestamp`` column of the history aside).

    ``workers``: processes of the model runs (the rule's ``threads``); the numbers do not
    depend on it.

    The diagnosed mooring configuration is ``diagnosis.catalog_config_id`` when set, else
    the calibrated optimum of the select stage (``optimum_json``, its
    ``optimum_config_id``) when given — the diagnosis then asks what the *calibrated*
    model still gets wrong —, else the paper's Opt. 1 (``catalog.reference.opt1``).
    """
    from mooredsim.campaign.load import load_campaign
    from mooredsim.hydro import load_database

    st = settings(diagnosis_cfg)
    hydro = load_database(hydro_path)
    dt = float(cfg["simulation"]["dt_s"])
    camp = (load_campaign(campaign_folder, dt) if st["min_duration_s"] is None
            else load_campaign(campaign_folder, dt, min_duration_s=float(st["min_duration_s"])))
    hours = campaign_hours(camp)
    dur = min(max(seg.sizes["time"] - 1 for seg in (camp.segments.get(h["hour_id"]) or [camp.records[h["hour_id"]]]))
              for h in hours) * dt
    config_id = st["catalog_config_id"]
    if config_id is None and optimum_json:
        config_id = int(json.loads(Path(optimum_json).read_text())["optimum_config_id"])
    row = catalog_row_for(cfg, config_id)
    records = {h["hour_id"]: max(camp.segments.get(h["hour_id"]) or [camp.records[h["hour_id"]]],
                                 key=lambda r: r.sizes["time"]) for h in hours}
    sensor_cfg, noise = model_sensor_for(cfg, st["sensor"], camp.manifest, records)
    setup = build_setup(cfg, hydro, hours, row, seeds=seeds_for(cfg, int(st["n_seeds"])),
                        sensor_cfg=sensor_cfg, duration_s=dur, segment_s=st["segment_s"])
    setup.instrument = noise  # type: ignore[attr-defined]
    measured = measured_features(camp, setup)
    d = diagnose(setup, measured, alpha=float(st["alpha"]), do_calibrate=bool(st["calibrate"]),
                 max_evals=int(st["max_evals"]), max_evals_shape=int(st["max_evals_shape"]), candidate_names=st["candidates"],
                 user_modules=cfg["simulation"].get("user_effect_modules") or (),
                 hour_events=[h.get("event", "") for h in hours],
                 separation=st["separation"], tie_break=st["tie_break"],
                 measured_records={h: records[h] for h in setup.hour_ids}, workers=workers)
    # the instrument's noise terms of the model and where each came from
    d.summary["instrument"] = {k: noise[k] for k in ("noise_density", "drift_density", "source", "estimate")}
    write_diagnosis(d, outdir, figures=figures)
    if summary_path:
        write_json(d.summary, summary_path)
    return d.summary

