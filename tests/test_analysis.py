"""Tests of mooredsim.analysis: crossings, PDFs, spectra, skill, noise floor, PIANC stats.

References: MHKiT-Python 1.1 ``mhkit.utils.upcrossing`` (heights, periods),
``scipy.signal.welch``, analytic results (sine waves, the Rayleigh law of narrow-band
Gaussian amplitudes, Longuet-Higgins 1952) and the bisector CORR values of the project
notes (Mazzaretto et al. 2022).
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.signal
import xarray as xr

from mooredsim.analysis import crossings, noise, pdfs, skill, spectra, stats
from mooredsim.analysis.records import make_record
from mooredsim.conventions import CHANNEL_NAMES

DT = 0.2
CFG = dict(skill.DEFAULT_ANALYSIS)
#: per-channel standard deviations of the synthetic records (m, rad, m s-2): typical moored-ferry values
STD = np.array([0.2, 0.3, 0.1, 0.01, 0.003, 0.004, 0.05, 0.05, 0.05])


def gaussian_process(seed: int, n: int, fp: float = 0.1, bw: float = 0.01, lf: float = 0.3) -> np.ndarray:
    """Rows of a stationary Gaussian process (9, n): a Gaussian-shaped spectrum at ``fp`` Hz
    (width ``bw``) plus a low-frequency peak of relative height ``lf`` at 0.02 Hz, random
    phases and Rayleigh amplitudes, scaled to the :data:`STD` of each channel."""
    rng = np.random.default_rng(seed)
    f = np.fft.rfftfreq(n, DT)
    S = np.exp(-0.5 * ((f - fp) / bw) ** 2) + lf * np.exp(-0.5 * ((f - 0.02) / 0.004) ** 2)
    z = rng.standard_normal((9, f.size)) + 1j * rng.standard_normal((9, f.size))
    x = np.fft.irfft(np.sqrt(S) * z, n)
    return x / x.std(axis=1, keepdims=True) * STD[:, None]


def record(seed: int, n: int, **kw) -> xr.DataArray:
    return make_record(gaussian_process(seed, n, **kw), np.arange(n) * DT)


def model(seeds, n, **kw) -> xr.DataArray:
    return xr.concat([record(s, n, **kw) for s in seeds], dim="seed").assign_coords(seed=list(seeds))


# ---------------------------------------------------------------- crossings

def test_sine_waves_have_the_analytic_height_amplitudes_and_period():
    """A sine A sin(2π t/T + φ) + c: H_PP = 2A, A⁺ = A⁻ = A to the sampling bound
    A(1 − cos(π dt/T)), T_ZZ = T to 1e-6 s (crossings are linear to 2nd order); the
    number of complete waves is the number of crossings minus one."""
    A, T, phi, c = 0.7, 10.0, 0.3, 1.5
    t = np.arange(3000) * DT
    x = A * np.sin(2 * np.pi * t / T + phi) + c
    w = crossings.upcrossing_waves(x, DT)
    n_cross = np.sum((np.arange(-1, 70) * T - phi * T / (2 * np.pi) > 0)
                     & (np.arange(-1, 70) * T - phi * T / (2 * np.pi) < t[-1]))
    assert w["counts"] == n_cross - 1
    n = w["counts"]
    tol = A * (1 - np.cos(np.pi * DT / T)) + 1e-12
    # the mean of a record of non-integer periods is not exactly c: allow its offset
    off = abs(x.mean() - c)
    np.testing.assert_allclose(w["H_PP"][:n], 2 * A, atol=2 * tol)
    np.testing.assert_allclose(w["A_pos"][:n], A, atol=tol + off)
    np.testing.assert_allclose(w["A_neg"][:n], A, atol=tol + off)
    np.testing.assert_allclose(w["T_ZZ"][:n], T, atol=1e-6 + 1e-3 * off)


def test_exact_zeros_count_once_and_touches_do_not_count():
    """[−2, 0, −1, 1, 0, 1, −1, 2, 0] (mean exactly 0): the touch of zero from below
    (−2, 0, −1) and from above (1, 0, 1) are not crossings; crossings (linear
    interpolation) at 2.5 dt and (6 + 1/3) dt; one wave of samples [1, 0, 1, −1]: H = 2,
    A⁺ = A⁻ = 1, T = (3 + 5/6) dt; and −1, 0, +1 counts
    once with the crossing at the zero sample."""
    x = np.array([-2.0, 0.0, -1.0, 1.0, 0.0, 1.0, -1.0, 2.0, 0.0])
    w = crossings.upcrossing_waves(x, DT)
    assert w["counts"] == 1
    assert w["H_PP"][0] == 2.0 and w["A_pos"][0] == 1.0 and w["A_neg"][0] == 1.0
    assert w["T_ZZ"][0] == pytest.approx((3 + 5 / 6) * DT, abs=1e-12)
    y = np.array([-1.0, 0.0, 1.0, 0.0, -1.0, 0.0, 1.0, 0.0])  # mean 0
    wy = crossings.upcrossing_waves(y, DT)
    assert wy["counts"] == 1
    assert wy["T_ZZ"][0] == pytest.approx(4 * DT, abs=1e-12)
    assert wy["H_PP"][0] == 2.0


def test_crossings_match_mhkit_upcrossing_on_data_without_exact_zeros():
    """Against mhkit.utils.heights/periods (about the mean): the same number of waves;
    heights equal except where MHKiT's window (one sample earlier at both ends: the last
    negative samples i_k, i_k+1) changes an extreme — ≥ 99 % identical, and every
    difference bounded by max(|d[i_k]|, |d[i_k+1]|); each interpolated period within
    one dt of MHKiT's sample-time period, and their sums within dt."""
    mu = pytest.importorskip("mhkit.utils")
    x = gaussian_process(3, 54000)[1]
    d = x - x.mean()
    assert not np.any(d == 0)
    t = np.arange(d.size) * DT
    w = crossings.upcrossing_waves(x, DT)
    n = int(w["counts"])
    h_ref = mu.heights(t, d.copy())
    p_ref = mu.periods(t, d.copy())
    assert n == h_ref.size == p_ref.size
    dh = np.abs(w["H_PP"][:n] - h_ref)
    assert np.mean(dh < 1e-12 * d.std()) >= 0.99
    ind = mu.upcrossing(t, d.copy())
    bound = np.maximum(np.abs(d[ind[:-1]]), np.abs(d[ind[1:]]))
    assert np.all(dh <= bound + 1e-15)
    assert np.max(np.abs(w["T_ZZ"][:n] - p_ref)) <= DT
    assert abs(w["T_ZZ"][:n].sum() - p_ref.sum()) <= DT


