"""Diagnosis statistics on synthetic arrays: bands, noise floor, detection and ranking.

These tests need no solver: signatures, residuals and null residuals are built from
known random vectors, so the right answer is known exactly.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import xarray as xr

from mooredsim.diagnosis import bands as B
from mooredsim.diagnosis import rank as R
from mooredsim.diagnosis import residuals as Z
from mooredsim.diagnosis import signatures as SG
from mooredsim.diagnosis import words as W

# ------------------------------------------------------------------ bands


def test_natural_frequency_single_dof_equals_sqrt_k_over_m_plus_a():
    """Reference: ω_n = √(k/(m+a)) for constant added mass (exact, tolerance 1e-9)."""
    M = np.diag([1e7, 1e7, 1e7, 1e9, 1e10, 1e10])
    A = np.tile(np.diag([1e6, 5e6, 8e6, 2e8, 5e9, 4e9]), (5, 1, 1))
    w = np.linspace(0.05, 2.0, 5)
    C = np.diag([0, 0, 4e7, 2e8, 1e11, 0])
    K = np.diag([2e5, 3e5, 0, 0, 0, 2e9])
    f = B.natural_frequencies(M, A, w, C, K)
    for i, dof in enumerate(("Surge", "Sway", "Heave", "Roll", "Pitch", "Yaw")):
        k = (C + K)[i, i]
        assert f[dof] == pytest.approx(np.sqrt(k / (M[i, i] + A[0, i, i])) / (2 * np.pi), rel=1e-9)


def test_natural_frequency_iterates_frequency_dependent_added_mass():
    """Property: the fixed point satisfies ω² (m + A(ω)) = k (tolerance 1e-5 relative)."""
    w = np.linspace(0.1, 3.0, 60)
    a_w = 1e6 * (1.0 + 1.0 / (1.0 + w ** 2))  # decreasing added mass in heave
    A = np.zeros((w.size, 6, 6))
    A[:, 2, 2] = a_w
    for i in (0, 1, 3, 4, 5):
        A[:, i, i] = 1.0
    M = np.diag([1e6, 1e6, 1e6, 1e8, 1e8, 1e8])
    C = np.diag([0, 0, 4e6, 0, 0, 0])
    K = np.diag([1e4, 1e4, 0, 1e6, 1e6, 1e6])
    om = 2 * np.pi * B.natural_frequencies(M, A, w, C, K)["Heave"]
    assert om ** 2 * (1e6 + np.interp(om, w, a_w)) == pytest.approx(4e6, rel=1e-5)


def test_bands_are_contiguous_and_bracket_the_natural_frequencies():
    """Property: bands tile [1/segment, f_max] without gaps, the moored_natural band holds
    every horizontal natural frequency and roll_natural holds the roll one."""
    fn = {"Surge": 1 / 90, "Sway": 1 / 60, "Yaw": 1 / 45, "Roll": 1 / 12, "Heave": 1 / 8}
    bands = B.physical_bands(fn, segment_s=600.0)
    assert bands[0].f_lo == pytest.approx(1 / 600) and bands[-1].f_hi == pytest.approx(0.33)
    for a, b in zip(bands[:-1], bands[1:]):
        assert a.f_hi == pytest.approx(b.f_lo)
    by = {b.name: b for b in bands}
    assert {"infragravity", "moored_natural", "swell", "roll_natural", "wind_sea"} <= set(by)
    for d in ("Surge", "Sway", "Yaw"):
        assert by["moored_natural"].f_lo <= fn[d] < by["moored_natural"].f_hi
    assert by["roll_natural"].f_lo <= fn["Roll"] < by["roll_natural"].f_hi
    for b in bands:  # at least four Welch bins each
        assert b.f_hi - b.f_lo >= 4 / 600 - 1e-12


def test_bands_refuse_bad_natural_frequency_naming_the_dof():
    with pytest.raises(B.BandError, match="Sway"):
        B.physical_bands({"Sway": -1.0}, segment_s=600.0)
    with pytest.raises(B.BandError, match="Bogus"):
        B.physical_bands({"Bogus": 0.01}, segment_s=600.0)


def test_bands_dataset_round_trip():
    bands = B.physical_bands({"Surge": 0.01}, segment_s=600.0)
    ds = B.bands_dataset(bands)
    assert ds["f_lo"].attrs["units"] == "Hz"
    assert B.bands_from_dataset(ds) == bands


# ------------------------------------------------------------------ residuals


def _features(rng, n_seed, n_hour, n_feat, sigma, mean=None):
    mean = np.zeros((n_hour, n_feat)) if mean is None else mean
    data = mean[None] + sigma[None, None] * rng.standard_normal((n_seed, n_hour, n_feat))
    return xr.DataArray(data, dims=("seed", "hour", "feature"),
                        coords={"seed": np.arange(n_seed), "hour": [f"H{i}" for i in range(n_hour)],
                                "feature": [f"c{i}|b" for i in range(n_feat)]})


def test_residual_z_has_unit_variance_when_the_model_is_right():
    """Reference: z = (m − mean)/(σ√(1+1/n)) ~ N(0, 1); with σ estimated from 8 seeds × 4
    hours (28 dof) the sample variance over 4000 values lies within 0.8–1.25."""
    rng = np.random.default_rng(1)
    sigma = rng.uniform(0.1, 2.0, 1000)
    model = _features(rng, 8, 4, 1000, sigma)
    meas = _features(rng, 1, 4, 1000, sigma).isel(seed=0, drop=True)
    z = Z.residual_z(meas, model)
    assert 0.8 < float(z.var()) < 1.25
    null = Z.null_residuals(model)
    assert 0.8 < float(null.var()) < 1.25


def test_residual_z_refuses_mismatched_hours():
    rng = np.random.default_rng(2)
    model = _features(rng, 3, 2, 4, np.ones(4))
    meas = model.isel(seed=0, drop=True).assign_coords(hour=["X0", "X1"])
    with pytest.raises(Z.ResidualError, match="hours differ"):
        Z.residual_z(meas, model)
    with pytest.raises(Z.ResidualError, match="at least 2 seeds"):
        Z.residual_z(meas, model.isel(seed=[0]))


def test_log_band_energies_and_residual_map_layout():
    """Property: features are ln(energy), the map puts each (channel, band) back in place."""
    e = xr.DataArray(np.arange(1.0, 7.0).reshape(3, 2), dims=("channel", "band"),
                     coords={"channel": ["surge", "sway", "roll"], "band": ["ig", "swell"]})
    f = Z.log_band_energies(e)
    assert float(f.sel(feature="sway|swell")) == pytest.approx(np.log(4.0))
    model = xr.concat([f, f + 0.1], "seed").expand_dims(hour=["H0"]).transpose("seed", "hour", "feature")
    meas = (f + np.log(2.0)).expand_dims(hour=["H0"])
    z = Z.residual_z(meas, model)
    m = Z.residual_map(z, meas, model, hour_events=["E"])
    assert float(m["log_ratio"].sel(hour="H0", channel="roll", band="ig")) == pytest.approx(np.log(2.0) - 0.05)
    tab = Z.residual_table(m)
    assert len(tab) == 6 and set(tab["event"]) == {"E"}


# ------------------------------------------------------------------ ranking


def _problem(rng, n_cand=6, n_seed=6, n_hour=3, n_feat=60, corr=0.0):
    """Random signatures and correlated unit noise (common mode of weight ``corr``)."""
    S = rng.standard_normal((n_cand, n_hour, n_feat))
    S = xr.DataArray(S, dims=("candidate", "hour", "feature"),
                     coords={"candidate": [f"k{i}" for i in range(n_cand)],
                             "hour": [f"H{i}" for i in range(n_hour)],
                             "feature": [f"f{i}" for i in range(n_feat)]})

    def noise(shape):
        common = rng.standard_normal(shape[:-1] + (1,))
        return np.sqrt(1 - corr) * rng.standard_normal(shape) + np.sqrt(corr) * common

    return S, noise


def _null(noise, S, n_seed=6):
    return xr.DataArray(noise((n_seed, S.sizes["hour"], S.sizes["feature"])),
                        dims=("seed", "hour", "feature"),
                        coords={"seed": np.arange(n_seed), "hour": S["hour"], "feature": S["feature"]})


def _resid(noise, S, k=None, amp=0.0):
    r = noise((S.sizes["hour"], S.sizes["feature"]))
    if k is not None:
        s = S.isel(candidate=k).values
        r = r + amp * s / np.linalg.norm(s)
    return xr.DataArray(r, dims=("hour", "feature"), coords={"hour": S["hour"], "feature": S["feature"]})


def test_rank_names_the_planted_signature_first():
    """A residual = 8 σ along candidate k plus unit noise: k ranks first, detected, and
    explains most of the excess (8² / (8² + n_feat) ≈ 0.26 of ‖r‖² with 180 features)."""
    rng = np.random.default_rng(3)
    hits = 0
    for trial in range(30):
        S, noise = _problem(rng)
        k = trial % S.sizes["candidate"]
        res = R.detect_and_rank(_resid(noise, S, k, 8.0), S, _null(noise, S))
        hits += res.verdict == f"k{k}"
        assert res.table.loc[0, "explained"] > 0.15
    assert hits == 30


def test_rank_false_alarm_rate_is_at_most_alpha_for_noise():
    """With α = 1 %, 300 pure-noise residuals name a candidate at most 3 % of the time
    (binomial: P(≥ 10 of 300 | p = 0.01) < 0.002)."""
    rng = np.random.default_rng(4)
    alarms = 0
    for _ in range(300):
        S, noise = _problem(rng)
        res = R.detect_and_rank(_resid(noise, S), S, _null(noise, S), alpha=0.01)
        alarms += res.verdict not in (R.NOTHING,)
    assert alarms <= 9


def test_rank_correlated_noise_does_not_raise_false_alarms():
    """Features with a common noise mode (corr 0.3): a signature along that mode has a
    projection variance ≈ 1 + 0.3·(60 − 1) ≈ 19 (std 4.3), which the null-based v_k
    must absorb: the false-alarm rate stays ≤ 5 % over 200 trials, while a naive
    unit-variance test alarms with P(N(0, 4.3²) > 3.0) ≈ 24 % (≥ 25 of 200 asserted)."""
    rng = np.random.default_rng(5)
    alarms = naive = 0
    for _ in range(200):
        S, noise = _problem(rng, corr=0.3)
        S = S.copy()
        S[0] = 1.0  # candidate k0 is the common mode
        res = R.detect_and_rank(_resid(noise, S), S, _null(noise, S, n_seed=8), alpha=0.01)
        alarms += bool(res.table["detected"].any())
        row = res.table.set_index("candidate").loc["k0"]
        naive += row["z"] * np.sqrt(row["null_var"]) > res.z_threshold
    assert alarms <= 10
    assert naive >= 25


def test_rank_signed_candidate_takes_a_negative_amplitude():
    """A residual along −s_k is explained by a signed candidate (amplitude < 0) and not
    by a one-sided one (amplitude clipped at 0, explained 0)."""
    rng = np.random.default_rng(6)
    S, noise = _problem(rng, n_cand=3)
    r = _resid(noise, S, 1, -10.0)
    one = R.detect_and_rank(r, S, _null(noise, S)).table.set_index("candidate")
    assert one.loc["k1", "explained"] == 0.0 and not one.loc["k1", "detected"]
    two = R.detect_and_rank(r, S, _null(noise, S), signed=["k1"])
    assert two.verdict == "k1" and two.table.loc[0, "amplitude"] < 0


def test_rank_unexplained_when_residual_is_large_but_matches_no_candidate():
    """A strong residual orthogonal to every signature: the global test fires, no
    candidate is named, the verdict is 'unexplained' (not the best of bad matches)."""
    rng = np.random.default_rng(7)
    S, noise = _problem(rng, n_cand=3)
    sv = S.values.reshape(3, -1)
    q, _ = np.linalg.qr(sv.T)
    d = rng.standard_normal(sv.shape[1])
    d -= q @ (q.T @ d)
    r = _resid(noise, S).copy()
    r.values += 25.0 * (d / np.linalg.norm(d)).reshape(r.shape)
    res = R.detect_and_rank(r, S, _null(noise, S))
    assert res.verdict == R.UNEXPLAINED and res.global_detected


def _pair(rng, cos, n_feat=60):
    """Signatures k0, k1 with cosine ``cos`` (unit norm) plus a third random one."""
    S, noise = _problem(rng, n_cand=3, n_feat=n_feat)
    a = S.values[0].ravel()
    a /= np.linalg.norm(a)
    b = S.values[1].ravel()
    b -= a * (a @ b)
    b /= np.linalg.norm(b)
    S = S.copy()
    S[0] = a.reshape(S.shape[1:])
    S[1] = (cos * a + np.sqrt(1 - cos * cos) * b).reshape(S.shape[1:])
    return S, noise, a, S.values[1].ravel()


def test_rank_two_candidates_explaining_equally_well_give_unexplained():
    """Step 4 (separation from the runner-up): a residual of 10 σ along the bisector of
    two signatures with cosine 0.6 is explained equally by both (p₁² − p₂² ≈ 0 within
    its noise, sd ≈ 2·√(2·p²(1 − c)) ≈ 16): every one of 20 trials is 'unexplained'
    with the pair named, while the single-candidate verdict would have named one of
    them.  A residual of 14 σ along k0 alone (p₁² ≈ 196, p₂² ≈ 71, z_sep ≈ 125/√(4·(196
    + 71 − 2·14·8.4·0.6)) ≈ 5.6 > t₀.₉₉ ≈ 2.4) is still named k0 in every trial."""
    rng = np.random.default_rng(11)
    for _ in range(20):
        S, noise, a, b = _pair(rng, 0.6)
        mid = (a + b) / np.linalg.norm(a + b)
        r = _resid(noise, S).copy()
        r.values += 10.0 * mid.reshape(r.shape)
        res = R.detect_and_rank(r, S, _null(noise, S, n_seed=8))
        assert res.verdict == R.UNEXPLAINED, res.table
        assert set(res.ambiguous) == {"k0", "k1"} and res.verdict_single in ("k0", "k1")
        assert res.separation_z <= res.separation_threshold
        assert "neither explains" in W.describe_ranking(res)
        r2 = _resid(noise, S).copy()
        r2.values += 14.0 * a.reshape(r2.shape)
        res2 = R.detect_and_rank(r2, S, _null(noise, S, n_seed=8))
        assert res2.verdict == "k0" and res2.ambiguous is None and res2.separation_z > res2.separation_threshold
        off = R.detect_and_rank(r, S, _null(noise, S, n_seed=8), separate=False)
        assert off.verdict in ("k0", "k1")


def test_opposite_dose_mirrors_signed_candidates_inside_their_bounds():
    """A signed candidate also gets the dose on the other side of 'off' (log band
    energies are not odd in a stiffness or sea-level change): stiffness 1.4 → 0.6,
    pretension 1.5 → 0.5, sea level +0.5 → −0.5 m; none for an unsigned candidate
    (current) or when the mirror falls outside the bounds (friction μ 0.8 about 0.3 →
    −0.2 < 0)."""
    L = SG.LIBRARY
    assert SG.opposite_dose(L["mooring_stiffness"]) == pytest.approx(0.6)
    assert SG.opposite_dose(L["pretension"]) == pytest.approx(0.5)
    assert SG.opposite_dose(L["sea_level"]) == pytest.approx(-0.5)
    assert SG.opposite_dose(L["current"]) is None
    assert SG.opposite_dose(L["fender_friction"]) is None


def test_an_opposite_rung_the_model_cannot_run_is_dropped_not_fatal(monkeypatch, caplog):
    """The mirrored stiffness rung (factor 0.6) of the default case had no static
    equilibrium in one hour: that rung is dropped with a warning naming it, the
    candidate's other rungs stay; a failing primary rung still raises."""
    import types

    L = SG.LIBRARY
    cand = L["mooring_stiffness"]
    hours, feats = ["E1", "E2"], [f"f{i}" for i in range(4)]
    calls = []

    def fake_features(setup, effects, sensor, user_modules=()):
        factor = effects.get("mooring_stiffness_error", {}).get("factor", 1.0)
        calls.append(factor)
        if abs(factor - 0.6) < 1e-9:
            raise SG.SignatureError("model run failed for hour E2, seed 11: no static equilibrium")
        rng = np.random.default_rng(int(1000 * factor))
        return xr.DataArray(rng.normal(factor, 1.0, (3, 2, 4)), dims=("seed", "hour", "feature"),
                            coords={"seed": [1, 2, 3], "hour": hours, "feature": feats})

    monkeypatch.setattr(SG, "simulate_features", fake_features)
    setup = types.SimpleNamespace(effects={}, sensor_cfg={})
    base = fake_features(setup, {}, {})
    sigma = xr.ones_like(base.isel(seed=0, drop=True))
    with caplog.at_level("WARNING", logger="mooredsim"):
        S, used = SG.compute_signatures(setup, base, [cand], sigma=sigma, min_snr=0.0)
    assert any(abs(c - 0.6) < 1e-9 for c in calls)  # the mirror was tried
    assert [c.dose for c in used] == pytest.approx([1.4, 2.2])
    assert "dropped" in caplog.text and "mooring_stiffness" in caplog.text
    bad = dataclasses.replace(cand, dose=0.6)
    with pytest.raises(SG.SignatureError, match="no static equilibrium"):
        SG.compute_signatures(setup, base, [bad], sigma=sigma, min_snr=0.0)


