"""Zero up-crossing analysis of motion and acceleration records (paper Section 2.3.2.1).

Definitions (binding for every metric of :mod:`mooredsim.analysis`):

- The signal analysed is ``d(t) = x(t) − mean(x)``: crossings are taken about the
  record mean, so a mean offset (a static surge, a sensor bias) does not change the
  waves.
- **Up-crossing.** Zero samples carry the sign of the last non-zero sample before them
  (a leading run of zeros carries the sign of the first non-zero sample).  An
  up-crossing occurs where that sign changes from negative to positive; a
  ``−1, 0, +1`` sequence therefore counts **once**, and ``−1, 0, −1`` (a touch of zero
  from below) does not count.  The crossing time is interpolated linearly between the
  last negative sample ``j`` and the next sample ``j + 1`` (which is ≥ 0):
  ``t_c = t_j + dt · (−d_j) / (d_{j+1} − d_j)``; it is exact for a zero sample.
  This is the convention of the WAFO toolbox used by the paper (Brodtkorb et al.,
  2000, ``dat2wa`` with level crossings of the mean) and avoids two fine-print
  problems of ``mhkit.utils.upcrossing`` (sample-time periods, which alias T_ZZ bins
  narrower than dt, and double counting of exact zeros).
- **Wave** = the samples between two consecutive up-crossings (indices
  ``j_a + 1 … j_b``).  The first (before the first crossing) and last (after the last
  crossing) incomplete waves are dropped, so a record with ``n`` crossings has
  ``n − 1`` waves.
- Per wave: ``H_PP = max − min`` (peak-to-peak), ``A⁺ = max`` (positive zero-to-peak
  amplitude, ≥ 0), ``A⁻ = −min`` (negative zero-to-peak amplitude, ≥ 0),
  ``T_ZZ = t_c(b) − t_c(a)`` (zero up-crossing period, s).
- **A_ZP series** (one of the 27): the pooled positive and negative amplitudes of all
  the waves, ``[A⁺_1, A⁻_1, A⁺_2, A⁻_2, …]`` (2 values per wave), each paired with its
  wave's period for the joint A_ZP–T_ZZ distributions (paper Figs. 15–17).

Units follow the record (m, rad, m s-2 for amplitudes; s for periods).
"""

from __future__ import annotations

import numba
import numpy as np

from mooredsim.conventions import CHANNEL_NAMES

#: The three zero up-crossing parameters of the paper, in the order of the 27 series.
PARAMETERS = ("H_PP", "A_ZP", "T_ZZ")


@numba.njit(cache=True, inline="always")
def _row_sum(x, c):
    """Σ_i x[c, i], summed in index order."""
    m = 0.0
    for i in range(x.shape[1]):
        m += x[c, i]
    return m


@numba.njit(cache=True)
def _moments(x, moments):
    """``moments[c]`` = (mean, standard deviation (ddof 0), max |x − mean|) of each row
    of ``x`` (channel, time, C-ordered).

    Each sum is taken in index order (``m += x_i``; ``s += d_i²`` with
    ``d_i = x_i − mean``), as a plain loop over one row would; four rows advance
    together, so that the four independent sums overlap instead of each waiting for
    the latency of its previous addition.  The numbers are those of the row-by-row
    loops, to the last bit.
    """
    n_ch, n = x.shape
    c = 0
    while c + 4 <= n_ch:
        m0 = 0.0
        m1 = 0.0
        m2 = 0.0
        m3 = 0.0
        for i in range(n):
            m0 += x[c, i]
            m1 += x[c + 1, i]
            m2 += x[c + 2, i]
            m3 += x[c + 3, i]
        m0 /= n
        m1 /= n
        m2 /= n
        m3 /= n
        s0 = 0.0
        s1 = 0.0
        s2 = 0.0
        s3 = 0.0
        a0 = 0.0
        a1 = 0.0
        a2 = 0.0
        a3 = 0.0
        for i in range(n):
            v0 = x[c, i] - m0
            v1 = x[c + 1, i] - m1
            v2 = x[c + 2, i] - m2
            v3 = x[c + 3, i] - m3
            s0 += v0 * v0
            s1 += v1 * v1
            s2 += v2 * v2
            s3 += v3 * v3
            if abs(v0) > a0:
                a0 = abs(v0)
            if abs(v1) > a1:
                a1 = abs(v1)
            if abs(v2) > a2:
                a2 = abs(v2)
            if abs(v3) > a3:
                a3 = abs(v3)
        moments[c, 0] = m0
        moments[c + 1, 0] = m1
        moments[c + 2, 0] = m2
        moments[c + 3, 0] = m3
        moments[c, 1] = np.sqrt(s0 / n)
        moments[c + 1, 1] = np.sqrt(s1 / n)
        moments[c + 2, 1] = np.sqrt(s2 / n)
        moments[c + 3, 1] = np.sqrt(s3 / n)
        moments[c, 2] = a0
        moments[c + 1, 2] = a1
        moments[c + 2, 2] = a2
        moments[c + 3, 2] = a3
        c += 4
    while c < n_ch:
        m = _row_sum(x, c) / n
        ss = 0.0
        amax = 0.0
        for i in range(n):
            v = x[c, i] - m
            ss += v * v
            if abs(v) > amax:
                amax = abs(v)
        moments[c, 0] = m
        moments[c, 1] = np.sqrt(ss / n)
        moments[c, 2] = amax
        c += 1


