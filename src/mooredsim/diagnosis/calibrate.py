"""Add it: calibrate the named effect — its strength and its shape parameters.

The joint error ``J(θ)`` is the mean of z² over hours and features (noise-floor units,
:func:`mooredsim.diagnosis.residuals.joint_error`) between the measurement and the model
with the candidate at parameters θ, from solver runs over the setup's seeds (common
random numbers: the same seeds for every θ, so ``J`` is a smooth function of θ rather
than a noisy one; the noise scale σ stays the baseline's, so errors of different model
versions are comparable).  Two stages, every evaluation recorded:

1. **strength**: ``J`` is minimised over the strength's bounds by Brent's bounded
   scalar method (``scipy.optimize.minimize_scalar(method="bounded")``; Brent 1973,
   *Algorithms for minimization without derivatives*, Ch. 5), with at most
   ``max_evals`` evaluations, the shape parameters at their defaults.  The linearised
   amplitude of the ranking gives the Gauss–Newton prediction ``v₀ = off + a (dose −
   off)``, evaluated as well when it is not among Brent's points.
2. **shape** (candidates that declare :class:`~mooredsim.diagnosis.signatures.Parameter`
   s, e.g. the friction law's regularisation speed): a bounded Nelder–Mead search
   (Nelder & Mead 1965, Comput. J. 7, 308; bounds as in Gao & Han 2012, Comput. Optim.
   Appl. 51, 259, ``scipy.optimize.minimize(method="Nelder-Mead", bounds=…)``) over
   *all* the candidate's parameters jointly — the strength and each shape parameter —
   in coordinates scaled to the unit interval of their bounds (on ``log(value)`` for
   the positive scale parameters flagged ``log``), started at the stage-1 optimum with
   an initial simplex of a quarter of each range, at most ``max_evals_shape``
   evaluations.  A derivative-free simplex is used because ``J`` comes from solver
   runs (no gradient) and, for stick–slip or fender contact, has kinks.

A model run that fails (e.g. an unstable integration at an extreme of the bounds) counts
as ``J = ∞`` and is recorded with its reason.  A candidate without a strength (the
sensor's gravity leakage) is evaluated on/off.
"""

from __future__ import annotations

import logging
import math

import numpy as np
import xarray as xr
from scipy.optimize import minimize, minimize_scalar

from . import residuals as Z
from .signatures import Candidate, Setup, SignatureError, simulate_features

log = logging.getLogger("mooredsim")


def error_of(setup: Setup, measured: xr.DataArray, sigma: xr.DataArray, effects, sensor_cfg,
             *, user_modules=()) -> tuple[float, xr.DataArray]:
    """(joint error, model features) of one model version against the measurement."""
    F = simulate_features(setup, effects, sensor_cfg, user_modules=user_modules)
    return Z.joint_error(Z.residual_z(measured, F, sigma)), F


def _to_unit(value: float, lo: float, hi: float, log_scale: bool) -> float:
    if log_scale:
        return (math.log(value) - math.log(lo)) / (math.log(hi) - math.log(lo))
    return (value - lo) / (hi - lo)


def _from_unit(u: float, lo: float, hi: float, log_scale: bool) -> float:
    u = min(max(float(u), 0.0), 1.0)
    if log_scale:
        return float(math.exp(math.log(lo) + u * (math.log(hi) - math.log(lo))))
    return float(lo + u * (hi - lo))


def parameter_space(candidate: Candidate) -> list[tuple[str, float, float, bool]]:
    """The searched parameters ``(name, lo, hi, log)``: the strength first (linear
    scale: its range includes "off"), then the declared shape parameters."""
    out = []
    if candidate.parameter is not None:
        lo, hi = candidate.bounds
        out.append((candidate.parameter, float(lo), float(hi), False))
    out += [(p.name, float(p.bounds[0]), float(p.bounds[1]), bool(p.log)) for p in candidate.shape]
    return out


