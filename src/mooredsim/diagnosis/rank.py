"""Which effect is missing: a detection test, then a ranking of candidate signatures.

Inputs, all in noise-floor units (see :mod:`mooredsim.diagnosis.residuals`):

``r`` (hour, feature)
    the measured residual z;
``S`` (candidate, hour, feature)
    each candidate's signature — the mean over seeds of (model + a dose of the effect)
    − model, with common random numbers, scaled like ``r``;
``null`` (seed, hour, feature)
    leave-one-seed-out residuals: what ``r`` looks like when the model is right.

Method (band residual map and add-one-in signatures; the projection is the one-parameter least
squares fit of a linearised model, e.g. Bates & Watts 1988, *Nonlinear regression
analysis*, §2.1):

1. For each candidate k the residual is fitted by ``a_k s_k`` with ``a_k ≥ 0``
   (``a_k`` of either sign for a *signed* candidate such as a stiffness error).  The
   share of ‖r‖² it explains is ``e_k = (r·ŝ_k)² / ‖r‖²`` (0 when the sign is wrong).
2. Detection: under "model right" the projection ``r·ŝ_k`` has zero mean and variance
   ``v_k = Σ_h E[(r_h·ŝ_kh)²]``, estimated from the ν = n_seeds × n_hours null
   projections (and never below 1, the value for independent unit-variance features).
   A candidate is *detected* when ``z_k = r·ŝ_k / √v_k`` exceeds the one-sided Student-t
   quantile with ν degrees of freedom at ``α / m`` (Bonferroni over the m tests, a
   signed candidate counting twice; the t quantile accounts for v_k being estimated).
3. A global test of ‖r‖² says whether *anything* beyond the noise floor is there.  The
   features are correlated (one realised wave energy moves every wave-frequency band),
   so ‖r‖² is compared with a prediction bound from its own null sample: mean +
   t_{1−α, n−1} · sd · √(1 + 1/n) over the n null ‖r‖² (normal prediction interval,
   e.g. Hahn & Meeker 1991, *Statistical intervals*, §4.7), and never below the
   χ²_N quantile scaled by the null mean (independent features).

4. Separation from the runner-up (model selection between the two best one-parameter
   fits): the log-likelihood ratio of "r = a₁ s₁ + noise" against "r = a₂ s₂ + noise"
   (s₂ the best detected signature of *another* candidate) is ``½ (p₁² − p₂²)`` with the
   projections ``p_k = r·ŝ_k`` in noise units.  Its sampling variance, with the
   measurement noise ε of the null residuals and the delta method, is
   ``Var(p₁² − p₂²) ≈ 4 (p₁² v₁ + p₂² v₂ − 2 p₁ p₂ c₁₂)``, ``c₁₂ = Σ_h E[(ε_h·ŝ₁h)(ε_h·ŝ₂h)]``
   from the same null projections as v_k (a non-nested comparison in the manner of
   Vuong 1989, *Econometrica* 57, 307, with the variance taken from the seed-to-seed
   noise instead of the spread over features, which are correlated here).  The top
   candidate is named only when ``z_sep = (p₁² − p₂²) / √Var`` exceeds the one-sided
   t quantile at ``α`` with ν degrees of freedom; otherwise two candidates explain the
   residual equally well within its noise, none of them well (a functional form the
   library lacks, e.g. stick–slip friction matched by current and pretension in the
   diagnosis-2 sweep), and the verdict is ``"unexplained"`` with both named in the table
   (``separation_z``, ``runner_up``) and in the words.

5. Tie-break by calibration (:func:`compare_calibrated`, run by
   :mod:`mooredsim.diagnosis.run` when ``diagnosis.tie_break.method`` is ``calibrate``):
   where step 4 cannot separate the top candidate from its runner-up — or where it
   does but the runner-up's linear share is at least ``confirm_share`` of the top's
   (``Ranking.confirm``; the linear fits are first-order in each effect's dose and
   carry neither the curvature of a nonlinear effect nor the extrapolation of a dose
   far beyond the signature's, so near-equal shares are no evidence either way) — each
   of the contenders (``Ranking.contenders``, at most ``max_contenders``) is
   added and calibrated, and the discriminating experiment is "add it and watch the
   error fall": with the calibrated residuals ``r_k`` (hour, feature) in noise-floor
   units, the log-likelihood ratio of the best calibrated fit b against candidate k is
   ``λ_k = ½ (Σ r_k² − Σ r_b²) − (p_b − p_k)`` (p the number of calibrated parameters,
   the AIC-type correction of Vuong 1989, §5, for non-nested models of different
   size).  Both residuals share the same measurement noise ε, so
   ``r_k² − r_b² = Δ (r_k + r_b)`` with ``Δ = r_k − r_b`` = the difference of the two
   calibrated model means (known, no noise of the measurement in it): λ_k is *linear*
   in ε, ``∂λ_k/∂ε = Δ``, and its variance is ``Σ_h E[(Δ_h·ε_h)²]``, estimated from the
   null residuals as v_k of step 2 (never below ‖Δ‖², the value for independent unit
   features).  The best calibrated candidate is named when ``z_k = λ_k / √Var``
   exceeds the one-sided t quantile at ``α / (K − 1)`` (ν degrees of freedom, Bonferroni
   over the K − 1 comparisons) against every other contender; otherwise the verdict
   stays ``"unexplained"`` and the words list the candidates left with their
   calibrated errors.

Verdict: the best detected candidate; or, if none is detected, ``"unexplained"`` when
the global test fires and ``"nothing detectable"`` otherwise — never the best of bad
matches.  A detected candidate not separated from the runner-up (step 4) gives
``"unexplained"`` as well (``Ranking.ambiguous`` names the pair).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pandas as pd
import xarray as xr
from scipy import stats

NOTHING = "nothing detectable"
UNEXPLAINED = "unexplained"


class RankError(ValueError):
    """Residual, signatures and null residuals that do not fit together."""


@dataclass
class Ranking:
    """The outcome of :func:`detect_and_rank`.

    ``table`` has one row per candidate, best first: candidate, amplitude, explained
    (fraction of ‖r‖²), z, threshold, detected, p_value.  ``verdict`` is the top
    detected candidate's name, :data:`UNEXPLAINED` or :data:`NOTHING`.
    """

    table: pd.DataFrame
    verdict: str
    residual_norm2: float
    n_features: int
    global_statistic: float
    global_threshold: float
    global_detected: bool
    z_threshold: float
    alpha: float
    null_norm2: list = field(default_factory=list)
    verdict_signature: str | None = None  # the signature label behind the verdict (name@dose)
    separation_z: float | None = None  # z_sep of step 4 (None: no detected runner-up)
    separation_threshold: float | None = None
    ambiguous: tuple | None = None  # (top, runner-up) signature labels when not separated
    verdict_single: str | None = None  # the verdict without step 4 (for comparison)
    separation_alpha: float | None = None  # the α of step 4 (and of the tie-break)
    contenders: tuple | None = None  # signature labels not separated from the top one (top first)
    # True when the contenders are separated by step 4 but close in linear share
    # (``confirm_share``): step 5 then confirms or overturns the linear verdict
    confirm: bool = False
    confirm_share: float | None = None
    tie_break: dict | None = None  # outcome of step 5 (:func:`compare_calibrated` + calibrations)

    def to_dict(self) -> dict:
        return {
            "verdict": self.verdict,
            "verdict_signature": self.verdict_signature,
            "residual_norm2": self.residual_norm2,
            "n_features": self.n_features,
            "global_statistic": self.global_statistic,
            "global_threshold": self.global_threshold,
            "global_detected": self.global_detected,
            "z_threshold": self.z_threshold,
            "alpha": self.alpha,
            "null_norm2": list(self.null_norm2),
            "separation_z": self.separation_z,
            "separation_threshold": self.separation_threshold,
            "ambiguous": list(self.ambiguous) if self.ambiguous else None,
            "verdict_single": self.verdict_single,
            "separation_alpha": self.separation_alpha,
            "contenders": list(self.contenders) if self.contenders else None,
            "confirm": bool(self.confirm),
            "confirm_share": self.confirm_share,
            "tie_break": self.tie_break,
            "candidates": self.table.to_dict(orient="records"),
        }


def _check_labels(ref: xr.DataArray, da: xr.DataArray, what: str, ref_name: str) -> None:
    """RankError naming ``what`` when its hour or feature labels are not those of ``ref``."""
    for d in ("hour", "feature"):
        a, b = set(map(str, ref[d].values)), set(map(str, da[d].values))
        if a != b:
            raise RankError(f"{what}: {d} labels differ from {ref_name}: {sorted(a ^ b)[:5]}")


def _aligned(r: xr.DataArray, S: xr.DataArray, null: xr.DataArray):
    if set(r.dims) != {"hour", "feature"}:
        raise RankError(f"residual needs dims (hour, feature), got {r.dims}")
    if set(S.dims) != {"candidate", "hour", "feature"}:
        raise RankError(f"signatures need dims (candidate, hour, feature), got {S.dims}")
    if set(null.dims) != {"seed", "hour", "feature"}:
        raise RankError(f"null residuals need dims (seed, hour, feature), got {null.dims}")
    for name, da in (("signatures", S), ("null residuals", null)):
        _check_labels(r, da, name, "the residual's")
    S = S.sel(hour=r["hour"], feature=r["feature"]).transpose("candidate", "hour", "feature")
    null = null.sel(hour=r["hour"], feature=r["feature"]).transpose("seed", "hour", "feature")
    rv = np.asarray(r.transpose("hour", "feature").values, float)
    Sv = np.asarray(S.values, float)
    Nv = np.asarray(null.values, float)
    mask = np.isfinite(rv) & np.all(np.isfinite(Sv), axis=0) & np.all(np.isfinite(Nv), axis=0)
    if not mask.any():
        raise RankError("no finite feature common to residual, signatures and null")
    return rv, Sv, Nv, mask, [str(c) for c in S["candidate"].values]


def _base(label: str) -> str:
    return str(label).split("@", 1)[0]


def detect_and_rank(r: xr.DataArray, S: xr.DataArray, null: xr.DataArray, *, signed=(), alpha: float = 0.01,
                    separate: bool = True, separation_alpha: float | None = None,
                    max_contenders: int = 2, confirm_share: float | None = None) -> Ranking:
    """Detection test and ranking (module docstring).

    ``signed``: candidate names whose amplitude may take either sign.  ``alpha``: the
    family-wise false-alarm probability of the detection (default 1 %).  ``separate``:
    apply step 4 (the top candidate must beat the runner-up, another candidate; labels
    ``name@dose`` of one candidate count as one candidate).  ``separation_alpha``: the
    one-sided level of step 4 (None: ``alpha``).  ``max_contenders``: when step 4 does
    not separate, ``Ranking.contenders`` lists the top signature and the best signature
    of each other detected candidate not separated from it either, at most this many
    in all (the candidates step 5 calibrates).  ``confirm_share`` (in (0, 1], None:
    off): when step 4 separates the top signature but the best signature of another
    detected candidate explains at least this fraction of the top's share,
    ``Ranking.contenders`` lists the top one and each such rival (best first, at most
    ``max_contenders``) and ``Ranking.confirm`` is True; the verdict stays the linear
    one until step 5 confirms or overturns it.
    """
    if not 0 < alpha < 1:
        raise RankError(f"alpha must be in (0, 1), got {alpha}")
    sep_alpha = alpha if separation_alpha is None else float(separation_alpha)
    if not 0 < sep_alpha < 1:
        raise RankError(f"separation alpha must be in (0, 1), got {separation_alpha}")
    if confirm_share is not None and not 0 < float(confirm_share) <= 1:
        raise RankError(f"confirm_share must be in (0, 1] or None, got {confirm_share}")
    if int(max_contenders) < 2:
        raise RankError(f"max_contenders must be at least 2 (the top candidate and its runner-up), got {max_contenders}")
    rv, Sv, Nv, mask, names = _aligned(r, S, null)
    signed = set(signed)
    unknown = signed - set(names)
    if unknown:
        raise RankError(f"signed candidates not among the signatures: {sorted(unknown)}")
    r0 = np.where(mask, rv, 0.0)
    N0 = np.where(mask[None], Nv, 0.0)
    rr = float(np.sum(r0 * r0))
    n_feat = int(mask.sum())
    m_tests = len(names) + len(signed & set(names))
    nu = int(Nv.shape[0] * Nv.shape[1])
    z_crit = float(stats.t.isf(alpha / max(m_tests, 1), max(nu, 1)))
    rows = []
    null_proj: dict = {}
    for k, name in enumerate(names):
        s = np.where(mask, Sv[k], 0.0)
        ss = float(np.sum(s * s))
        if ss <= 0:
            rows.append(dict(candidate=name, amplitude=0.0, explained=0.0, z=0.0, threshold=z_crit,
                             detected=False, p_value=1.0, signature_norm=0.0, null_var=np.nan))
            continue
        shat = s / np.sqrt(ss)
        proj = float(np.sum(r0 * shat))
        null_proj_h = np.sum(N0 * shat[None], axis=2)  # (seed, hour)
        null_proj[name] = null_proj_h
        v = float(np.sum(np.mean(null_proj_h ** 2, axis=0)))
        v = max(v, 1.0)
        if name in signed:
            zk = abs(proj) / np.sqrt(v)
            amp = proj / np.sqrt(ss)
            expl = proj * proj / rr if rr > 0 else 0.0
            p = float(min(1.0, 2 * stats.t.sf(zk, max(nu, 1))))
        else:
            zk = proj / np.sqrt(v)
            amp = max(proj, 0.0) / np.sqrt(ss)
            expl = (max(proj, 0.0) ** 2) / rr if rr > 0 else 0.0
            p = float(stats.t.sf(zk, max(nu, 1)))
        rows.append(dict(candidate=name, amplitude=float(amp), explained=float(expl), z=float(zk),
                         threshold=z_crit, detected=bool(zk > z_crit), p_value=p,
                         signature_norm=float(np.sqrt(ss)), null_var=v,
                         projection=float(proj) if (name in signed or proj > 0) else 0.0))
    table = pd.DataFrame(rows).sort_values(["detected", "explained"], ascending=[False, False]).reset_index(drop=True)
    null_norm2 = [float(x) for x in np.sum(N0 * N0, axis=(1, 2))]
    scale = max(float(np.mean(null_norm2)) / n_feat, 1.0)
    g_thr = float(scale * stats.chi2.isf(alpha, n_feat))
    n_null = len(null_norm2)
    if n_null >= 3:
        pred = float(np.mean(null_norm2) + stats.t.isf(alpha, n_null - 1) * np.std(null_norm2, ddof=1)
                     * np.sqrt(1.0 + 1.0 / n_null))
        g_thr = max(g_thr, pred)
    g_det = rr > g_thr
    sep_z = sep_thr = ambiguous = contenders = None
    confirm = False
    if table["detected"].any():
        verdict = str(table.loc[0, "candidate"])
    else:
        verdict = UNEXPLAINED if g_det else NOTHING
    verdict_single = verdict
    if "projection" not in table:
        table["projection"] = 0.0
    table["separation_z"] = np.nan
    table["runner_up"] = ""
    if verdict not in (NOTHING, UNEXPLAINED):
        top = table.iloc[0]
        rivals = table[(table["detected"]) & (table["candidate"].map(_base) != _base(top["candidate"]))]
        rivals = rivals.loc[~rivals["candidate"].map(_base).duplicated()]  # the best signature of each

        def z_against(sec) -> float:
            p1, p2 = float(top["projection"]), float(sec["projection"])
            P1, P2 = null_proj[str(top["candidate"])], null_proj[str(sec["candidate"])]
            v1 = float(np.sum(np.mean(P1 ** 2, axis=0)))
            v2 = float(np.sum(np.mean(P2 ** 2, axis=0)))
            c12 = float(np.sum(np.mean(P1 * P2, axis=0)))
            var = 4.0 * (p1 * p1 * v1 + p2 * p2 * v2 - 2.0 * p1 * p2 * c12)
            d = p1 * p1 - p2 * p2
            return float(d / np.sqrt(var)) if var > 0 else (np.inf if d > 0 else 0.0)

        if len(rivals):
            sec = rivals.iloc[0]
            sep_z = z_against(sec)
            sep_thr = float(stats.t.isf(sep_alpha, max(nu, 1)))
            table.loc[0, "separation_z"] = sep_z
            table.loc[0, "runner_up"] = str(sec["candidate"])
            if separate and not sep_z > sep_thr:
                ambiguous = (str(top["candidate"]), str(sec["candidate"]))
                verdict = UNEXPLAINED
                cont = [str(top["candidate"]), str(sec["candidate"])]
                for _, other in rivals.iloc[1:].iterrows():
                    if len(cont) >= int(max_contenders):
                        break
                    if not z_against(other) > sep_thr:
                        cont.append(str(other["candidate"]))
                contenders = tuple(cont)
            elif separate and confirm_share is not None:
                share = float(top["explained"])
                close = [str(o["candidate"]) for _, o in rivals.iterrows()
                         if share > 0 and float(o["explained"]) >= float(confirm_share) * share]
                if close:
                    contenders = tuple([str(top["candidate"])] + close[: int(max_contenders) - 1])
                    confirm = True
    return Ranking(table=table, verdict=verdict, residual_norm2=rr, n_features=n_feat,
                   global_statistic=rr, global_threshold=g_thr, global_detected=bool(g_det),
                   z_threshold=z_crit, alpha=alpha, null_norm2=null_norm2, separation_z=sep_z,
                   separation_threshold=sep_thr, ambiguous=ambiguous, verdict_single=verdict_single,
                   separation_alpha=sep_alpha, contenders=contenders, confirm=confirm,
                   confirm_share=None if confirm_share is None else float(confirm_share))


def signature_cosines(S: xr.DataArray) -> xr.DataArray:
    """Cosine similarity between candidate signatures ``(candidate, candidate_b)``.

    Pairs above ~0.8 are hard to tell apart (slow drift and
    infragravity waves at 0.82 on a toy model); the report shows this matrix.
    """
    v = np.nan_to_num(S.transpose("candidate", ...).values.reshape(S.sizes["candidate"], -1))
    n = np.linalg.norm(v, axis=1)
    n = np.where(n > 0, n, 1.0)
    c = (v @ v.T) / np.outer(n, n)
    names = S["candidate"].values
    return xr.DataArray(c, dims=("candidate", "candidate_b"),
                        coords={"candidate": names, "candidate_b": names}, attrs={"units": "1"})


def compare_calibrated(residuals: dict, null: xr.DataArray, *, n_params: dict | None = None,
                       alpha: float = 0.01) -> dict:
    """Step 5 of the module docstring: which calibrated candidate fits best, beyond the noise.

    ``residuals``: label → calibrated residual z ``(hour, feature)`` (noise-floor units,
    :func:`mooredsim.diagnosis.residuals.residual_z` of the measurement against the
    model with that candidate at its calibrated parameters); at least two.
    ``null``: leave-one-seed-out null residuals ``(seed, hour, feature)`` standing for
    the measurement noise ε.  ``n_params``: label → number of calibrated parameters
    (default 1 each).  ``alpha``: one-sided level, Bonferroni-split over the K − 1
    comparisons of the best with the others.

    Returns a JSON-ready dict: ``best`` (the label with the lowest Σ r², the
    parameter correction included), ``winner`` (``best`` when it beats every other
    contender, else None), ``threshold``, ``alpha``, ``joint_error`` (label → mean r²
    over the common finite features), ``n_params`` and ``comparisons`` (label → {lr,
    z, separated}) for every other contender.  A residual that is not finite anywhere
    (a calibration whose every run failed) loses to any finite one.
    """
    labels = list(residuals)
    if len(labels) < 2:
        raise RankError(f"compare_calibrated needs at least two calibrated candidates, got {labels}")
    if not 0 < alpha < 1:
        raise RankError(f"alpha must be in (0, 1), got {alpha}")
    n_params = {lab: 1 for lab in labels} if n_params is None else dict(n_params)
    missing = [lab for lab in labels if lab not in n_params]
    if missing:
        raise RankError(f"n_params: no parameter count for {missing}")
    if set(null.dims) != {"seed", "hour", "feature"}:
        raise RankError(f"null residuals need dims (seed, hour, feature), got {null.dims}")
    ref = residuals[labels[0]]
    arrays = {}
    for lab in labels:
        r = residuals[lab]
        if set(r.dims) != {"hour", "feature"}:
            raise RankError(f"calibrated residual of {lab!r} needs dims (hour, feature), got {r.dims}")
        _check_labels(ref, r, f"calibrated residual of {lab!r}", f"{labels[0]!r}'s")
        arrays[lab] = np.asarray(r.sel(hour=ref["hour"], feature=ref["feature"]).transpose("hour", "feature").values,
                                 float)
    Nv = np.asarray(null.sel(hour=ref["hour"], feature=ref["feature"]).transpose("seed", "hour", "feature").values,
                    float)
    usable = [lab for lab in labels if np.isfinite(arrays[lab]).any()]
    mask = np.all(np.isfinite(Nv), axis=0)
    for lab in usable:
        mask &= np.isfinite(arrays[lab])
    nu = int(Nv.shape[0] * Nv.shape[1])
    k_cmp = max(len(labels) - 1, 1)
    thr = float(stats.t.isf(alpha / k_cmp, max(nu, 1)))
    if not usable or not mask.any():
        return {"best": None, "winner": None, "threshold": thr, "alpha": float(alpha),
                "joint_error": {lab: float("inf") for lab in labels}, "n_params": n_params, "comparisons": {}}
    N0 = np.where(mask[None], Nv, 0.0)
    ss = {lab: float(np.sum(np.where(mask, arrays[lab], 0.0) ** 2)) if lab in usable else float("inf")
          for lab in labels}
    n_feat = int(mask.sum())
    # −log-likelihood up to a constant, with the AIC-type parameter correction
    score = {lab: 0.5 * ss[lab] + float(n_params[lab]) for lab in labels}
    best = min(labels, key=lambda lab: score[lab])
    rb = np.where(mask, arrays[best], 0.0)
    comparisons = {}
    for lab in labels:
        if lab == best:
            continue
        if lab not in usable:
            comparisons[lab] = {"lr": float("inf"), "z": float("inf"), "separated": True}
            continue
        delta = np.where(mask, arrays[lab], 0.0) - rb  # = (model_b − model_k) / σ: no measurement noise in it
        lr = score[lab] - score[best]
        proj = np.sum(N0 * delta[None], axis=2)  # (seed, hour): Δ_h·ε_h
        var = max(float(np.sum(np.mean(proj ** 2, axis=0))), float(np.sum(delta * delta)))
        # identical calibrated models (Δ = 0) are observationally equivalent: no evidence
        z = float(lr / np.sqrt(var)) if var > 0 else 0.0
        comparisons[lab] = {"lr": float(lr), "z": z, "separated": bool(z > thr)}
    winner = best if comparisons and all(c["separated"] for c in comparisons.values()) else None
    return {"best": best, "winner": winner, "threshold": thr, "alpha": float(alpha),
            "joint_error": {lab: (ss[lab] / n_feat if np.isfinite(ss[lab]) else float("inf")) for lab in labels},
            "n_params": {lab: int(n_params[lab]) for lab in labels}, "comparisons": comparisons}