@numba.njit(cache=True)
def _upcrossing_row(x, c, m, dt, hpp, apos, aneg, tzz):
    """Waves of row ``c`` of ``x`` (channel, time) about its mean ``m`` (see module
    docstring).

    Writes per-wave H_PP, A⁺, A⁻, T_ZZ into the preallocated output rows (length
    ≥ n_time // 2 + 1) and returns the number of complete waves.  The de-meaned value
    ``d_i = x[c, i] − m`` is formed where it is used (one rounding, the same number at
    every use): no de-meaned copy of the row is stored.  Pure, deterministic.
    """
    row = x[c]
    n = row.shape[0]
    # sign of the last non-zero sample; start with the first non-zero one
    last_sign = 0
    for i in range(n):
        v = row[i] - m
        if v > 0.0:
            last_sign = 1
            break
        if v < 0.0:
            last_sign = -1
            break
    last_neg = -1
    n_cross = 0
    t_prev = 0.0
    wmax = 0.0
    wmin = 0.0
    nw = 0
    for i in range(n):
        v = row[i] - m
        if v < 0.0:
            last_neg = i
            last_sign = -1
        elif v > 0.0:
            if last_sign < 0:
                j = last_neg
                dj = row[j] - m
                dk = row[j + 1] - m
                tc = (j + (-dj) / (dk - dj)) * dt
                if n_cross > 0:
                    # close the wave: its samples are (previous crossing, j]
                    hpp[nw] = wmax - wmin
                    apos[nw] = wmax
                    aneg[nw] = -wmin
                    tzz[nw] = tc - t_prev
                    nw += 1
                n_cross += 1
                t_prev = tc
                # the new wave starts at sample j + 1
                wmax = dk
                wmin = dk
                for k in range(j + 2, i + 1):
                    dd = row[k] - m
                    if dd > wmax:
                        wmax = dd
                    if dd < wmin:
                        wmin = dd
                last_sign = 1
                continue
            last_sign = 1
        # (selects, not branches: a rising or falling stretch would make branches on
        # the running extremes hard to predict)
        wmax = v if v > wmax else wmax
        wmin = v if v < wmin else wmin
    return nw


@numba.njit(cache=True)
def _upcrossing_all(x, dt, hpp, apos, aneg, tzz, counts, moments):
    """:func:`_moments` of ``x`` (channel, time, C-ordered), then
    :func:`_upcrossing_row` of each row about its mean."""
    _moments(x, moments)
    for c in range(x.shape[0]):
        counts[c] = _upcrossing_row(x, c, moments[c, 0], dt, hpp[c], apos[c], aneg[c], tzz[c])


def record_dt(record) -> float:
    """Uniform sample step (s) of a record's ``time`` coordinate; clear error otherwise."""
    if "time" not in record.dims:
        raise ValueError(f"record has dims {record.dims}; a 'time' dimension is required")
    t = np.asarray(record["time"].values, dtype=float)
    if t.size < 3:
        raise ValueError(f"record has {t.size} time samples; at least 3 are required")
    steps = np.diff(t)
    dt = float((t[-1] - t[0]) / (t.size - 1))
    if dt <= 0 or np.max(np.abs(steps - dt)) > 1e-6 * dt:
        bad = int(np.argmax(np.abs(steps - dt)))
        raise ValueError(
            f"record time step is not uniform: step {steps[bad]!r} s at t = {t[bad]!r} s "
            f"differs from the mean step {dt!r} s")
    return dt


