"""Candidate effects and their signatures, computed by the solver itself.

A :class:`Setup` holds what every model run of the diagnosis shares: the validated
config (its ``simulation.effects`` is *the model*), the hydrodynamic database, the
hours (hour records of :func:`mooredsim.config.hours.hour_record`), the mooring
configuration (plan from each hour, one catalog row), the seeds, the bands, the
analysis settings and the model's sensor chain (:mod:`mooredsim.campaign.sensor`).

:func:`simulate_features` runs the solver (:func:`mooredsim.solver.run.run_case`) for
every (hour, seed), passes each run through the sensor chain
(:func:`mooredsim.campaign.sensor.imu_measure`) exactly as the measurement was, and
returns the features ``(seed, hour, feature)`` of :mod:`mooredsim.diagnosis.residuals`.

The candidate library (:data:`LIBRARY`) lists, per candidate: the registered effect and
its parameters at the *dose* used for the signature, the strength parameter that the
calibration varies with its bounds, the value that means "absent" (``off``), whether
the change may take either sign (stiffness, pretension, sea level), the further
calibratable parameters of its functional form with their bounds (:class:`Parameter`:
the friction law's regularisation speed, the quadratic part of the roll damping, the
bound waves' cut-off frequency, the gusts' surface drag coefficient), or, for the
sensor candidate, the sensor-chain change.  The signature of candidate k is
``s_k = mean_seeds[F(model + dose_k) − F(model)] / (σ √(1 + 1/n_s))`` with the same
seeds (common random numbers) as the baseline, so that the wave realisation cancels.

A signature is itself a Monte Carlo estimate: with ``D_s = F_s(model + dose) −
F_s(model)`` its error variance is ``Σ var_s(D) / n_s``.  Its signal-to-noise ratio is
``SNR² = ‖mean_s D‖² / (Σ var_s(D) / n_s) − 1`` (the bias of ‖mean D‖² removed); a
signature with SNR below :data:`SIGNATURE_MIN_SNR` points in a direction dominated by
its own sampling error (cosine to the true direction ``SNR / √(1 + SNR²)`` < 0.95); when
both rungs of a candidate's ladder are below it, stronger doses (×3 from ``off``) are
added until one reaches it or the bound is reached (:func:`compute_signatures`).  This is what made slow drift at the study's
small sea states undetectable before: its dose-1 signature was pure sampling noise.
"""

from __future__ import annotations

import copy
import dataclasses
import logging
import multiprocessing as mp
from concurrent.futures import ProcessPoolExecutor
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Mapping

import numpy as np
import xarray as xr

from mooredsim.campaign.instrument import SENSOR_STREAM as _SENSOR_STREAM
from mooredsim.campaign.instrument import noise_rng
from mooredsim.effects import registry

from . import effects as _diagnosis_effects  # noqa: F401  (registers fender_hysteresis)
from . import residuals as Z
from .bands import Band

log = logging.getLogger("mooredsim")

#: random stream of the sensor noise: the one of the model's sensor chain
#: (:data:`mooredsim.campaign.instrument.SENSOR_STREAM`)
SENSOR_STREAM = _SENSOR_STREAM


#: smallest signal-to-noise ratio of a signature (module docstring): cosine 0.95 between
#: the estimated and the true signature direction
SIGNATURE_MIN_SNR = 3.0


class SignatureError(RuntimeError):
    """A model run of the diagnosis failed (names the hour, seed and effects)."""