def test_narrow_band_gaussian_amplitudes_follow_rayleigh():
    """Narrow-band Gaussian process (bandwidth 0.005 Hz at 0.1 Hz, 10 h, ≈ 3600 waves):
    mean A_ZP = σ √(π/2) within 3 % (≈ 3.5 standard errors) and
    P(A > kσ) = exp(−k²/2) for k = 0.5 … 2.5 within 0.025 (≈ 3 binomial standard errors
    for ≈ 3600 independent waves)."""
    x = gaussian_process(5, 180000, bw=0.005, lf=0.0)[0]
    s = x.std()
    a = crossings.wave_series(x, DT)["A_ZP"][0]
    assert a.mean() == pytest.approx(s * np.sqrt(np.pi / 2), rel=0.03)
    for k in (0.5, 1.0, 1.5, 2.0, 2.5):
        assert np.mean(a > k * s) == pytest.approx(np.exp(-k * k / 2), abs=0.025)


def test_bad_records_raise_clear_errors():
    """Non-uniform time, wrong channels and NaN are refused, naming the fault."""
    rec = record(1, 3000)
    t = rec["time"].values.copy()
    t[10] += 0.05
    with pytest.raises(ValueError, match="not uniform"):
        crossings.record_dt(rec.assign_coords(time=t))
    with pytest.raises(ValueError, match="channels"):
        skill.summarise(rec.assign_coords(channel=[c.upper() for c in CHANNEL_NAMES]), CFG)
    bad = rec.copy()
    bad[3, 7] = np.nan
    with pytest.raises(ValueError, match="non-finite"):
        skill.summarise(bad, CFG)
    with pytest.raises(KeyError, match="segment_s"):
        skill.summarise(rec, {k: v for k, v in CFG.items() if k != "segment_s"})


# ---------------------------------------------------------------- PDFs

