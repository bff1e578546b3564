"""Welch spectra of records and the paper's spectral skill metrics (Section 2.3.2.2).

Spectra.  ``scipy.signal.welch`` conventions (Welch, 1967), the same segment length
``analysis.segment_s`` for model and measurement: one-sided power spectral density
(units²/Hz, ∫S df = variance), periodic Hann window, 50 % overlap, constant
(mean) detrend per segment, segments that do not fit at the end dropped, mean over
segments.  Frequencies ``f = k / segment_s`` (Hz), cut at ``f ≤ analysis.f_max_hz``
(0.33 Hz in the paper).  :func:`welch_spectra` is a vectorised re-implementation
(tested equal to scipy to 1e-10) that keeps only the retained bins.

Metrics (Mazzaretto, Menéndez & Lobeto, 2022, Ocean Eng. 266, 112756; paper Eqs. 3–4),
with **x = MODEL** (the mean numerical spectrum over seeds) and **y = MEASUREMENT**:

- ``RMSE = √(mean_i (x_i − y_i)²)`` per channel on the spectra as computed (units of
  S); no joint raw RMSE is formed because the 9 channels have different units.
- ``nRMSE``: the RMSE of the **unit-area** spectra ``x / Σ x Δf`` and ``y / Σ y Δf``
  (∫S df = 1 over the retained band, rectangle rule on the Welch bins), in 1/Hz; joint
  nRMSE over the 9 unit-area spectra concatenated (= √ of the mean of the 9 squared
  per-channel values, every channel having the same bins).
- ``CORR = √(Σ(x_i − ȳ)² / Σ[(y_i − x_i)² + (x_i − ȳ)²])`` (bisector correlation), in
  (0, 1], 1 only when x = y, asymmetric: CORR(x, 1.2x) ≠ CORR(1.2x, x).  Per channel on
  the spectra as computed.  Joint CORR over the concatenation of the 9 spectra, each
  channel's x and y divided by the same factor, the measured area ``Σ y Δf``: per-
  channel CORR is unchanged by that common factor, the channels weigh equally, and a
  model/measurement energy bias still counts (unlike on unit-area spectra).

Band energies: :func:`band_energy` integrates a spectrum over given bands.
"""

from __future__ import annotations

import numba
import numpy as np
import xarray as xr

from mooredsim.analysis.crossings import check_record, record_dt
from mooredsim.conventions import CHANNEL_NAMES, CHANNEL_UNITS


def segment_samples(segment_s: float, dt: float) -> int:
    """Welch segment length in samples; error unless ``segment_s / dt`` is an integer."""
    n = int(round(segment_s / dt))
    if n < 2 or abs(n * dt - segment_s) > 1e-6 * segment_s:
        raise ValueError(f"analysis.segment_s = {segment_s} s is not a whole number (≥ 2) of "
                         f"time steps dt = {dt} s")
    return n


@numba.njit(cache=True)
def _window_segments(row, win, n_seg, h, segs):
    """``segs[s] = row[s h : s h + 2 h] * win`` for the ``n_seg`` segments of 50 %
    overlap (``2 h`` samples each); writes ``segs`` only.  The same products as
    numpy's element-wise multiply, so bit-identical to it, without the strided
    half-segment copies."""
    n = 2 * h
    for s in range(n_seg):
        o = s * h
        for i in range(n):
            segs[s, i] = row[o + i] * win[i]


@numba.njit(cache=True)
def _mean_power(spec, k_max, seg_mean, w_fft, out):
    """``out[k] = mean over segments s of |spec[s, k] − seg_mean[s] w_fft[k]|²``
    (real² + imag²) for ``k ≤ k_max``: the constant detrend by linearity and the mean
    power of the retained bins, summed over the segments in order and divided by their
    number.  The operations of ``spec = spec[:, :k_max + 1] - seg_mean[:, None] * w_fft``
    then ``(spec.real ** 2 + spec.imag ** 2).mean(axis=0)`` (numpy reduces the outer
    axis of a C-ordered array row by row; the real × complex product's parts are
    ``m·Re w`` and ``m·Im w``, up to the sign of a zero, which squaring removes), without
    their temporaries."""
    n_seg = spec.shape[0]
    for k in range(k_max + 1):
        out[k] = 0.0
    for s in range(n_seg):
        m = seg_mean[s]
        for k in range(k_max + 1):
            c = spec[s, k]
            w = w_fft[k]
            re = c.real - m * w.real
            im = c.imag - m * w.imag
            out[k] += re * re + im * im
    for k in range(k_max + 1):
        out[k] = out[k] / n_seg