@dataclass(frozen=True)
class Parameter:
    """A calibratable parameter of a candidate's functional form (beyond its strength).

    ``name`` is the effect parameter, ``bounds`` its calibration range (SI units of the
    effect's schema), ``default`` the value of the signature runs and the start of the
    calibration (None: the effect's default), ``log`` whether the search runs on
    ``log(value)`` (positive scale parameters such as a speed) or on the value itself
    (parameters whose range includes 0).
    """

    name: str
    bounds: tuple[float, float]
    default: float | None = None
    log: bool = True

    def __post_init__(self):
        lo, hi = self.bounds
        if not lo < hi:
            raise SignatureError(f"parameter {self.name!r}: bounds {self.bounds} must be increasing")
        if self.log and lo <= 0:
            raise SignatureError(f"parameter {self.name!r}: a log-scale search needs bounds > 0, got {self.bounds}")
        if self.default is not None and not lo <= self.default <= hi:
            raise SignatureError(f"parameter {self.name!r}: default {self.default} outside bounds {self.bounds}")


@dataclass(frozen=True)
class Candidate:
    """One candidate missing effect (see the module docstring)."""

    name: str
    description: str
    effect: str | None = None  # registered effect name (None: sensor-only candidate)
    parameter: str | None = None  # strength parameter varied by the calibration
    dose: float | None = None  # parameter value of the signature run
    off: float | None = None  # parameter value meaning "no change" (signed candidates)
    bounds: tuple[float, float] | None = None  # calibration bounds of ``parameter``
    params: dict = field(default_factory=dict)  # other parameters of the effect
    signed: bool = False
    sensor: dict | None = None  # sensor-chain change (sensor candidates)
    shape: tuple = ()  # further calibratable parameters (Parameter), searched with the strength

    def effect_params(self, value: float | None = None, shape: Mapping | None = None) -> dict:
        """The effect's parameters at strength ``value`` (None: the dose) and shape
        parameters ``shape`` (name → value; absent names are left to the effect's own
        default, which each :class:`Parameter`'s ``default`` restates)."""
        p = dict(self.params)
        unknown = set(shape or {}) - {par.name for par in self.shape}
        if unknown:
            raise SignatureError(f"candidate {self.name!r}: unknown shape parameter(s) {sorted(unknown)}; "
                                 f"declared: {[par.name for par in self.shape]}")
        p.update({k: float(v) for k, v in (shape or {}).items()})
        if self.parameter is not None:
            p[self.parameter] = float(self.dose if value is None else value)
        return p

    def apply(self, effects: Mapping, sensor_cfg: Mapping, value: float | None = None,
              shape: Mapping | None = None) -> tuple[dict, dict]:
        """(effects, sensor config) of the model with this candidate at ``value`` (dose)
        and shape parameters ``shape``."""
        eff = copy.deepcopy(dict(effects))
        sen = copy.deepcopy(dict(sensor_cfg))
        if self.effect is not None:
            eff[self.effect] = self.effect_params(value, shape)
        if self.sensor is not None:
            sen.update(self.sensor)
        return eff, sen

    def present_in(self, effects: Mapping, sensor_cfg: Mapping) -> bool:
        """True when the model already has this effect (then it is not a candidate)."""
        if self.effect is not None and self.effect in effects:
            cur = registry.get(self.effect).resolve(effects[self.effect])
            want = registry.get(self.effect).resolve(self.params)
            return all(cur.get(k) == v for k, v in want.items())
        if self.sensor is not None:
            from mooredsim.campaign.sensor import SENSOR_DEFAULTS

            return all(sensor_cfg.get(k, SENSOR_DEFAULTS.get(k)) == v for k, v in self.sensor.items())
        return False