def test_fixed_bins_edges_overflow_and_degree_widths():
    """Bins start at 0 with the paper's widths (rotations: 0.05° in rad), a value on an edge
    goes up, values beyond n_bins·width go to the overflow bin, masses sum to 1."""
    w = pdfs.series_widths(CFG)
    i_roll = pdfs.SERIES.index("A_ZP:roll")
    i_surge_t = pdfs.SERIES.index("T_ZZ:surge")
    i_acc_t = pdfs.SERIES.index("T_ZZ:acc_x")
    i_acc_h = pdfs.SERIES.index("H_PP:acc_z")
    assert w[i_roll] == pytest.approx(0.05 * np.pi / 180, rel=1e-15)
    assert (w[i_surge_t], w[i_acc_t], w[i_acc_h], w[0]) == (2.5, 1.5, 0.025, 0.05)
    vals = [np.array([]) for _ in pdfs.SERIES]
    vals[0] = np.array([0.0, 0.049, 0.05, 0.1, 4.99, 5.0, 60.0])
    masses, counts = pdfs.histogram_masses(vals, w, 100)
    assert masses.shape == (27, 101) and counts[0] == 7
    expect = np.zeros(101)
    expect[[0, 1, 2, 99, 100]] = [2, 1, 1, 1, 2]
    np.testing.assert_allclose(masses[0], expect / 7)
    assert masses[1].sum() == 0 and counts[1] == 0


def test_bhattacharyya_identical_disjoint_and_joint_is_mean_of_27():
    """BHA = 1 for identical masses, 0 for disjoint ones; the joint BHA equals the BHA of
    the 27 concatenated PDFs weighted 1/27 (= the mean of the 27), to 1e-14."""
    rng = np.random.default_rng(2)
    p = rng.random((27, 101))
    p /= p.sum(axis=1, keepdims=True)
    q = rng.random((27, 101))
    q /= q.sum(axis=1, keepdims=True)
    np.testing.assert_allclose(pdfs.bhattacharyya(p, p), 1.0, rtol=1e-14)
    a = np.zeros((1, 10))
    a[0, :5] = 0.2
    b = np.zeros((1, 10))
    b[0, 5:] = 0.2
    assert pdfs.bhattacharyya(a, b)[0] == 0.0
    bc = pdfs.bhattacharyya(p, q)
    concat = np.sqrt((p.ravel() / 27) * (q.ravel() / 27)).sum()
    assert pdfs.joint_bhattacharyya(bc) == pytest.approx(concat, rel=1e-14)


def test_mean_pdf_skips_seeds_without_waves_and_empty_measured_is_nan():
    """The mean numerical PDF averages the seeds that have values; a measured series with
    no value gives BHA NaN and is left out of the joint."""
    p = np.zeros((3, 2, 4))
    p[0, 0] = [1, 0, 0, 0]
    p[1, 0] = [0, 1, 0, 0]
    p[:2, 1] = [0.5, 0.5, 0, 0]
    counts = np.array([[4, 2], [4, 2], [0, 0]])
    mean, total = pdfs.mean_pdf(p, counts)
    np.testing.assert_allclose(mean[0], [0.5, 0.5, 0, 0])
    assert total.tolist() == [8, 4]
    q = np.array([[0.5, 0.5, 0, 0], [0, 0, 0, 0]])
    bc = pdfs.bhattacharyya(mean, q, np.array([2, 0]))
    assert bc[0] == pytest.approx(1.0) and np.isnan(bc[1])
    assert pdfs.joint_bhattacharyya(bc) == pytest.approx(1.0)


# ---------------------------------------------------------------- spectra

def test_welch_matches_scipy():
    """welch_spectra equals scipy.signal.welch (fs = 1/dt, nperseg = segment_s/dt,
    noverlap = nperseg//2, Hann, constant detrend) on f ≤ f_max to 1e-10 relative."""
    x = gaussian_process(4, 20000)
    f, S = spectra.welch_spectra(x, DT, 600.0, 0.33)
    f_ref, S_ref = scipy.signal.welch(x, fs=1 / DT, nperseg=3000, noverlap=1500)
    keep = f_ref <= 0.33 + 1e-12
    np.testing.assert_allclose(f, f_ref[keep], rtol=1e-12)
    np.testing.assert_allclose(S, S_ref[:, keep], rtol=1e-10, atol=1e-10 * S_ref.max())
    # odd segment length takes the general path
    f3, S3 = spectra.welch_spectra(x[:2, :9001], DT, 600.2, 2.5)
    f3r, S3r = scipy.signal.welch(x[:2, :9001], fs=1 / DT, nperseg=3001, noverlap=1500)
    np.testing.assert_allclose(S3, S3r, rtol=1e-10, atol=1e-10 * S3r.max())