def test_rank_refuses_misaligned_inputs():
    rng = np.random.default_rng(8)
    S, noise = _problem(rng, n_cand=2)
    r = _resid(noise, S).assign_coords(feature=[f"g{i}" for i in range(S.sizes["feature"])])
    with pytest.raises(R.RankError, match="feature labels differ"):
        R.detect_and_rank(r, S, _null(noise, S))
    with pytest.raises(R.RankError, match="signed candidates"):
        R.detect_and_rank(_resid(noise, S), S, _null(noise, S), signed=["nope"])


# ------------------------------------------------------------------ calibration search and signature SNR


def _bowl_calibration(monkeypatch, optimum: dict, *, fail_below_vreg: float | None = None, **kw):
    """calibrate() on a known objective: the joint error is a bowl in (μ, log v_reg)
    with its minimum 1.0 at ``optimum``; the solver is replaced by this function, so the
    test checks the search itself (bounds, both stages, the record of evaluations)."""
    from mooredsim.diagnosis import calibrate as C
    from mooredsim.diagnosis import signatures as SG

    cand = SG.LIBRARY["fender_friction"]

    def fake_error(setup, measured, sigma, effects, sensor_cfg, *, user_modules=()):
        p = effects[cand.effect]
        if fail_below_vreg is not None and p["v_reg_ms"] < fail_below_vreg:
            raise SG.SignatureError("unstable run (test)")
        return 1.0 + 4.0 * (p["mu"] - optimum["mu"]) ** 2 + (np.log(p["v_reg_ms"] / optimum["v_reg_ms"])) ** 2, None

    monkeypatch.setattr(C, "error_of", fake_error)

    class _Setup:
        effects: dict = {}
        sensor_cfg: dict = {}

    return C.calibrate(_Setup(), None, None, cand, error_before=20.0, **kw), cand