#: The candidate library.  Doses are chosen as plausible values from the literature
#: (physics notes): friction μ 0.2–0.6 (rubber 0.3–0.6), hysteresis 0–20 %, roll
#: damping 3–10 % of critical (the quadratic part of Ikeda's damping is linearised at
#: the small roll rates of a moored ferry, B_eq = B₁ + √(8/π) σ_φ̇ B₂, so its strength
#: is the linear-equivalent fraction of critical), stiffness and pretension ±30–50 %,
#: sea level ±0.5 m (a third of the tidal range), current 0.3 m/s along the berth.
#: Slow drift's strength is the error factor of Newman's approximation, which neglects
#: the off-diagonal QTF and, in shallow water, the second-order set-down potential;
#: the full QTF exceeds Newman's estimate by several times at low difference
#: frequencies in shallow basins (Pinkster 1980, *Low frequency second order wave
#: exciting forces on floating structures*, PhD thesis TU Delft, Ch. 4; van der Molen
#: 2006, PhD thesis TU Delft, Ch. 3), hence bounds up to 20.
#:
#: Shape parameters (:class:`Parameter`, calibrated with the strength): the friction
#: law's regularisation speed v_reg (2 mm/s–5 cm/s; the lower bound keeps the
#: explicit integrator stable at dt = 0.2 s: the damping rate μR/(v_reg m) stays
#: below ~1/dt for the fender reactions R ≲ 2 MN of the study), the non-dimensional
#: quadratic roll damping B₂/(ρ∇B²) of Ikeda (0–0.2; Himeno 1981, Univ. Michigan
#: report 239, gives 0.01–0.1 for ship sections with bilge keels), the bound waves'
#: upper cut-off frequency (0.02–0.08 Hz), and the wind gusts' surface drag
#: coefficient κ of Davenport's spectrum (0.001–0.02; DNV-RP-C205 §2.3.2 gives
#: 0.001–0.005 over open sea, higher over a port's built-up shore).
#: The stick–slip candidate ``fender_stick_slip`` (:mod:`mooredsim.diagnosis.effects`):
#: strength the total dynamic friction force μ_d N at the fenders (dose 50 kN, ≈ μ_d
#: 0.2 of a mean reaction of 250 kN; bounds 0–300 kN), shape the stiction ratio μ_s/μ_d
#: (1–3; 1 is a Coulomb law without stiction) and the Stribeck speed (2 mm/s–5 cm/s).
LIBRARY: dict[str, Candidate] = {c.name: c for c in (
    Candidate("slow_drift", "slowly varying wave drift (Newman)", "slow_drift", "strength", 1.0, 0.0, (0.0, 20.0)),
    Candidate("infragravity", "bound infragravity long waves (set-down)", "bound_long_waves", "strength",
              1.0, 0.0, (0.0, 30.0), shape=(Parameter("f_max_hz", (0.02, 0.08), 0.04),)),
    Candidate("wind_gusts", "wind with Davenport gusts", "wind", "strength", 1.0, 0.0, (0.0, 4.0),
              params={"gusts": True, "spectrum": "davenport"},
              shape=(Parameter("kappa", (0.001, 0.02), 0.003),)),
    Candidate("fender_friction", "Coulomb friction on the fender faces (smoothed)", "fender_coulomb_friction",
              "mu", 0.8, 0.3, (0.0, 1.5), signed=True, shape=(Parameter("v_reg_ms", (0.002, 0.05), 0.01),)),
    Candidate("fender_stick_slip", "Stribeck friction with stiction at the fender faces (stick-slip)",
              "fender_stick_slip", "dynamic_force_N", 5.0e4, 0.0, (0.0, 3.0e5),
              shape=(Parameter("stiction_ratio", (1.0, 3.0), 1.5, log=False),
                     Parameter("stribeck_velocity_ms", (0.002, 0.05), 0.01))),
    Candidate("fender_hysteresis", "fender unloading hysteresis", "fender_hysteresis", "fraction",
              0.2, 0.0, (0.0, 0.2)),
    Candidate("roll_damping", "quadratic roll damping (Ikeda), linear-equivalent fraction of critical",
              "quadratic_roll_damping", "linear_fraction_critical", 0.03, 0.0, (0.0, 0.2),
              shape=(Parameter("b2_nondim", (0.0, 0.2), 0.0, log=False),)),
    Candidate("mooring_stiffness", "error of the line load-elongation stiffness", "mooring_stiffness_error",
              "factor", 1.4, 1.0, (0.4, 2.5), signed=True),
    Candidate("pretension", "error of the line pretensions", "pretension_error", "factor", 1.5, 1.0,
              (0.3, 2.0), signed=True),
    Candidate("sea_level", "sea level offset", "sea_level_offset", "offset_m", 0.5, 0.0, (-1.5, 1.5), signed=True),
    Candidate("current", "current along the berth, quadratic drag", "current", "speed_ms", 0.3, 0.0, (0.0, 1.2),
              params={"direction_deg": 0.0}),
    Candidate("gravity_leakage", "gravity leaking into the accelerometers through roll and pitch",
              sensor={"gravity_leakage": True}),
)}