def test_spectrum_of_an_on_bin_sine_integrates_to_its_variance():
    """Parseval: a sine of amplitude A on a Welch bin gives Σ S Δf = A²/2 to 1e-10."""
    A, f0 = 0.4, 30 / 600.0
    t = np.arange(18000) * DT
    x = A * np.sin(2 * np.pi * f0 * t + 0.4)
    f, S = spectra.welch_spectra(x, DT, 600.0, 2.5)
    assert S.sum() * (f[1] - f[0]) == pytest.approx(A * A / 2, rel=1e-10)


def test_bisector_corr_values_of_the_notes_and_its_closed_form():
    """CORR(x, 1.2x) = 0.920 and CORR(1.2x, x) = 0.940 (x = model; notes, 3 decimals) for
    a ramp x from 1 to 11; for any x with r = mean²/var,
    CORR(x, 1.2x)² = (1 + 0.04 r)/(1.04 + 0.08 r) (algebra) to 1e-12; CORR(y, y) = 1."""
    x = np.linspace(1.0, 11.0, 1001)
    assert spectra.bisector_corr(x, 1.2 * x) == pytest.approx(0.920, abs=5e-4)
    assert spectra.bisector_corr(1.2 * x, x) == pytest.approx(0.940, abs=5e-4)
    z = np.random.default_rng(0).random(500) + 0.3
    r = z.mean() ** 2 / z.var()
    assert spectra.bisector_corr(z, 1.2 * z) ** 2 == pytest.approx((1 + 0.04 * r) / (1.04 + 0.08 * r), rel=1e-12)
    assert spectra.bisector_corr(z, z) == 1.0


def test_spectral_skill_normalisations():
    """nRMSE uses unit-area spectra (a model twice the measurement scores 0) while CORR
    penalises the bias (< 1); the joint CORR is unchanged when one channel's unit changes
    (both spectra × 1e6), and identical spectra give nRMSE 0, CORR 1."""
    y = np.abs(np.random.default_rng(1).standard_normal((9, 199))) + 0.1
    df = 1 / 600
    same = spectra.spectral_skill(y, y, df)
    assert np.all(same["nrmse"] == 0) and same["nrmse_joint"] == 0
    np.testing.assert_allclose(same["corr"], 1.0)
    assert same["corr_joint"] == pytest.approx(1.0)
    double = spectra.spectral_skill(2 * y, y, df)
    np.testing.assert_allclose(double["nrmse"], 0.0, atol=1e-12)
    assert np.all(double["corr"] < 0.9)
    x = y * (1 + 0.3 * np.sin(np.arange(199) / 10.0))
    k = np.ones((9, 1))
    k[4] = 1e6
    a = spectra.spectral_skill(x, y, df)
    b = spectra.spectral_skill(x * k, y * k, df)
    assert b["corr_joint"] == pytest.approx(a["corr_joint"], rel=1e-12)
    assert b["nrmse_joint"] == pytest.approx(a["nrmse_joint"], rel=1e-12)


def test_band_energy_splits_the_variance():
    """Complementary bands sum to Σ S Δf; a 0.1 Hz sine's energy lies in the 0.05–0.2 Hz band."""
    t = np.arange(18000) * DT
    x = np.tile(0.3 * np.sin(2 * np.pi * 0.1 * t), (9, 1))
    spec = spectra.record_spectra(make_record(x, t), CFG)
    e = spectra.band_energy(spec, {"low": (0.0, 0.05), "wave": (0.05, 0.2), "high": (0.2, 0.34)})
    total = spec.sum("f") * float(spec.f[1] - spec.f[0])
    np.testing.assert_allclose(e.sum("band"), total, rtol=1e-12)
    assert float(e.sel(channel="heave", band="wave")) == pytest.approx(0.045, rel=1e-3)
    with pytest.raises(ValueError, match="band 'bad'"):
        spectra.band_energy(spec, {"bad": (0.2, 0.1)})


def test_segment_length_errors_name_the_setting():
    with pytest.raises(ValueError, match="segment_s"):
        spectra.welch_spectra(np.zeros(5000), DT, 600.1, 0.33)
    with pytest.raises(ValueError, match="shorter than the Welch segment"):
        spectra.welch_spectra(np.zeros(1000), DT, 600.0, 0.33)


# ---------------------------------------------------------------- skill, summaries, noise