#: per (segment length, last bin kept): the periodic Hann window, its FFT on the kept
#: bins and the density scale (pure functions of the two integers, computed once)
_WINDOWS: dict[tuple[int, int], tuple[np.ndarray, np.ndarray, float]] = {}


def _window(nper: int, k_max: int):
    key = (nper, k_max)
    if key not in _WINDOWS:
        # periodic Hann window (scipy.signal.get_window("hann", n))
        win = 0.5 - 0.5 * np.cos(2.0 * np.pi * np.arange(nper) / nper)
        _WINDOWS[key] = (win, np.fft.rfft(win)[: k_max + 1], float(np.sum(win ** 2)))
    return _WINDOWS[key]


def welch_spectra(x: np.ndarray, dt: float, segment_s: float, f_max_hz: float):
    """One-sided Welch PSD of the rows of ``x`` (…, time) on ``f ≤ f_max_hz``.

    Returns ``(f, S)`` with ``f`` (n_f,) in Hz and ``S`` (…, n_f) in units²/Hz, equal to
    ``scipy.signal.welch(x, fs=1/dt, nperseg=n, noverlap=n // 2)`` restricted to
    ``f ≤ f_max_hz``, where ``n = segment_s / dt``.

    Even ``n`` (the catalog's case): per row, the windowed segments are written by one
    numba pass (:func:`_window_segments`), transformed by one ``numpy.fft.rfft`` call
    into a buffer reused across rows (numpy's pocketfft, bit-identical to
    ``scipy.fft.rfft`` on these lengths, tested), the constant detrend applied by
    linearity and the mean power of the kept bins formed in one pass by
    :func:`_mean_power` — the same floating-point operations in the same order as the
    numpy formulation it replaced, so bit-identical to it (tested).
    """
    x = np.asarray(x, dtype=np.float64)
    nper = segment_samples(segment_s, dt)
    n_t = x.shape[-1]
    if n_t < nper:
        raise ValueError(f"record of {n_t * dt:.1f} s is shorter than the Welch segment "
                         f"analysis.segment_s = {segment_s} s")
    step = nper - nper // 2
    n_seg = (n_t - nper) // step + 1
    fs = 1.0 / dt
    k_max = int(np.floor(f_max_hz * segment_s + 1e-9))
    k_max = min(k_max, nper // 2)
    f = np.arange(k_max + 1) / (nper * dt)
    win, w_fft, win_energy = _window(nper, k_max)
    lead = x.shape[:-1]
    xf = x.reshape(-1, n_t)
    power = np.empty((xf.shape[0], k_max + 1))
    if nper % 2 == 0:
        # 50 % overlap of an even segment: segment k = blocks k and k + 1 of nper/2
        # samples; one row at a time keeps the segments in cache.
        h = nper // 2
        segs = np.empty((n_seg, nper))
        spec = np.empty((n_seg, h + 1), dtype=np.complex128)
        for r in range(xf.shape[0]):
            row = np.ascontiguousarray(xf[r])
            _window_segments(row, win, n_seg, h, segs)
            bsum = row[: (n_seg + 1) * h].reshape(n_seg + 1, h).sum(axis=-1)
            seg_mean = (bsum[:-1] + bsum[1:]) / nper
            # constant detrend by linearity: FFT((s - mean) w) = FFT(s w) - mean FFT(w)
            np.fft.rfft(segs, axis=-1, out=spec)
            _mean_power(spec, k_max, seg_mean, w_fft, power[r])
    else:
        for r in range(xf.shape[0]):
            raw = np.lib.stride_tricks.sliding_window_view(xf[r], nper)[::step][:n_seg]
            spec = np.fft.rfft(raw * win, axis=-1)[:, : k_max + 1]
            spec -= raw.mean(axis=-1)[:, None] * w_fft
            power[r] = (spec.real ** 2 + spec.imag ** 2).mean(axis=0)
    power = power.reshape(*lead, k_max + 1)
    scale = 1.0 / (fs * win_energy)
    power *= scale
    onesided = np.full(k_max + 1, 2.0)
    onesided[0] = 1.0
    if nper % 2 == 0 and k_max == nper // 2:
        onesided[-1] = 1.0
    return f, power * onesided


def record_spectra(record, analysis_cfg: dict) -> xr.DataArray:
    """Welch spectra (channel, f) of a (channel, time) record, cut at ``f_max_hz``."""
    check_record(record)
    dt = record_dt(record)
    try:
        seg, fmax = float(analysis_cfg["segment_s"]), float(analysis_cfg["f_max_hz"])
    except KeyError as err:
        raise KeyError(f"analysis config lacks key {err.args[0]!r} (needed for the spectra)") from None
    f, S = welch_spectra(np.asarray(record.values), dt, seg, fmax)
    return spectra_dataarray(f, S)


def spectra_dataarray(f, S) -> xr.DataArray:
    """Wrap (channel, f) PSD values with coordinates and units."""
    return xr.DataArray(
        S, dims=("channel", "f"),
        coords={"channel": list(CHANNEL_NAMES), "f": ("f", f, {"units": "Hz"}),
                "spectrum_units": ("channel", [f"({u})2 Hz-1" for u in CHANNEL_UNITS])},
        attrs={"units": "channel unit squared per Hz (see spectrum_units)",
               "long_name": "one-sided Welch power spectral density"})


def unit_area(S: np.ndarray, df: float) -> np.ndarray:
    """Spectra (…, f) scaled so that Σ S Δf = 1 on each row; a zero row stays zero."""
    area = S.sum(axis=-1, keepdims=True) * df
    return np.divide(S, area, out=np.zeros_like(S), where=area > 0)


def bisector_corr(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Bisector CORR over the last axis, x = model, y = measurement (module docstring)."""
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    ybar = y.mean(axis=-1, keepdims=True)
    num = ((x - ybar) ** 2).sum(axis=-1)
    den = ((y - x) ** 2).sum(axis=-1) + num
    return np.sqrt(np.divide(num, den, out=np.full(num.shape, np.nan), where=den > 0))


def rmse(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """√(mean (x − y)²) over the last axis."""
    return np.sqrt(((np.asarray(x) - np.asarray(y)) ** 2).mean(axis=-1))


def spectral_skill(x: np.ndarray, y: np.ndarray, df: float) -> dict[str, np.ndarray]:
    """RMSE, nRMSE and CORR per channel and jointly for model ``x`` and measured ``y``
    spectra (channel, f) on the same frequencies (see the module docstring)."""
    if x.shape != y.shape:
        raise ValueError(f"spectra shapes differ: model {x.shape} vs measured {y.shape}")
    xu, yu = unit_area(x, df), unit_area(y, df)
    area_y = y.sum(axis=-1, keepdims=True) * df
    safe = np.where(area_y > 0, area_y, 1.0)
    xs, ys = x / safe, y / safe
    return {
        "rmse": rmse(x, y),
        "nrmse": rmse(xu, yu),
        "nrmse_joint": float(rmse(xu.ravel(), yu.ravel())),
        "corr": bisector_corr(x, y),
        "corr_joint": float(bisector_corr(xs.ravel(), ys.ravel())),
    }


def band_energy(spectrum: xr.DataArray, bands) -> xr.DataArray:
    """Energy ∫ S df (rectangle rule on the spectrum's bins) per channel and band.

    Parameters
    ----------
    spectrum : DataArray (…, channel, f)
        PSD on uniform frequencies ``f`` (Hz), e.g. from :func:`record_spectra`.
    bands : sequence of (f_lo, f_hi) in Hz, or a dict name → (f_lo, f_hi)
        A bin belongs to a band when ``f_lo ≤ f < f_hi``.

    Returns
    -------
    DataArray (…, channel, band) with coordinates ``band`` (names), ``f_lo`` and ``f_hi``;
    units: the channel unit squared (the variance in that band).
    """
    if isinstance(bands, dict):
        names, edges = list(bands), list(bands.values())
    else:
        edges = [tuple(b) for b in bands]
        names = [f"{lo:g}-{hi:g} Hz" for lo, hi in edges]
    f = np.asarray(spectrum["f"].values, dtype=float)
    if f.size < 2:
        raise ValueError("band_energy needs a spectrum with at least 2 frequencies")
    df = float(f[1] - f[0])
    masks = []
    for name, (lo, hi) in zip(names, edges):
        if not hi > lo:
            raise ValueError(f"band {name!r}: upper frequency {hi} Hz must exceed lower {lo} Hz")
        masks.append((f >= lo) & (f < hi))
    m = xr.DataArray(np.array(masks, dtype=float), dims=("band", "f"),
                     coords={"band": names, "f": spectrum["f"].values})
    energy = (spectrum * m).sum("f") * df
    energy = energy.assign_coords(f_lo=("band", [e[0] for e in edges]),
                                  f_hi=("band", [e[1] for e in edges]))
    energy.attrs = {"units": "channel unit squared", "long_name": "spectral energy in band"}
    return energy