def register_candidate(candidate: Candidate, *, replace: bool = False) -> Candidate:
    """Add a candidate to :data:`LIBRARY` (a user effect module calls this at import,
    next to :func:`mooredsim.effects.registry.register`, so that listing the module in
    ``simulation.user_effect_modules`` makes its effect a candidate of the diagnosis)."""
    if candidate.name in LIBRARY and not replace and LIBRARY[candidate.name] != candidate:
        raise SignatureError(f"candidate {candidate.name!r} is already in the library")
    if "@" in candidate.name:
        raise SignatureError(f"candidate name {candidate.name!r} must not contain '@'")
    if candidate.parameter is not None and (candidate.dose is None or candidate.bounds is None):
        raise SignatureError(f"candidate {candidate.name!r}: a strength parameter needs a dose and bounds")
    LIBRARY[candidate.name] = candidate
    return candidate


@dataclass
class Setup:
    """Everything the diagnosis runs share (module docstring)."""

    cfg: dict
    hydro: xr.Dataset
    hours: list[dict]
    catalog_row: Mapping
    seeds: list[int]
    bands: list[Band]
    analysis_cfg: dict
    sensor_cfg: dict = field(default_factory=dict)
    targeted: bool = True

    @property
    def effects(self) -> dict:
        return dict(self.cfg["simulation"].get("effects") or {})

    @property
    def hour_ids(self) -> list[str]:
        return [str(h["hour_id"]) for h in self.hours]


def _sensor_rng(seed: int, hour_index: int) -> np.random.Generator:
    return noise_rng(seed, hour_index)


def measured_record(run: xr.Dataset, sensor_cfg: Mapping, seed: int, hour_index: int) -> xr.DataArray:
    """A solver run as the IMU reports it (:func:`mooredsim.campaign.sensor.imu_measure`),
    its noise drawn from :func:`mooredsim.campaign.instrument.noise_rng` of (seed, hour
    index): for a model chain the numbers of :func:`mooredsim.campaign.chain.model_record`."""
    from mooredsim.campaign.chain import SETTING_KEYS
    from mooredsim.campaign.sensor import imu_measure

    sensor_b = np.asarray(run.attrs.get("sensor_B_m", (0.0, 0.0, 0.0)), float)
    cfg = {k: v for k, v in dict(sensor_cfg).items() if k not in SETTING_KEYS}
    return imu_measure(run["motion"], sensor_b, cfg, rng=_sensor_rng(seed, hour_index),
                       acc_body=run["acceleration_sensor"])


def run_hour(setup: Setup, hour: Mapping, seed: int, effects: Mapping, user_modules=()) -> xr.Dataset:
    """One solver run of ``hour`` and ``seed`` with the model's effects replaced by ``effects``."""
    from mooredsim.solver.run import run_case

    cfg = copy.deepcopy(setup.cfg)
    cfg["simulation"]["effects"] = copy.deepcopy(dict(effects))
    if user_modules:
        cfg["simulation"]["user_effect_modules"] = list(
            dict.fromkeys(list(cfg["simulation"].get("user_effect_modules") or []) + list(user_modules)))
    run = run_case(cfg, setup.hydro, hour["plan"], setup.catalog_row, dict(hour), int(hour["hour_index"]), int(seed))
    if run.attrs.get("failed"):
        raise SignatureError(
            f"model run failed for hour {hour['hour_id']}, seed {seed}, effects {sorted(effects)}: "
            f"{run.attrs.get('failure_reason')}")
    return run