def test_identical_model_and_measurement_score_perfectly():
    """Model = measurement: every BHA 1, nRMSE 0, CORR 1 (to 1e-12)."""
    rec = record(7, 18000)
    sc = skill.score(rec.expand_dims(seed=[0]), rec, CFG)
    np.testing.assert_allclose(sc["bha"], 1.0, rtol=1e-12)
    np.testing.assert_allclose(sc["nrmse"], 0.0, atol=1e-12)
    np.testing.assert_allclose(sc["corr"], 1.0, rtol=1e-12)
    assert float(sc["bha_joint"]) == pytest.approx(1.0, rel=1e-12)
    assert float(sc["corr_joint"]) == pytest.approx(1.0, rel=1e-12)


def test_score_from_stored_summaries_equals_score_on_time_series(tmp_path):
    """score_from_summaries on per-seed summaries written to netCDF and read back equals
    score on the time series exactly (same floating-point operations)."""
    m = model([11, 23, 37], 18000)
    meas = record(99, 9000)
    direct = skill.score(m, meas, CFG)
    for i in range(3):
        skill.summarise(m.isel(seed=i, drop=True), CFG).to_netcdf(tmp_path / f"s{i}.nc")
    skill.summarise(meas, CFG).to_netcdf(tmp_path / "meas.nc")
    parts = [xr.load_dataset(tmp_path / f"s{i}.nc") for i in range(3)]
    stored = skill.score_from_summaries(skill.stack_summaries(parts, [11, 23, 37]),
                                        xr.load_dataset(tmp_path / "meas.nc"))
    for name in skill.SCORE_VARIABLES:
        np.testing.assert_array_equal(stored[name].values, direct[name].values, err_msg=name)


def test_summary_size_is_fixed_and_settings_are_checked():
    """Summaries of 1-h and 3-h records have identical shapes; different segment lengths
    are refused with an error naming analysis.segment_s."""
    a = skill.summarise(record(1, 18000), CFG)
    b = skill.summarise(record(2, 54000), CFG)
    assert dict(a.sizes) == dict(b.sizes) == {"series": 27, "bin": 101, "channel": 9, "f": 199}
    x = record(2, 54000).values
    np.testing.assert_allclose(b["mean"], x.mean(axis=1), atol=1e-15)
    np.testing.assert_allclose(b["std"], x.std(axis=1), rtol=1e-12)
    np.testing.assert_allclose(b["A_max"], np.abs(x - x.mean(axis=1, keepdims=True)).max(axis=1), rtol=1e-12)
    c = skill.summarise(record(3, 18000), {**CFG, "segment_s": 300.0})
    with pytest.raises(ValueError, match="segment_s"):
        skill.score_from_summaries(a.expand_dims(seed=[0]), c)


def test_independent_realisations_score_within_the_noise_floor():
    """A fourth independent 1-h realisation of the same process scored against 3 model
    seeds of 3 h: joint BHA, nRMSE and CORR within 4 standard deviations of the
    leave-one-seed-out floor (9 one-hour pseudo-measurements); the floor's joint BHA is
    above 0.97 (notes: 0.97–0.995 for 50–10 bins) and below 1; a model whose wave peak is
    shifted from 0.10 to 0.13 Hz scores well outside the floor."""
    m = model([11, 23, 37], 54000)
    meas = record(41, 18000)
    sc = skill.score(m, meas, CFG)
    fl = noise.noise_floor(m, CFG, duration_s=3600.0)
    assert int(fl["n_comparisons"]) == 9
    assert 0.97 < float(fl["bha_joint_mean"]) < 1.0
    for name in ("bha_joint", "nrmse_joint", "corr_joint"):
        mean, std = float(fl[f"{name}_mean"]), float(fl[f"{name}_std"])
        assert abs(float(sc[name]) - mean) < 4 * std + 1e-12, name
    shifted = skill.score(model([11, 23, 37], 54000, fp=0.13), meas, CFG)
    assert float(shifted["nrmse_joint"]) > float(fl["nrmse_joint_mean"]) + 10 * float(fl["nrmse_joint_std"])
    assert float(shifted["bha_joint"]) < float(fl["bha_joint_mean"]) - 10 * float(fl["bha_joint_std"])


def test_noise_floor_needs_two_seeds():
    with pytest.raises(ValueError, match="at least 2 seeds"):
        noise.noise_floor(model([1], 6000), CFG)


# ---------------------------------------------------------------- PIANC stats

