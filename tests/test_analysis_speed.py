"""Bit-identity of the fast analysis paths of a catalog run to their reference formulations.

The catalog's per-run analysis (Welch spectra, the sensor chain's high-pass) was sped up
with numba kernels that perform the same floating-point operations in the same order.
These tests check that the numbers are unchanged (so ``versions.ANALYSIS``
holds): each compares, with exact equality (tolerance 0), the production function with
the formulation it replaced (kept here verbatim as the reference) or with scipy itself.
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.fft
from scipy import signal

from mooredsim.analysis import crossings, spectra
from mooredsim.catalog import jobs


def reference_welch(x, dt, segment_s, f_max_hz):
    """``welch_spectra`` as it was before the numba kernels (numpy formulation)."""
    x = np.asarray(x, dtype=np.float64)
    nper = spectra.segment_samples(segment_s, dt)
    n_t = x.shape[-1]
    step = nper - nper // 2
    n_seg = (n_t - nper) // step + 1
    fs = 1.0 / dt
    k_max = min(int(np.floor(f_max_hz * segment_s + 1e-9)), nper // 2)
    f = np.arange(k_max + 1) / (nper * dt)
    win = 0.5 - 0.5 * np.cos(2.0 * np.pi * np.arange(nper) / nper)
    lead = x.shape[:-1]
    xf = x.reshape(-1, n_t)
    w_fft = scipy.fft.rfft(win)[: k_max + 1]
    power = np.empty((xf.shape[0], k_max + 1))
    h = nper // 2
    segs = np.empty((n_seg, nper))
    for r in range(xf.shape[0]):
        blocks = xf[r, : (n_seg + 1) * h].reshape(n_seg + 1, h)
        np.multiply(blocks[:-1], win[:h], out=segs[:, :h])
        np.multiply(blocks[1:], win[h:], out=segs[:, h:])
        bsum = blocks.sum(axis=-1)
        seg_mean = (bsum[:-1] + bsum[1:]) / nper
        spec = scipy.fft.rfft(segs, axis=-1)[:, : k_max + 1]
        spec -= seg_mean[:, None] * w_fft
        power[r] = (spec.real ** 2 + spec.imag ** 2).mean(axis=0)
    power = power.reshape(*lead, k_max + 1)
    power *= 1.0 / (fs * np.sum(win ** 2))
    onesided = np.full(k_max + 1, 2.0)
    onesided[0] = 1.0
    if k_max == nper // 2:
        onesided[-1] = 1.0
    return f, power * onesided


def record(seed, shape):
    """A drifting, wave-like record with a mean offset (the cases a catalog run has)."""
    rng = np.random.default_rng(seed)
    return 0.3 + np.cumsum(rng.standard_normal(shape), axis=-1) * 1e-3 + rng.standard_normal(shape)


@pytest.mark.parametrize("shape, dt, segment_s, f_max_hz", [
    ((9, 54_001), 0.2, 600.0, 0.5),     # a 3-h catalog run: 35 segments, the store band
    ((9, 18_000), 0.2, 600.0, 0.33),    # a 1-h measured record, the comparison band
    ((2, 3, 9_001), 0.2, 600.0, 2.5),   # leading dims, every bin up to Nyquist
    ((4_000,), 0.1, 100.0, 1.0),        # one 1-D series, a different step
])
def test_welch_is_bit_identical_to_the_numpy_formulation(shape, dt, segment_s, f_max_hz):
    x = record(len(shape) + shape[-1], shape)
    f, S = spectra.welch_spectra(x, dt, segment_s, f_max_hz)
    f0, S0 = reference_welch(x, dt, segment_s, f_max_hz)
    np.testing.assert_array_equal(f, f0)
    np.testing.assert_array_equal(S, S0)
    # and the reference is Welch as scipy computes it (to rounding)
    fs, Ss = signal.welch(x, fs=1.0 / dt, nperseg=int(round(segment_s / dt)))
    np.testing.assert_allclose(S, Ss[..., : f.size], rtol=1e-9, atol=1e-12 * Ss.max())


def reference_upcrossing(x, dt):
    """The zero up-crossing kernel as it was before the fused, four-row version, in
    plain Python (the same IEEE operations): per row, the mean, a stored de-meaned copy
    ``d`` with its sum of squares and max |d|, then the crossing pass over ``d``."""
    out = []
    for row in np.atleast_2d(x):
        n = row.size
        m = 0.0
        for v in row:
            m += float(v)
        m /= n
        d = [float(v) - m for v in row]
        ss = 0.0
        amax = 0.0
        for v in d:
            ss += v * v
            amax = max(amax, abs(v))
        last_sign = next((1 if v > 0 else -1 for v in d if v != 0.0), 0)
        last_neg, n_cross, t_prev, wmax, wmin = -1, 0, 0.0, 0.0, 0.0
        waves = []
        for i, v in enumerate(d):
            if v < 0.0:
                last_neg, last_sign = i, -1
            elif v > 0.0:
                if last_sign < 0:
                    j = last_neg
                    tc = (j + (-d[j]) / (d[j + 1] - d[j])) * dt
                    if n_cross > 0:
                        waves.append((wmax - wmin, wmax, -wmin, tc - t_prev))
                    n_cross += 1
                    t_prev = tc
                    wmax = wmin = d[j + 1]
                    for k in range(j + 2, i + 1):
                        wmax = max(wmax, d[k])
                        wmin = min(wmin, d[k])
                    last_sign = 1
                    continue
                last_sign = 1
            if n_cross > 0:
                wmax = max(wmax, v)
                wmin = min(wmin, v)
        out.append((np.array(waves).reshape(-1, 4), (m, np.sqrt(ss / n), amax)))
    return out


@pytest.mark.parametrize("n_rows", [1, 4, 9])
def test_upcrossing_kernel_is_bit_identical_to_the_row_by_row_formulation(n_rows):
    """Every wave and moment of the fused kernel equals the plain two-pass formulation
    exactly, on drifting wave-like rows and on a quantised row with exact zeros and
    touches of the mean (rows in groups of four and a remainder)."""
    x = record(n_rows, (n_rows, 6_001))
    x[-1] = np.round(np.sin(np.arange(6_001) * 0.37) * 3.0) / 3.0 + 0.25
    w = crossings.upcrossing_waves(x, 0.2)
    for c, (waves, moments) in enumerate(reference_upcrossing(x, 0.2)):
        n = int(w["counts"][c])
        assert n == waves.shape[0] > 100
        got = np.column_stack([w["H_PP"][c, :n], w["A_pos"][c, :n], w["A_neg"][c, :n], w["T_ZZ"][c, :n]])
        np.testing.assert_array_equal(got, waves)
        assert (w["mean"][c], w["std"][c], w["abs_max"][c]) == moments


def test_welch_window_cache_does_not_leak_between_settings():
    """Two segment lengths in turn give the same spectra as each alone (cached windows keyed by length)."""
    x = record(3, (2, 12_000))
    a1 = spectra.welch_spectra(x, 0.2, 600.0, 0.5)[1]
    b1 = spectra.welch_spectra(x, 0.2, 200.0, 0.5)[1]
    np.testing.assert_array_equal(spectra.welch_spectra(x, 0.2, 600.0, 0.5)[1], a1)
    np.testing.assert_array_equal(b1, reference_welch(x, 0.2, 200.0, 0.5)[1])


@pytest.mark.parametrize("order, corner_s", [(2, 25.0), (4, 40.0), (1, 25.0)])
def test_sensor_high_pass_is_scipy_sosfilt_bit_for_bit(order, corner_s):
    """The job's in-place DF-II-transposed recursion equals scipy.signal.sosfilt with the
    steady-state initial condition scaled by the first sample, exactly."""
    sos = signal.butter(order, 1.0 / corner_s, btype="highpass", fs=5.0, output="sos")
    zi0 = signal.sosfilt_zi(sos)
    x = record(order, 54_001)
    want, _ = signal.sosfilt(sos, x, zi=zi0 * x[0])
    got = x.copy()
    jobs._sosfilt_inplace(np.ascontiguousarray(sos), got, np.ascontiguousarray(zi0), got[0])
    np.testing.assert_array_equal(got, want)


def fake_run(seed, n=6_001, dt=0.2):
    """A solver-output-shaped Dataset (motion (time, dof), acceleration_sensor (time, axis))."""
    import xarray as xr

    from mooredsim.conventions import DOFS

    t = 300.0 + np.arange(n) * dt
    return xr.Dataset({"motion": (("time", "dof"), record(seed, (6, n)).T * 0.05),
                       "acceleration_sensor": (("time", "axis"), record(seed + 1, (3, n)).T * 0.01)},
                      coords={"time": t, "dof": list(DOFS), "axis": ["x", "y", "z"]}, attrs={"failed": False})


def test_the_job_sensor_chain_buffer_gives_each_run_its_own_record_exactly():
    """The catalog job's reused work buffer (SensorChain.buffer / values(out=…)) yields,
    run after run, exactly the record of a fresh array: the stacking kernel copies
    values, and nothing of the previous run survives in the buffer."""
    sensor = {"gravity_leakage": True, "highpass": {"channels": ["heave"], "order": 2, "corner_period_s": 25.0},
              "demean": ["surge", "sway", "heave"]}
    chain = jobs.SensorChain(sensor)
    runs = [fake_run(s) for s in (1, 2, 3)]
    fresh = [jobs.SensorChain(sensor).values(r) for r in runs]
    for r, want in zip(runs, fresh):
        got = chain.values(r, out=chain.buffer(r))
        np.testing.assert_array_equal(got, want)
        assert got is chain.buffer(r)
    # orientation of the stacking: roll, pitch, yaw pass untouched (not demeaned, not filtered)
    np.testing.assert_array_equal(fresh[0][3:6], runs[0]["motion"].values[:, 3:6].T)
    with pytest.raises(jobs.CatalogJobError, match="buffer"):
        chain.values(runs[0], out=np.empty((9, 10)))


def test_butterworth_high_pass_design_is_scipy_bit_for_bit():
    """``analysis.highpass`` (no scipy.signal import) gives the sections of
    ``scipy.signal.butter(order, fc, "highpass", fs=fs, output="sos")`` and the initial
    state of ``scipy.signal.sosfilt_zi`` exactly (tolerance 0, same dtype), for the
    sensor model's orders 1 and 2, 60 corner periods from 0.5 s to 1 h (and the default
    25 s) and sample rates 0.5–100 Hz incl. the catalog's 5 Hz (dt 0.2 s)."""
    from mooredsim.analysis.highpass import butter_highpass_sos, sosfilt_zi

    n = 0
    for order in (1, 2):
        for period in [*np.geomspace(0.5, 3600.0, 60), 25.0]:
            for fs in (0.5, 1.0, 2.0, 5.0, 10.0, 20.0, 100.0, 1 / 0.2, 1 / 0.05):
                fc = 1.0 / period
                if fc >= 0.5 * fs:
                    continue
                ref = signal.butter(order, fc, btype="highpass", fs=fs, output="sos")
                sos = butter_highpass_sos(order, fc, fs)
                assert sos.dtype == ref.dtype and sos.shape == ref.shape
                assert np.array_equal(sos, ref), (order, period, fs)
                assert np.array_equal(sosfilt_zi(sos), signal.sosfilt_zi(ref)), (order, period, fs)
                n += 1
    assert n > 900


def test_butterworth_high_pass_design_refuses_bad_order_and_corner():
    from mooredsim.analysis.highpass import butter_highpass_sos

    with pytest.raises(ValueError, match="order"):
        butter_highpass_sos(3, 0.04, 5.0)
    with pytest.raises(ValueError, match="corner"):
        butter_highpass_sos(2, 2.5, 5.0)  # at Nyquist


def test_the_job_sensor_chain_does_not_import_scipy_signal():
    """A catalog job's sensor chain designs its high-pass without importing
    ``scipy.signal`` (≈ 0.8 s CPU per job, docs/catalog.md); checked in a fresh
    interpreter, where nothing else imported it before."""
    import subprocess
    import sys

    code = ("import sys\n"
            "from mooredsim.catalog.jobs import SensorChain\n"
            "ch = SensorChain({'highpass': {'channels': ['heave'], 'order': 2, 'corner_period_s': 25.0}})\n"
            "sos, zi = ch._filter(5.0)\n"
            "assert sos.shape == (1, 6) and zi.shape == (1, 2)\n"
            "print('scipy.signal' in sys.modules)\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False", out.stdout + out.stderr