def _hour_features(setup: Setup, hour: Mapping, seed: int, effects: Mapping, sensor_cfg: Mapping,
                   user_modules, keep_record: bool):
    """(features, sensed record or None) of one (hour, seed) model run: the unit of work
    of :func:`simulate_features`, run in the calling process or in a worker."""
    run = run_hour(setup, hour, seed, effects, user_modules)
    rec = measured_record(run, sensor_cfg, seed, int(hour["hour_index"]))
    feats = Z.record_features(rec, setup.bands, setup.analysis_cfg, targeted=setup.targeted)
    return feats, (rec if keep_record else None)


#: the active worker pool of :func:`worker_pool` (executor, the database it shares)
_POOL: dict = {}
#: the hydrodynamic database of a worker process (set by its initializer)
_WORKER_HYDRO: list = []


#: the BLAS limit of a worker process, held for its lifetime (:func:`_init_worker`)
_WORKER_BLAS: list = []


def _init_worker(hydro) -> None:
    """Worker initializer: the shared database, and every BLAS library on one thread for
    the worker's lifetime (a forked worker inherits the parent's limit, a spawned one
    would start with the ``OPENBLAS_NUM_THREADS`` Snakemake gives the rule: its
    ``threads``)."""
    from mooredsim._env import single_thread_blas

    _WORKER_HYDRO[:] = [hydro]
    _WORKER_BLAS[:] = [single_thread_blas(preload=("scipy.linalg",))]


def _worker_task(light: Setup, hour, seed, effects, sensor_cfg, user_modules, keep_record):
    setup = dataclasses.replace(light, hydro=_WORKER_HYDRO[0])
    return _hour_features(setup, hour, seed, effects, sensor_cfg, user_modules, keep_record)


@contextmanager
def worker_pool(setup: Setup, workers: int):
    """Run the model runs of :func:`simulate_features` on ``workers`` processes.

    Inside the ``with`` block every :func:`simulate_features` call on a setup sharing
    ``setup.hydro`` (the setup itself, or a copy with other seeds or effects) sends its
    (seed, hour) runs to a :class:`concurrent.futures.ProcessPoolExecutor`: the
    signature runs, the baseline and every calibration evaluation.  Each run is a pure
    function of (config, effects, hour, seed) — the wave realisation and the sensor
    noise come from seeded streams (conventions) and the numba kernels are
    deterministic — and the results are assembled in the serial (submission) order,
    never in completion order, and every worker's BLAS runs on one thread
    (:func:`_init_worker`), so the numbers are bit-identical to ``workers = 1`` (tested).  Workers are forked (POSIX
    ``fork`` context: the database and the compiled kernels are inherited, not
    pickled; ``spawn`` where fork does not exist, the database then pickled once per
    worker); a task carries the small rest of the setup (config, hour, effects).
    ``workers <= 1`` runs serially in the calling process.
    """
    workers = int(workers)
    if workers <= 1 or _POOL:
        yield None
        return
    methods = mp.get_all_start_methods()
    ctx = mp.get_context("fork" if "fork" in methods else "spawn")
    with ProcessPoolExecutor(max_workers=workers, mp_context=ctx, initializer=_init_worker,
                             initargs=(setup.hydro,)) as ex:
        _POOL.update(executor=ex, hydro=setup.hydro, workers=workers)
        try:
            yield ex
        finally:
            _POOL.clear()