def check_record(record) -> None:
    """Raise a clear error unless ``record`` is a (channel, time) DataArray of finite values."""
    if tuple(record.dims[-2:]) != ("channel", "time"):
        raise ValueError(f"record dims are {record.dims}; expected (..., 'channel', 'time')")
    labels = tuple(str(c) for c in record["channel"].values)
    if labels != CHANNEL_NAMES:
        raise ValueError(f"record channels are {labels}; expected {CHANNEL_NAMES} in this order")
    values = np.asarray(record.values)
    # NaN or inf anywhere makes the sum non-finite (an overflowing sum is re-checked)
    if not np.isfinite(values.sum()) and not np.all(np.isfinite(values)):
        bad = np.argwhere(~np.isfinite(values))[0]
        raise ValueError(f"record has a non-finite value at index {tuple(int(b) for b in bad)} "
                         f"(dims {record.dims})")


def upcrossing_waves(x: np.ndarray, dt: float):
    """Zero up-crossing waves of the rows of ``x`` (channel, time), about each row's mean.

    Parameters
    ----------
    x : array (n_channel, n_time) or (n_time,)
        Uniformly sampled signals, any unit.
    dt : float
        Sample step (s).

    Returns
    -------
    dict with arrays ``H_PP``, ``A_pos``, ``A_neg``, ``T_ZZ`` of shape
    (n_channel, max_waves), valid up to ``counts[c]`` in row ``c`` (NaN beyond), and
    ``counts`` (n_channel,) — the number of complete waves per channel — and ``mean``,
    ``std`` (ddof 0), ``abs_max`` (max |x − mean|) per channel.
    """
    x = np.asarray(x, dtype=np.float64)
    squeeze = x.ndim == 1
    x = np.ascontiguousarray(np.atleast_2d(x))
    if x.ndim != 2:
        raise ValueError(f"x must be 1-D or 2-D (channel, time); got shape {x.shape}")
    if not dt > 0:
        raise ValueError(f"dt must be positive; got {dt!r}")
    n_ch, n_t = x.shape
    width = n_t // 2 + 1
    out = {k: np.empty((n_ch, width)) for k in ("H_PP", "A_pos", "A_neg", "T_ZZ")}
    counts = np.zeros(n_ch, dtype=np.int64)
    moments = np.empty((n_ch, 3))
    _upcrossing_all(x, float(dt), out["H_PP"], out["A_pos"], out["A_neg"], out["T_ZZ"], counts, moments)
    wmax = int(counts.max()) if n_ch else 0
    res = {k: v[:, :wmax] for k, v in out.items()}
    beyond = np.arange(wmax)[None, :] >= counts[:, None]
    for v in res.values():
        v[beyond] = np.nan
    res["counts"] = counts
    res["mean"], res["std"], res["abs_max"] = moments[:, 0], moments[:, 1], moments[:, 2]
    if squeeze:
        res = {k: v[0] for k, v in res.items()}
    return res


def wave_series(x: np.ndarray, dt: float) -> dict[str, list[np.ndarray]]:
    """The zero up-crossing series per channel: ``{"H_PP": [...], "A_ZP": [...], "T_ZZ": [...],
    "T_ZP": [...]}``, each a list of 1-D arrays, one per row of ``x``.

    ``A_ZP`` interleaves ``A⁺`` and ``A⁻`` of each wave (2 per wave); ``T_ZP`` is the
    period paired with each ``A_ZP`` value (its wave's T_ZZ), for joint distributions.
    Also ``mean``, ``std``, ``abs_max`` arrays (n_channel,) as in :func:`upcrossing_waves`.
    """
    w = upcrossing_waves(np.atleast_2d(x), dt)
    res = {"H_PP": [], "A_ZP": [], "T_ZZ": [], "T_ZP": [],
           "mean": w["mean"], "std": w["std"], "abs_max": w["abs_max"]}
    for c, n in enumerate(w["counts"]):
        res["H_PP"].append(w["H_PP"][c, :n].copy())
        res["A_ZP"].append(np.column_stack([w["A_pos"][c, :n], w["A_neg"][c, :n]]).ravel())
        res["T_ZZ"].append(w["T_ZZ"][c, :n].copy())
        res["T_ZP"].append(np.repeat(w["T_ZZ"][c, :n], 2))
    return res


def record_waves(record) -> dict[str, list[np.ndarray]]:
    """:func:`wave_series` of a (channel, time) DataArray (checked, SI units kept)."""
    check_record(record)
    return wave_series(np.asarray(record.values, dtype=float), record_dt(record))