def calibrate(setup: Setup, measured: xr.DataArray, sigma: xr.DataArray, candidate: Candidate, *,
              amplitude: float | None = None, error_before: float | None = None, max_evals: int = 10,
              max_evals_shape: int = 0, user_modules=(), start: dict | None = None) -> dict:
    """Calibrate ``candidate`` (module docstring); returns a dict (JSON-ready).

    Keys: candidate, effect, parameter, value (calibrated strength), bounds, predicted
    (Gauss–Newton start), parameters (every calibrated parameter, name → value),
    parameter_bounds (name → [lo, hi]), error_before, error_after, error_strength_only
    (the stage-1 optimum), evaluations (list of {stage, params, error[, failed]}, in
    order), effects (the calibrated effects mapping), sensor (the calibrated sensor
    config), config_line (what ``mooredsim add-effect`` writes), n_parameters (how many
    were calibrated) and residual_z (the residual (hour, feature) of the measurement
    against the calibrated model, noise-floor units; an xarray object, not JSON, used by
    the tie-break :func:`mooredsim.diagnosis.rank.compare_calibrated`; None when every
    run failed).

    ``start``: the result of an earlier strength-only calibration of the same candidate
    on the same setup (the tie-break's screen): its evaluations are stage 1 (no solver
    run is repeated) and stage 2 starts at its optimum.
    """
    if error_before is None:
        error_before, _ = error_of(setup, measured, sigma, setup.effects, setup.sensor_cfg, user_modules=user_modules)
    evals: list[dict] = []
    cache: dict[tuple, float] = {}
    feats: dict[tuple, xr.DataArray] = {}
    shape0 = {p.name: float(p.default) for p in candidate.shape if p.default is not None}
    missing = [p.name for p in candidate.shape if p.default is None]
    if missing:
        raise SignatureError(f"candidate {candidate.name!r}: shape parameter(s) {missing} need a default "
                             "(the start of the calibration)")

    def key_of(strength, shape):
        return (None if strength is None else round(float(strength), 12),
                tuple(sorted((k, round(float(v), 12)) for k, v in shape.items())))

    def J(strength, shape, stage):
        key = key_of(strength, shape)
        if key in cache:
            return cache[key]
        eff, sen = candidate.apply(setup.effects, setup.sensor_cfg, strength, shape)
        params = {} if candidate.parameter is None else {candidate.parameter: float(strength)}
        params.update({k: float(v) for k, v in shape.items()})
        rec = {"stage": stage, "params": params}
        try:
            err, F = error_of(setup, measured, sigma, eff, sen, user_modules=user_modules)
            feats[key] = F
        except SignatureError as e:
            err = math.inf
            rec["failed"] = str(e)
            log.warning("calibrate %s at %s: model run failed (%s); counted as J = inf", candidate.name, params, e)
        rec["error"] = float(err)
        evals.append(rec)
        cache[key] = float(err)
        log.info("calibrate %s: %s -> joint error %.3f", candidate.name, params, err)
        return float(err)

    predicted = None
    known_resid: dict = {}
    if start is not None:
        if start.get("candidate") != candidate.name:
            raise SignatureError(f"calibrate {candidate.name!r}: start is a calibration of {start.get('candidate')!r}")
        if candidate.parameter is None:
            raise SignatureError(f"calibrate {candidate.name!r}: start needs a candidate with a strength")
        for e in start["evaluations"]:
            sp = {k: v for k, v in e["params"].items() if k != candidate.parameter}
            key = key_of(e["params"][candidate.parameter], sp)
            evals.append(dict(e))
            cache[key] = float(e["error"])
        known_resid[key_of(start["value"], {k: v for k, v in start["parameters"].items()
                                            if k != candidate.parameter})] = start.get("residual_z")
        predicted = start.get("predicted")
    if candidate.parameter is None:
        err = J(None, {}, "on")
        best_v, best_shape, best_err = None, {}, err
        stage1_err = err
    else:
        lo, hi = candidate.bounds
        off = candidate.off if candidate.off is not None else 0.0
        if start is None:
            if amplitude is not None and np.isfinite(amplitude):
                predicted = float(np.clip(off + amplitude * (candidate.dose - off), lo, hi))
            minimize_scalar(lambda v: J(float(v), shape0, "strength"), bounds=(lo, hi), method="bounded",
                            options={"maxiter": int(max_evals), "xatol": 1e-3 * (hi - lo)})
            if predicted is not None:  # the Gauss–Newton guess, if not among Brent's points
                J(predicted, shape0, "strength")
        s1 = min((e for e in evals if e["stage"] == "strength"), key=lambda e: e["error"])
        best_v, best_shape, best_err = s1["params"][candidate.parameter], dict(shape0), s1["error"]
        stage1_err = best_err
        space = parameter_space(candidate)
        if candidate.shape and int(max_evals_shape) > 0 and np.isfinite(best_err):
            x0 = np.array([_to_unit(best_v if name == candidate.parameter else shape0[name], a, b, lg)
                           for name, a, b, lg in space])
            simplex = [x0]
            for i in range(len(x0)):
                x = x0.copy()
                x[i] = x[i] + 0.25 if x[i] + 0.25 <= 1.0 else x[i] - 0.25
                simplex.append(x)

            def Ju(u):
                vals = {name: _from_unit(ui, a, b, lg) for ui, (name, a, b, lg) in zip(u, space)}
                strength = vals.pop(candidate.parameter)
                return J(strength, vals, "shape")

            minimize(Ju, x0, method="Nelder-Mead", bounds=[(0.0, 1.0)] * len(x0),
                     options={"maxfev": int(max_evals_shape), "initial_simplex": np.array(simplex),
                              "xatol": 1e-3, "fatol": 1e-3})
            best = min(evals, key=lambda e: e["error"])
            if best["error"] < best_err:
                best_err = best["error"]
                best_v = best["params"][candidate.parameter]
                best_shape = {k: v for k, v in best["params"].items() if k != candidate.parameter}
    eff, sen = candidate.apply(setup.effects, setup.sensor_cfg, best_v, best_shape)
    from .config_writer import effect_line

    line = (effect_line(candidate.effect, candidate.effect_params(best_v, best_shape), 0).strip()
            if candidate.effect else None)
    params = {} if candidate.parameter is None else {candidate.parameter: best_v}
    params.update(best_shape)
    F_best = feats.get(key_of(best_v, best_shape))
    resid_best = (Z.residual_z(measured, F_best, sigma) if F_best is not None
                  else known_resid.get(key_of(best_v, best_shape)))
    return {
        "candidate": candidate.name, "effect": candidate.effect, "parameter": candidate.parameter,
        "value": best_v, "bounds": list(candidate.bounds) if candidate.bounds else None,
        "parameters": params,
        "parameter_bounds": {name: [a, b] for name, a, b, _ in parameter_space(candidate)},
        "predicted": predicted, "error_before": float(error_before), "error_after": float(best_err),
        "error_strength_only": float(stage1_err),
        "evaluations": evals, "effects": eff, "sensor": sen, "config_line": line,
        "n_parameters": len(params),
        "residual_z": resid_best,
    }