def simulate_features(setup: Setup, effects: Mapping | None = None, sensor_cfg: Mapping | None = None,
                      *, user_modules=(), records: dict | None = None) -> xr.DataArray:
    """Features ``(seed, hour, feature)`` of the model (default: the setup's effects).

    ``records``: when a dict is given, the sensed records are stored in it as
    ``records[hour_id][seed]`` (for the BHA of the paper's PDFs).  Inside
    :func:`worker_pool` the (seed, hour) runs go to the pool's processes; the result
    is the same, bit for bit.
    """
    effects = setup.effects if effects is None else effects
    sensor_cfg = setup.sensor_cfg if sensor_cfg is None else sensor_cfg
    keep = records is not None
    tasks = [(seed, hour) for seed in setup.seeds for hour in setup.hours]
    ex = _POOL.get("executor") if _POOL.get("hydro") is setup.hydro else None
    if ex is not None and len(tasks) > 1:
        light = dataclasses.replace(setup, hydro=None)
        futs = [ex.submit(_worker_task, light, hour, seed, dict(effects), dict(sensor_cfg), tuple(user_modules),
                          keep) for seed, hour in tasks]
        try:
            results = [f.result() for f in futs]
        except BaseException:
            for f in futs:
                f.cancel()
            raise
    else:
        results = [_hour_features(setup, hour, seed, effects, sensor_cfg, user_modules, keep) for seed, hour in tasks]
    per_seed = []
    it = iter(zip(tasks, results))
    for seed in setup.seeds:
        per_hour = {}
        for hour in setup.hours:
            (_, h), (feats, rec) = next(it)
            if records is not None:
                records.setdefault(str(h["hour_id"]), {})[seed] = rec
            per_hour[str(h["hour_id"])] = feats
        per_seed.append(Z.stack_features(per_hour))
    out = xr.concat(per_seed, "seed").assign_coords(seed=list(setup.seeds))
    return out.transpose("seed", "hour", "feature")


def candidates_for(setup: Setup, library: Mapping[str, Candidate] | None = None) -> list[Candidate]:
    """The library's candidates that the model does not already contain."""
    lib = LIBRARY if library is None else library
    return [c for c in lib.values() if not c.present_in(setup.effects, setup.sensor_cfg)]


def next_dose(c: Candidate, dose: float, ratio: float = 3.0) -> float:
    """The dose ``ratio`` times as far from ``off`` as ``dose``, clipped to the bounds."""
    off = c.off if c.off is not None else 0.0
    lo, hi = c.bounds
    return float(np.clip(off + ratio * (dose - off), lo, hi))


def dose_ladder(c: Candidate, ratio: float = 3.0, start: float | None = None) -> list[float | None]:
    """The doses of a candidate's signatures: ``start`` (default its dose) and
    ``off + ratio (start − off)`` (clipped to the bounds; a candidate without a
    strength has one signature)."""
    if c.parameter is None:
        return [None]
    d0 = float(c.dose if start is None else start)
    strong = next_dose(c, d0, ratio)
    return [d0] + ([strong] if abs(strong - d0) > 1e-12 else [])


def opposite_dose(c: Candidate) -> float | None:
    """For a signed candidate, the dose on the other side of ``off`` at the same
    distance, ``off − (dose − off)`` (a softer stiffness for a stiffer dose, a lower
    sea level for a higher one); None for an unsigned candidate or when that dose lies
    outside the open interval of the bounds (a clipped dose is not the mirror).

    Why: log band energies are not odd in a signed change.  Softening the lines by a
    factor 0.6 moves the moored natural frequencies (∝ √k) down by 23 % and into the
    more energetic low-frequency forcing, stiffening by 1.4 moves them up by 18 %; the
    resonant band energies change by different amounts and the energy moves into a
    different band, so ``−s(stiffer)`` is a poor model of ``s(softer)``.  A soft-line
    truth at factor 0.7 was named "sea level" in the diagnosis-2 sweep because the
    stiffness candidate had only stiffer signatures (docs/diagnosis.md).
    """
    if not c.signed or c.parameter is None or c.dose is None:
        return None
    off = c.off if c.off is not None else 0.0
    lo, hi = c.bounds
    m = float(off - (float(c.dose) - off))
    return m if lo < m < hi and abs(m - off) > 1e-12 else None