def test_pianc_parameters_of_a_sine_and_of_a_gaussian_record():
    """Sine: A_s = A_max = A (sampling bound), T_s = T_max = T. Gaussian narrow-band
    record: A_s/σ ≈ 2.0 (Rayleigh mean of the highest third of amplitudes,
    Longuet-Higgins 1952: H_1/3 = 4.0 σ, so A_1/3 = 2.0 σ) within 4 %."""
    A, T = 0.25, 12.5
    t = np.arange(9000) * DT
    x = np.tile(A * np.sin(2 * np.pi * t / T + 0.2), (9, 1))
    p = stats.pianc_parameters(make_record(x, t))
    tol = A * (1 - np.cos(np.pi * DT / T)) + abs(x.mean())
    np.testing.assert_allclose(p["A_s"], A, atol=tol)
    np.testing.assert_allclose(p["A_max"], A, atol=tol)
    np.testing.assert_allclose(p["T_s"], T, atol=1e-5)
    np.testing.assert_allclose(p["T_max"], T, atol=1e-5)
    g = make_record(gaussian_process(8, 180000, bw=0.005, lf=0.0), np.arange(180000) * DT)
    pg = stats.pianc_parameters(g)
    np.testing.assert_allclose(pg["A_s"].values / g.std("time").values, 2.0, rtol=0.04)


def test_joint_distribution_marginal_equals_the_amplitude_pdf():
    """Summing the joint A_ZP–T_ZZ mass over periods gives the A_ZP PDF of the summary
    (same fixed bins), to 1e-12; each channel's joint mass sums to 1."""
    rec = record(12, 18000)
    j = stats.joint_amplitude_period(rec, CFG)
    s = skill.summarise(rec, CFG)
    np.testing.assert_allclose(j.sum(("amplitude_bin", "period_bin")), 1.0, rtol=1e-12)
    for ch in CHANNEL_NAMES:
        np.testing.assert_allclose(j.sel(channel=ch).sum("period_bin").values,
                                   s["pdf"].sel(series=f"A_ZP:{ch}").values, atol=1e-12)


def test_noise_floor_from_summaries_is_the_leave_one_seed_out_score():
    """The floor from summaries equals, to 1e-14, the mean and std (ddof 1) of
    score_from_summaries(other seeds, seed s) over s."""
    m = model([1, 2, 3], 9000)
    sums = skill.summarise_seeds(m, CFG)
    fl = noise.noise_floor_from_summaries(sums)
    manual = [skill.score_from_summaries(sums.isel(seed=[k for k in range(3) if k != s]),
                                         sums.isel(seed=s, drop=True)) for s in range(3)]
    for name in ("bha", "bha_joint", "nrmse", "corr_joint"):
        vals = np.array([sc[name].values for sc in manual])
        np.testing.assert_allclose(fl[f"{name}_mean"].values, vals.mean(axis=0), rtol=1e-14)
        np.testing.assert_allclose(fl[f"{name}_std"].values, vals.std(axis=0, ddof=1), rtol=1e-12)
    assert int(fl["n_comparisons"]) == 3


def _numpy_masses(values, widths, nb):
    """The numpy reference of histogram_masses (its implementation before the numba pass)."""
    out = np.zeros((len(values), nb + 1))
    for s, v in enumerate(values):
        if v.size:
            out[s] = np.bincount(np.minimum(np.floor(v / widths[s]).astype(np.int64), nb),
                                 minlength=nb + 1) / v.size
    return out


def test_histogram_masses_equal_the_numpy_bincount_bit_for_bit():
    """The numba bin counting gives exactly the masses of numpy floor/minimum/bincount
    (reference: that expression; tolerance: none) on values of every kind of series,
    exact bin edges, the overflow bin and empty series; a negative or NaN value raises
    naming the series."""
    rng = np.random.default_rng(7)
    w = pdfs.series_widths(CFG)
    vals = []
    for s in range(27):
        n = int(rng.integers(0, 3000)) if s != 5 else 0
        v = rng.gamma(2.0, 20.0 * w[s], n)
        v[: n // 10] = rng.integers(0, 120, n // 10) * w[s]  # exact edges, some beyond nb
        vals.append(v)
    got, counts = pdfs.histogram_masses(vals, w, 100)
    ref = _numpy_masses(vals, w, 100)
    assert np.array_equal(got, ref) and got.dtype == ref.dtype
    assert list(counts) == [v.size for v in vals] and got[5].sum() == 0
    assert got[:, 100].sum() > 0  # the overflow bin was exercised
    for bad in (-1e-9, np.nan):
        vals[3] = np.array([0.1, bad])
        with pytest.raises(ValueError, match=pdfs.SERIES[3]):
            pdfs.histogram_masses(vals, w, 100)