def test_calibration_searches_the_shape_parameters_within_their_bounds(monkeypatch):
    """Property: with a shape parameter declared (the friction law's v_reg), the joint
    Nelder–Mead stage reaches the optimum (μ 0.9, v_reg 3 mm/s) of a known bowl to 5 %
    in μ and 15 % in v_reg with 40 evaluations, whereas the strength-only stage
    (v_reg fixed at its default 10 mm/s) stays at error 1 + ln(10/3)² ≈ 2.45; every
    evaluation is recorded, inside the bounds, and the reported optimum is the best
    recorded one."""
    c, cand = _bowl_calibration(monkeypatch, {"mu": 0.9, "v_reg_ms": 0.003}, max_evals=8, max_evals_shape=40)
    assert c["error_strength_only"] > 2.0
    assert abs(c["parameters"]["mu"] - 0.9) < 0.05 and abs(c["parameters"]["v_reg_ms"] / 0.003 - 1) < 0.15, c
    assert c["error_after"] == min(e["error"] for e in c["evaluations"]) < 1.05
    stages = {e["stage"] for e in c["evaluations"]}
    assert stages == {"strength", "shape"}
    lo, hi = cand.shape[0].bounds
    assert all(lo <= e["params"]["v_reg_ms"] <= hi and 0.0 <= e["params"]["mu"] <= 1.5 for e in c["evaluations"])
    assert c["config_line"].startswith("fender_coulomb_friction:") and "v_reg_ms" in c["config_line"]