def signature_snr(diff: xr.DataArray) -> float:
    """Signal-to-noise ratio of a signature from its per-seed differences ``diff``
    ``(seed, hour, feature)`` (module docstring): ``√max(‖mean D‖² / (Σ var D / n) − 1, 0)``."""
    n = diff.sizes["seed"]
    v = np.asarray(diff.values, float)
    v = v[:, np.all(np.isfinite(v), axis=0)]
    num = float(np.sum(v.mean(axis=0) ** 2))
    den = float(np.sum(v.var(axis=0, ddof=1))) / n
    if den <= 0:
        return float("inf") if num > 0 else 0.0
    return float(np.sqrt(max(num / den - 1.0, 0.0)))


def signature_label(c: Candidate, dose: float | None) -> str:
    return c.name if dose is None else f"{c.name}@{dose:.4g}"


def compute_signatures(setup: Setup, baseline: xr.DataArray, candidates: list[Candidate], *,
                       sigma: xr.DataArray | None = None, user_modules=(), ratio: float = 3.0,
                       min_snr: float = SIGNATURE_MIN_SNR) -> tuple[xr.DataArray, list[Candidate]]:
    """Signatures ``(candidate, hour, feature)`` in noise-floor units, and one
    :class:`Candidate` per signature (its ``dose`` the dose of that signature).

    ``baseline`` is :func:`simulate_features` of the setup's model on the same seeds.
    Each candidate with a strength gets two signatures, at its dose and at
    :func:`dose_ladder`'s stronger dose: friction, stiffness or damping act
    nonlinearly on log band energies (a little friction damps, a lot of it sticks), so
    one dose's direction would not represent a stronger missing effect.  When both
    have a signal-to-noise ratio (:func:`signature_snr`) below ``min_snr``, the dose is
    stepped up by ``ratio`` (from ``off``) until one clears it or the bound is reached,
    and that dose and the rung above it are added (the low doses stay: log band
    energies are nonlinear in the strength, so a weak truth is best matched by a weak
    dose's direction when that one is not pure noise).  The signature labels are
    ``name@dose``; :func:`base_name` recovers the candidate.  The coordinate ``snr``
    holds each signature's SNR.  A signed candidate also gets the signature at its
    :func:`opposite_dose` (the other side of ``off``), since a signed change does not
    act oddly on log band energies.
    """
    import dataclasses

    if not candidates:
        raise SignatureError("no candidate to compute: every library effect is already in the model")
    sigma = Z.noise_scale(baseline) if sigma is None else sigma
    n = baseline.sizes["seed"]
    sigs, used, labels, snrs = [], [], [], []

    def diff_of(cd):
        eff, sen = cd.apply(setup.effects, setup.sensor_cfg)
        log.info("signature of %s (%s)", cd.name, cd.effect_params() if cd.effect else cd.sensor)
        F = simulate_features(setup, eff, sen, user_modules=user_modules)
        return (F - baseline) / (sigma * np.sqrt(1.0 + 1.0 / n))

    for c in candidates:
        doses = dose_ladder(c, ratio)
        done = {}
        for dose in doses:
            cd = c if dose is None else dataclasses.replace(c, dose=dose)
            done[dose] = diff_of(cd)
        if c.parameter is not None and max(signature_snr(D) for D in done.values()) < min_snr:
            dose = doses[-1]
            while True:  # step up until one signature clears its sampling noise
                nxt = next_dose(c, dose, ratio)
                if abs(nxt - dose) <= 1e-12:
                    break
                log.info("signature of %s at %s = %.4g: SNR %.2f < %.1f, dose stepped up to %.4g",
                         c.name, c.parameter, dose, signature_snr(done[dose]), min_snr, nxt)
                dose = nxt
                done[dose] = diff_of(dataclasses.replace(c, dose=dose))
                doses.append(dose)
                if signature_snr(done[dose]) >= min_snr:
                    nxt = next_dose(c, dose, ratio)
                    if abs(nxt - dose) > 1e-12:  # and the rung above it, as for the dose
                        done[nxt] = diff_of(dataclasses.replace(c, dose=nxt))
                        doses.append(nxt)
                    break
        opp = opposite_dose(c)
        if opp is not None and all(abs(opp - d) > 1e-12 for d in doses):
            # an extra rung: a mirrored dose the model cannot run (e.g. lines so soft that
            # no static equilibrium exists) is dropped with a warning, not fatal
            try:
                done[opp] = diff_of(dataclasses.replace(c, dose=opp))
                doses.append(opp)
            except SignatureError as err:
                log.warning("signature of %s at %s = %.4g (the opposite side of off) dropped: %s",
                            c.name, c.parameter, opp, err)
        for dose in doses:
            cd = c if dose is None else dataclasses.replace(c, dose=dose)
            D = done[dose]
            sigs.append(D.mean("seed"))
            snrs.append(signature_snr(D))
            used.append(cd)
            labels.append(signature_label(cd, dose))
    S = xr.concat(sigs, "candidate").assign_coords(
        candidate=labels, effect_candidate=("candidate", [c.name for c in used]),
        dose=("candidate", [np.nan if c.dose is None else float(c.dose) for c in used]),
        snr=("candidate", snrs))
    S = S.transpose("candidate", "hour", "feature")
    S.attrs.update(units="1", long_name="candidate signature in noise-floor units")
    return S, used


def base_name(label: str) -> str:
    """Candidate name of a signature label ``name@dose``."""
    return str(label).split("@", 1)[0]


def linearised_stiffness(setup: Setup, hour: Mapping, *, target_m: float = 0.01, target_rad: float = 1e-3) -> np.ndarray:
    """Linearised restoring stiffness of lines + fenders (6 × 6, SI) at the equilibrium.

    Computed with the solver's own static equilibrium
    (:func:`mooredsim.solver.equilibrium.solve_equilibrium`): the equilibrium is solved
    under small constant generalised forces ``±δF_j`` on each DoF, giving the compliance
    ``∂q/∂F`` by central differences; its inverse is the total stiffness, from which the
    database's hydrostatic stiffness is subtracted (``K_moor = K − C``).  ``δF_j`` is
    scaled in a first pass so that the displacement is about ``target_m`` (translations)
    or ``target_rad`` (rotations), inside the near-linear range of lines and fenders.
    """
    from mooredsim.mooring.layout import build_system
    from mooredsim.solver import codegen
    from mooredsim.solver.equilibrium import solve_equilibrium
    from mooredsim.solver.run import prepare_model, system_arrays

    cfg = setup.cfg
    hydro = setup.hydro
    model = prepare_model(hydro, float(cfg["simulation"]["dt_s"]), cfg["simulation"].get("radiation", "state_space"))
    system = build_system(cfg, hour["plan"], setup.catalog_row, float(hour.get("sea_level_m", 0.0)),
                          np.asarray(hydro.attrs["cog_ship_frame"], float))
    mod = codegen.integrator_module([])
    sa = system_arrays(system)
    eff_p, eff_off = np.zeros(0), np.zeros(1, np.int64)

    def q_of(F):
        q, _, _ = solve_equilibrium(mod, sa, model.Chs, sa["x_ref"], np.asarray(F, float), eff_p, eff_off)
        return q

    q0 = q_of(np.zeros(6))
    target = np.array([target_m] * 3 + [target_rad] * 3)
    comp = np.zeros((6, 6))
    for j in range(6):
        dF = 1e4 if j < 3 else 1e6
        for _ in range(2):  # rescale δF to the target displacement
            e = np.zeros(6)
            e[j] = dF
            dq = q_of(e) - q0
            if abs(dq[j]) > 0:
                dF *= target[j] / abs(dq[j])
        e = np.zeros(6)
        e[j] = dF
        comp[:, j] = (q_of(e) - q_of(-e)) / (2 * dF)
    K = np.linalg.inv(comp)
    return 0.5 * (K + K.T) - model.Chs