def test_calibration_budget_zero_keeps_the_strength_only_and_failures_count_as_infinite(monkeypatch):
    """max_evals_shape = 0: only the strength stage runs (v_reg stays at its default);
    a failed model run is recorded with its reason and J = inf, never chosen."""
    c, _ = _bowl_calibration(monkeypatch, {"mu": 0.9, "v_reg_ms": 0.003}, max_evals=8, max_evals_shape=0)
    assert {e["stage"] for e in c["evaluations"]} == {"strength"}
    assert c["parameters"]["v_reg_ms"] == 0.01 and abs(c["parameters"]["mu"] - 0.9) < 0.05
    c2, _ = _bowl_calibration(monkeypatch, {"mu": 0.9, "v_reg_ms": 0.0021}, fail_below_vreg=0.004,
                              max_evals=6, max_evals_shape=30)
    failed = [e for e in c2["evaluations"] if "failed" in e]
    assert failed and all(e["error"] == np.inf for e in failed)
    assert c2["parameters"]["v_reg_ms"] >= 0.004 and np.isfinite(c2["error_after"])


def test_signature_snr_separates_a_signal_from_its_sampling_noise():
    """Property of signature_snr: per-seed differences D = s + noise (σ = 1 per feature,
    6 seeds, 150 features) give SNR ≈ ‖s‖ / √(150/6) — 0 ± 1.5 for s = 0 and ≈ 4 for
    ‖s‖ = 20 (tolerance 30 %)."""
    from mooredsim.diagnosis.signatures import signature_snr

    rng = np.random.default_rng(11)
    n, f = 6, 150
    noise = rng.standard_normal((n, 3, f // 3))
    D0 = xr.DataArray(noise, dims=("seed", "hour", "feature"))
    s = rng.standard_normal((3, f // 3))
    s *= 20.0 / np.linalg.norm(s)
    D1 = xr.DataArray(noise + s[None], dims=("seed", "hour", "feature"))
    assert signature_snr(D0) < 1.5
    assert abs(signature_snr(D1) - 20.0 / np.sqrt(f / n)) < 0.3 * 20.0 / np.sqrt(f / n)


# ------------------------------------------------------------------ tie-break (step 5)


def _calibrated_pair(rng, corr, delta_a, delta_b, n_seed=8):
    """Calibrated residuals r_k = ε + δ_k of two candidates sharing one measurement noise
    ε (unit, common mode of weight ``corr``), with the null residuals of that noise."""
    S, noise = _problem(rng, n_cand=2, corr=corr)
    eps = _resid(noise, S)
    shape = eps.shape
    return ({"a": eps + np.asarray(delta_a(shape)), "b": eps + np.asarray(delta_b(shape))},
            _null(noise, S, n_seed=n_seed))


def test_tie_break_false_alarm_rate_with_equally_good_calibrated_fits():
    """Step 5 under its null: two calibrated fits equally far from the truth (δ = ±4 σ
    along the common noise mode, corr 0.3, 180 features) name a winner in ≤ 5 % of 300
    trials at α = 1 % (binomial: P(≥ 16 of 300 | p = 0.01) < 1e-5; the null projections
    carry the correlation: with 60 features per hour λ's sd is ≈ 8·√(1 + 0.3·59) ≈ 35),
    while the naive test with independent unit features (sd = ‖Δ‖ = 8) names one in
    ≥ 100 of them."""
    rng = np.random.default_rng(21)
    named = naive = 0
    for _ in range(300):
        res, null = _calibrated_pair(rng, 0.3, lambda s: 4.0 * np.ones(s) / np.sqrt(np.prod(s)),
                                     lambda s: -4.0 * np.ones(s) / np.sqrt(np.prod(s)))
        out = R.compare_calibrated(res, null, alpha=0.01)
        named += out["winner"] is not None
        d = (res["a"] - res["b"]).values
        lr = abs(0.5 * float((res["a"] ** 2).sum() - (res["b"] ** 2).sum()))
        naive += lr / np.linalg.norm(d) > out["threshold"]
    assert named <= 15, named
    assert naive >= 100, naive


def test_tie_break_names_the_calibrated_fit_closer_to_the_truth():
    """Step 5 with power: candidate b's calibrated model is the truth, a's is 10 σ away
    (λ = ½·10² = 50, sd ≈ 10: z ≈ 5 > t₀.₉₉ ≈ 2.5): b wins in ≥ 48 of 50 trials, with
    and without correlated noise, and the reported joint errors are the mean r² (a's
    larger by ≈ 100/180)."""
    rng = np.random.default_rng(22)
    for corr in (0.0, 0.3):
        wins = 0
        for _ in range(50):
            def far(s):
                d = rng.standard_normal(s)
                return 10.0 * d / np.linalg.norm(d)

            res, null = _calibrated_pair(rng, corr, far, lambda s: np.zeros(s))
            out = R.compare_calibrated(res, null, alpha=0.01)
            wins += out["winner"] == "b"
            je = out["joint_error"]
            assert je["a"] == pytest.approx(float((res["a"] ** 2).mean()))
        assert wins >= 48, (corr, wins)


def test_tie_break_parameter_correction_and_degenerate_cases():
    """The AIC-type correction (Vuong 1989, §5): identical calibrated models (Δ = 0) are
    never separated whatever their parameter counts (z = 0); a candidate whose every
    calibration run failed (residual all NaN) loses to a finite one; a residual with
    misaligned features is refused naming the candidate."""
    rng = np.random.default_rng(23)
    res, null = _calibrated_pair(rng, 0.0, lambda s: np.zeros(s), lambda s: np.zeros(s))
    out = R.compare_calibrated(res, null, n_params={"a": 1, "b": 2})
    assert out["best"] == "a" and out["winner"] is None and out["comparisons"]["b"]["z"] == 0.0
    res["b"] = xr.full_like(res["b"], np.nan)
    out = R.compare_calibrated(res, null)
    assert out["winner"] == "a" and out["joint_error"]["b"] == np.inf
    bad = res["a"].assign_coords(feature=[f"g{i}" for i in range(res["a"].sizes["feature"])])
    with pytest.raises(R.RankError, match="'b'.*feature"):
        R.compare_calibrated({"a": res["a"], "b": bad}, null)
    with pytest.raises(R.RankError, match="at least two"):
        R.compare_calibrated({"a": res["a"]}, null)


def test_rank_lists_the_non_separated_contenders_up_to_max():
    """Step 4 → step 5: a residual of 12 σ along the common direction of three
    signatures with pairwise cosine ≈ 0.6 is 'unexplained'; ``contenders`` holds the
    top label first and the runner-up (max 2), or all three (max 3); a top separated
    from the others (20 σ along k0) has none."""
    rng = np.random.default_rng(24)
    S, noise = _problem(rng, n_cand=4)
    n = S.sizes["hour"] * S.sizes["feature"]
    base = rng.standard_normal(n)
    base /= np.linalg.norm(base)
    V = S.values.copy()
    for k in range(3):
        o = rng.standard_normal(n)
        o -= base * (base @ o)
        V[k] = (np.sqrt(0.6) * base + np.sqrt(0.4) * o / np.linalg.norm(o)).reshape(V.shape[1:])
    S = S.copy(data=V)
    r = _resid(noise, S).copy()
    r.values += 12.0 * base.reshape(r.shape)
    two = R.detect_and_rank(r, S, _null(noise, S, n_seed=8))
    assert two.verdict == R.UNEXPLAINED and len(two.contenders) == 2
    assert two.contenders[0] == two.ambiguous[0] and set(two.contenders) <= {"k0", "k1", "k2"}
    three = R.detect_and_rank(r, S, _null(noise, S, n_seed=8), max_contenders=3)
    assert set(three.contenders) == {"k0", "k1", "k2"}
    r2 = _resid(noise, S).copy()  # 20 σ along k0 alone: p₁² − p₂² ≈ 400 − 144, z_sep ≈ 8
    r2.values += 20.0 * (V[0].ravel() / np.linalg.norm(V[0])).reshape(r2.shape)
    sep = R.detect_and_rank(r2, S, _null(noise, S, n_seed=8))
    assert sep.verdict == "k0" and sep.contenders is None and sep.ambiguous is None
    off = R.detect_and_rank(r, S, _null(noise, S, n_seed=8), separate=False)
    assert off.verdict in ("k0", "k1", "k2") and off.contenders is None
    with pytest.raises(R.RankError, match="max_contenders"):
        R.detect_and_rank(r, S, _null(noise, S), max_contenders=1)


def test_rank_asks_for_confirmation_when_a_separated_runner_up_explains_a_close_share():
    """Step 4 separates a 14 σ residual along k0 from k1 (cosine 0.6: p₁² ≈ 196 against
    p₂² ≈ 71, z_sep ≈ 5.6 > 2.4), so the linear verdict is k0.  k1's share is then
    ≈ 0.36 of k0's (0.27–0.47 with the noise): with ``confirm_share`` 0.2 the pair is
    listed for step 5 (``confirm``), the verdict still k0 until the calibration speaks;
    with 0.6 or None, no contenders.  A non-separated pair is not a confirmation case."""
    rng = np.random.default_rng(12)
    for _ in range(10):
        S, noise, a, b = _pair(rng, 0.6)
        r = _resid(noise, S).copy()
        r.values += 14.0 * a.reshape(r.shape)
        null = _null(noise, S, n_seed=8)
        low = R.detect_and_rank(r, S, null, confirm_share=0.2)
        assert low.separation_z > low.separation_threshold and low.verdict == "k0"
        assert low.confirm and low.contenders == ("k0", "k1") and low.ambiguous is None
        ratio = float(low.table.loc[1, "explained"] / low.table.loc[0, "explained"])
        assert 0.2 < ratio < 0.6, ratio
        assert low.to_dict()["confirm"] is True and low.to_dict()["confirm_share"] == 0.2
        for share in (0.6, None):
            high = R.detect_and_rank(r, S, null, confirm_share=share)
            assert high.verdict == "k0" and high.contenders is None and not high.confirm
        mid = (a + b) / np.linalg.norm(a + b)
        r2 = _resid(noise, S).copy()
        r2.values += 10.0 * mid.reshape(r2.shape)
        amb = R.detect_and_rank(r2, S, null, confirm_share=0.2)
        assert amb.verdict == R.UNEXPLAINED and amb.ambiguous is not None and not amb.confirm
    with pytest.raises(R.RankError, match="confirm_share"):
        R.detect_and_rank(r, S, null, confirm_share=0.0)


def test_diagnosis_settings_validate_separation_and_tie_break_naming_the_key():
    """diagnosis.separation / diagnosis.tie_break: nested keys merge over the defaults;
    a bad value or unknown key raises a ValueError naming it."""
    from mooredsim.diagnosis import run as DR

    st = DR.settings({"tie_break": {"max_candidates": 3}})
    assert st["tie_break"] == {"method": "calibrate", "max_candidates": 3, "max_evals": 4, "seeds": 3,
                               "confirm_share": 0.8}
    assert DR.settings({"tie_break": {"confirm_share": None}})["tie_break"]["confirm_share"] is None
    assert st["separation"] == {"enabled": True, "alpha": None}
    for cfg, key in (({"tie_break": {"method": "vote"}}, "tie_break.method"),
                     ({"tie_break": {"max_candidates": 5}}, "tie_break.max_candidates"),
                     ({"tie_break": {"seeds": 2}}, "tie_break.seeds"),
                     ({"tie_break": {"max_evals": 0}}, "tie_break.max_evals"),
                     ({"separation": {"alpha": 1.5}}, "separation.alpha"),
                     ({"separation": {"enabled": "yes"}}, "separation.enabled"),
                     ({"separation": {"level": 0.1}}, "diagnosis.separation: unknown"),
                     ({"tie_break": {"confirm_share": 0}}, "tie_break.confirm_share"),
                     ({"tie_break": {"confirm_share": 1.5}}, "tie_break.confirm_share"),
                     ({"tie_break": {"confirm_share": True}}, "tie_break.confirm_share"),
                     ({"tie_break": {"confirm_share": "most"}}, "tie_break.confirm_share")):
        with pytest.raises(ValueError, match=key.replace(".", r"\.")):
            DR.settings(cfg)


def _tie_problem(rng, winner_offset: float, along_alpha: float | None = None):
    """A diagnosis whose ranking cannot separate two candidates (a 10 σ residual along the
    bisector of signatures with cosine 0.6; with ``along_alpha``, a residual of that many
    σ along alpha's signature instead, which step 4 separates) and whose calibrations are
    faked: candidate ``beta`` calibrated leaves the pure measurement noise ε, ``alpha``
    leaves ε plus a ``winner_offset`` σ misfit."""
    import types

    from mooredsim.diagnosis import run as DR

    bands = [B.Band("infragravity", 0.002, 0.02, "long waves"), B.Band("wind_sea", 0.1, 0.33, "wind sea")]
    names = Z.feature_names(bands, targeted=False)
    hours = ["H0", "H1", "H2"]
    n_seed = 8
    coords = {"hour": hours, **Z.feature_coords(names)}
    base = xr.DataArray(rng.standard_normal((n_seed, 3, len(names))), dims=("seed", "hour", "feature"),
                        coords={"seed": np.arange(n_seed), **coords})
    sigma = Z.noise_scale(base)
    null = Z.null_residuals(base)
    a = rng.standard_normal((3, len(names)))
    a /= np.linalg.norm(a)
    o = rng.standard_normal(a.shape)
    o -= a * np.sum(a * o)
    b = 0.6 * a + 0.8 * o / np.linalg.norm(o)
    mid = (a + b) / np.linalg.norm(a + b)
    S = xr.DataArray(np.stack([a, b]), dims=("candidate", "hour", "feature"),
                     coords={"candidate": ["alpha@1", "beta@1"], **coords})
    cands = [SG.Candidate("alpha", "test effect a", effect="eff_a", parameter="s", dose=1.0, off=0.0, bounds=(0.0, 5.0)),
             SG.Candidate("beta", "test effect b", effect="eff_b", parameter="s", dose=1.0, off=0.0, bounds=(0.0, 5.0))]
    eps = rng.standard_normal((3, len(names)))
    scale = (sigma * np.sqrt(1.0 + 1.0 / n_seed)).values
    planted = 10.0 * mid if along_alpha is None else along_alpha * a
    measured = base.mean("seed") + xr.DataArray((eps + planted) * scale[None], dims=("hour", "feature"),
                                                coords=coords)
    d = rng.standard_normal(eps.shape)
    d *= winner_offset / np.linalg.norm(d)
    calibrated = {"alpha": eps + d, "beta": eps}
    setup = types.SimpleNamespace(effects={}, sensor_cfg={}, seeds=list(range(n_seed)), bands=bands, hour_ids=hours,
                                  analysis_cfg={})
    prep = DR.Prepared(base, sigma, null, S, cands)

    def fake_calibrate(setup_, measured_, sigma_, cand, **kw):
        r = xr.DataArray(calibrated[cand.name], dims=("hour", "feature"), coords=coords)
        return {"candidate": cand.name, "effect": cand.effect, "parameter": "s", "value": 2.0, "bounds": [0.0, 5.0],
                "parameters": {"s": 2.0}, "parameter_bounds": {"s": [0.0, 5.0]}, "predicted": 1.0,
                "error_before": 5.0,
                "error_after": float((r ** 2).mean()), "error_strength_only": float((r ** 2).mean()),
                "evaluations": [{"stage": "strength", "params": {"s": 2.0}, "error": float((r ** 2).mean())}],
                "effects": {cand.effect: {"s": 2.0}}, "sensor": {}, "config_line": f"{cand.effect}: {{s: 2.0}}",
                "n_parameters": 1, "residual_z": r}

    return DR, setup, prep, measured, fake_calibrate


def test_tie_break_names_the_candidate_whose_calibration_fits_better(monkeypatch):
    """The diagnosis end to end with faked calibrations (no solver): the ranking cannot
    separate alpha and beta (step 4), so both are calibrated; beta's calibrated residual
    is the noise alone and alpha's is 14 σ off (λ ≈ 98, z ≈ 7 > 2.5): beta is named,
    its calibration is the diagnosis's, alpha's calibrated version enters the history,
    and the words say that the tie-break named it with both calibrated errors.  With
    ``tie_break.method: none`` (or a 0 σ difference) the verdict stays 'unexplained'
    and the words list both remaining candidates."""
    rng = np.random.default_rng(31)
    DR, setup, prep, measured, fake = _tie_problem(rng, 14.0)
    calls = []
    monkeypatch.setattr(DR, "calibrate", lambda *a, **k: calls.append(a[3].name) or fake(*a, **k))
    monkeypatch.setattr(DR, "error_of", lambda *a, **k: (3.0, prep.baseline))
    d = DR.diagnose(setup, measured, prepared=prep, do_calibrate=False)
    assert d.ranking.ambiguous is not None and d.ranking.verdict_single in ("alpha", "beta")
    assert sorted(calls) == ["alpha", "beta"]
    assert d.ranking.verdict == "beta" and d.ranking.verdict_signature == "beta@1"
    assert d.calibration["candidate"] == "beta" and d.summary["calibration"]["candidate"] == "beta"
    assert "residual_z" not in d.summary["calibration"]
    assert d.ranking.tie_break["comparisons"]["alpha@1"]["z"] > d.ranking.tie_break["threshold"]
    labels = [h["label"] for h in d.history]
    assert any(lab.startswith("+ beta calibrated") for lab in labels)
    assert any(lab.startswith("  tie-break (3 seeds): + alpha calibrated") for lab in labels)
    # the screen runs on the tie-break's 3 seeds; the winner is evaluated once on all 8
    assert d.ranking.tie_break["seeds"] == [0, 1, 2] and d.calibration["seeds"] == list(range(8))
    assert d.calibration["error_after"] == 3.0 and "error_after_screen" in d.calibration
    assert "named by the tie-break" in d.text and "beta" in d.text and "alpha" in d.text
    calls.clear()
    none = DR.diagnose(setup, measured, prepared=prep, tie_break={"method": "none"})
    assert none.ranking.verdict == R.UNEXPLAINED and not calls and none.ranking.tie_break is None
    DR2, setup2, prep2, measured2, fake2 = _tie_problem(np.random.default_rng(31), 0.0)
    monkeypatch.setattr(DR2, "calibrate", fake2)
    tie = DR2.diagnose(setup2, measured2, prepared=prep2, do_calibrate=False)
    assert tie.ranking.verdict == R.UNEXPLAINED and tie.calibration is None
    assert "not separated either" in tie.text and "remaining candidates: alpha and beta" in tie.text


def test_tie_break_confirms_or_overturns_a_linear_verdict_with_a_close_runner_up(monkeypatch):
    """A residual of 14 σ along alpha's signature: step 4 separates alpha from beta
    (cosine 0.6), and beta's linear share is ≈ 0.36 of alpha's.  With
    ``tie_break.confirm_share`` 0.3 both are calibrated (faked: beta's calibration
    leaves the noise alone, alpha's is 14 σ off), and the calibrated fits overturn the
    linear verdict: beta is named, and the words say why.  With the default share (0.8)
    or None the linear verdict alpha stands and nothing is calibrated for a tie-break.
    With equally good calibrated fits the verdict is 'unexplained', naming both."""
    DR, setup, prep, measured, fake = _tie_problem(np.random.default_rng(32), 14.0, along_alpha=14.0)
    calls = []
    monkeypatch.setattr(DR, "calibrate", lambda *a, **k: calls.append(a[3].name) or fake(*a, **k))
    monkeypatch.setattr(DR, "error_of", lambda *a, **k: (3.0, prep.baseline))
    d = DR.diagnose(setup, measured, prepared=prep, do_calibrate=False, tie_break={"confirm_share": 0.3})
    rk = d.ranking
    assert rk.separation_z > rk.separation_threshold and rk.verdict_single == "alpha" and rk.confirm
    assert sorted(calls) == ["alpha", "beta"]
    assert rk.verdict == "beta" and rk.verdict_signature == "beta@1" and d.calibration["candidate"] == "beta"
    assert d.summary["ranking"]["confirm"] is True
    assert "named by the tie-break" in d.text and "linear ranking puts alpha" in d.text
    for share in (0.8, None):
        calls.clear()
        lin = DR.diagnose(setup, measured, prepared=prep, do_calibrate=False, tie_break={"confirm_share": share})
        assert lin.ranking.verdict == "alpha" and not calls and lin.ranking.tie_break is None
    DR2, setup2, prep2, measured2, fake2 = _tie_problem(np.random.default_rng(32), 0.0, along_alpha=14.0)
    monkeypatch.setattr(DR2, "calibrate", fake2)
    tie = DR2.diagnose(setup2, measured2, prepared=prep2, do_calibrate=False, tie_break={"confirm_share": 0.3})
    assert tie.ranking.verdict == R.UNEXPLAINED and tie.calibration is None
    assert set(tie.ranking.ambiguous) == {"alpha@1", "beta@1"}
    assert "at least 30% of the top's" in tie.text and "not separated either" in tie.text


def test_fender_stick_slip_force_is_stribeck_with_stiction_and_its_moments(study_cfg):
    """fender_stick_slip (Olsson et al. 1998, Eq. 7, Gaussian Stribeck curve): with a
    pure surge velocity v of the hull, the total friction is −F_d [1 + (r − 1)
    exp(−(v/v_s)²)] tanh(v/v_reg) (the per-fender weights sum to 1), so it peaks at r·F_d
    just above v_reg (stiction) and falls to F_d well above v_s (rel. 1e-9); it is zero
    at rest, odd in v, and its moments are r_i × F_i of the fenders' contact points (yaw
    b F_x, pitch Σ z_i F_x,i; rel. 1e-12).  The candidate's defaults differ from the
    synthetic truth's stick–slip law (another form, other parameters)."""
    import types

    from mooredsim.diagnosis import effects as DE
    from mooredsim.diagnosis.synthetic import STICK_SLIP_DEFAULTS

    hydro = types.SimpleNamespace(attrs={"cog_ship_frame": [-11.0, 0.0, 9.0]})
    ctx = types.SimpleNamespace(config=study_cfg, hydro=hydro)
    fd, r, vs, vreg = 6.0e4, 2.0, 0.01, 0.002
    p = DE._stick_slip_pack(ctx, {"dynamic_force_N": fd, "stiction_ratio": r, "stribeck_velocity_ms": vs,
                                  "v_reg_ms": vreg})
    n = int(p[5])
    x, z, w = p[6:6 + n], p[6 + n:6 + 2 * n], p[6 + 2 * n:]
    assert n == 5 and abs(w.sum() - 1.0) < 1e-12 and np.all(w > 0)
    assert np.allclose(x, np.array([72.0, 36.0, 0.0, -36.0, -72.0]) - float(study_cfg["ship"]["midship_x_m"]) + 11.0)

    def force(v):
        out = np.zeros(6)
        vel = np.zeros(6)
        vel[0] = v
        DE.fender_stick_slip_force(0.0, np.zeros(6), vel, p, out)
        return out

    for v in (0.003, 0.006, 0.02, 0.2):
        f = force(v)
        want = -fd * (1 + (r - 1) * np.exp(-(v / vs) ** 2)) * np.tanh(v / vreg)
        assert f[0] == pytest.approx(want, rel=1e-9)
        assert f[5] == pytest.approx(0.5 * float(study_cfg["ship"]["beam_m"]) * f[0], rel=1e-12)
        assert f[4] == pytest.approx(float(np.sum(z * w)) * f[0] / float(np.sum(w)), rel=1e-12)
        assert np.allclose(force(-v), -f, rtol=0, atol=1e-9 * fd)
    assert np.all(force(0.0) == 0.0)
    assert abs(force(0.008)[0]) > 1.5 * fd and abs(force(0.2)[0]) == pytest.approx(fd, rel=1e-9)
    cand = SG.LIBRARY["fender_stick_slip"]
    d = DE.FENDER_STICK_SLIP_DEFAULTS
    truth_ratio = STICK_SLIP_DEFAULTS["mu_static"] / STICK_SLIP_DEFAULTS["mu_dynamic"]
    assert d["stiction_ratio"] != truth_ratio and d["stribeck_velocity_ms"] != STICK_SLIP_DEFAULTS["stribeck_velocity_ms"]
    assert d["v_reg_ms"] != STICK_SLIP_DEFAULTS["v_reg_ms"]
    assert {q.name for q in cand.shape} == {"stiction_ratio", "stribeck_velocity_ms"}
    with pytest.raises(ValueError, match="stiction_ratio"):
        DE._stick_slip_pack(ctx, {"stiction_ratio": 0.5})


def test_calibrate_from_a_screen_reuses_its_evaluations(monkeypatch):
    """calibrate(start=screen): the screen's strength evaluations are stage 1 (none is
    rerun: the solver is called only for the shape search), and the shape search moves
    from the screen's optimum towards the minimum of a known quadratic error surface
    (J = (s − 2)² + (log10 v − log10 0.02)² + 1; the result is lower than the screen's)."""
    import math
    import types

    from mooredsim.diagnosis import calibrate as C

    calls = []

    def fake_error_of(setup, measured, sigma, effects, sensor, **kw):
        p = effects["eff"]
        calls.append(dict(p))
        return (p["s"] - 2.0) ** 2 + (math.log10(p["v"]) - math.log10(0.02)) ** 2 + 1.0, None

    monkeypatch.setattr(C, "error_of", fake_error_of)
    cand = SG.Candidate("c", "test", effect="eff", parameter="s", dose=1.0, off=0.0, bounds=(0.0, 5.0),
                        shape=(SG.Parameter("v", (0.002, 0.05), 0.005),))
    setup = types.SimpleNamespace(effects={}, sensor_cfg={})
    screen = C.calibrate(setup, None, None, cand, amplitude=1.5, error_before=10.0, max_evals=4, max_evals_shape=0)
    n_screen = len(calls)
    assert n_screen == len(screen["evaluations"]) and all(c["v"] == 0.005 for c in calls)
    calls.clear()
    full = C.calibrate(setup, None, None, cand, error_before=10.0, max_evals_shape=10, start=screen)
    assert len(calls) == len(full["evaluations"]) - n_screen <= 10
    assert all(c["v"] != 0.005 or c["s"] != screen["value"] for c in calls)  # the screen's optimum is not rerun
    assert full["error_strength_only"] == screen["error_after"]
    assert full["error_after"] < screen["error_after"] - 0.1
    with pytest.raises(SG.SignatureError, match="start is a calibration of"):
        C.calibrate(setup, None, None, dataclasses.replace(cand, name="other"), error_before=10.0, start=screen)
