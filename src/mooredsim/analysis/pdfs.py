"""Binned PDFs of the 27 zero up-crossing series and the Bhattacharyya coefficient.

Paper Section 2.3.2.1: PDFs of H_PP, A_ZP and T_ZZ "calculated as binned histograms"
with bin widths 0.05 m (or °) and 0.025 m/s² for H_PP and A_ZP of motions and
accelerations, and 2.5 s / 1.5 s for T_ZZ of motions / accelerations; skill by the
Bhattacharyya coefficient (Bhattacharyya, 1943; Masanganise et al., 2014)

    BHA = Σ_i √(p_n(i) p_m(i))

on probability masses over shared bins (p_n: numerical, p_m: measured).

Fixed bins (so that every run's histogram is comparable and storable as a fixed-size
array): every series has ``n_bins`` regular bins from 0 (all three parameters are
≥ 0) plus one overflow bin ``[n_bins · width, ∞)``; the default ``n_bins = 100``
(config ``analysis.pdf_n_bins``) gives upper ranges of 5 m (translations), 5°
(rotations), 2.5 m/s² (accelerations), 250 s (motion T_ZZ) and 150 s (acceleration
T_ZZ).  The motion bin width given in degrees for rotations is converted to radians once
here (0.05° = 8.7266e-4 rad).  A value exactly on an edge goes to the upper bin.

Mean numerical PDF: the mean over seeds of the seeds' PDFs (each a probability mass),
over the seeds that have at least one value in that series (paper: "the mean numerical
PDFs are calculated from the corresponding specific PDFs obtained for each random
seed-based simulation").

Joint BHA: the 27 PDFs concatenated, each weighted 1/27, so that the concatenation is a
probability mass; Σ√((p/27)(q/27)) = (1/27) Σ_s BHA_s, i.e. the **mean of the 27
per-series coefficients**.  A series with no measured wave (an empty measured PDF)
has BHA undefined (NaN) and is left out of the mean; a model series with no wave and a
measured one with waves has BHA 0.
"""

from __future__ import annotations

import numba
import numpy as np
import xarray as xr

from mooredsim.analysis.crossings import PARAMETERS
from mooredsim.conventions import CHANNEL_NAMES, CHANNEL_UNITS

DEG = np.pi / 180.0
DEFAULT_N_BINS = 100

#: channel kind: translation / rotation / acceleration
CHANNEL_KIND = dict(zip(CHANNEL_NAMES, ("translation",) * 3 + ("rotation",) * 3 + ("acceleration",) * 3))

SERIES = tuple(f"{p}:{c}" for p in PARAMETERS for c in CHANNEL_NAMES)


def series_widths(analysis_cfg: dict) -> np.ndarray:
    """Bin width (SI: m, rad, m s-2 or s) of each of the 27 series, in :data:`SERIES` order."""
    try:
        w_motion = float(analysis_cfg["bin_width_motion"])
        w_acc = float(analysis_cfg["bin_width_acc_ms2"])
        w_t_motion = float(analysis_cfg["bin_width_tzz_motion_s"])
        w_t_acc = float(analysis_cfg["bin_width_tzz_acc_s"])
    except KeyError as err:
        raise KeyError(f"analysis config lacks key {err.args[0]!r} (needed for the PDF bins)") from None
    widths = []
    for p in PARAMETERS:
        for c in CHANNEL_NAMES:
            kind = CHANNEL_KIND[c]
            if p == "T_ZZ":
                widths.append(w_t_acc if kind == "acceleration" else w_t_motion)
            elif kind == "translation":
                widths.append(w_motion)
            elif kind == "rotation":
                widths.append(w_motion * DEG)  # the paper's 0.05 "m (or °)"
            else:
                widths.append(w_acc)
    widths = np.asarray(widths)
    if not np.all(widths > 0):
        raise ValueError(f"analysis bin widths must be positive; got {dict(zip(SERIES, widths))}")
    return widths


def n_bins(analysis_cfg: dict) -> int:
    """Number of regular bins per series (overflow bin excluded)."""
    n = int(analysis_cfg.get("pdf_n_bins", DEFAULT_N_BINS))
    if n < 1:
        raise ValueError(f"analysis.pdf_n_bins must be ≥ 1; got {n}")
    return n


def series_units() -> list[str]:
    """Unit of each series value (the channel unit, or s for T_ZZ)."""
    return ["s" if p == "T_ZZ" else u for p in PARAMETERS for u in CHANNEL_UNITS]


def histogram_masses(values: list[np.ndarray], widths: np.ndarray, nb: int):
    """Probability masses (n_series, nb + 1) and counts (n_series,) on the fixed bins.

    ``values[s]`` are the (non-negative) values of series ``s``; bin ``k < nb`` is
    ``[k w, (k + 1) w)``, bin ``nb`` is the overflow ``[nb w, ∞)``.  An empty series
    gives a row of zeros and count 0.

    The bin counts come from one pass per series (:func:`_bin_counts`, numba), equal to
    ``numpy.bincount(numpy.minimum(numpy.floor(v / w).astype(int64), nb))`` (tested),
    and are divided by the series size as before.
    """
    out = np.zeros((len(values), nb + 1))
    counts = np.zeros(len(values), dtype=np.int64)
    row = np.empty(nb + 1, dtype=np.int64)
    for s, v in enumerate(values):
        if v.size == 0:
            continue
        v = np.ascontiguousarray(v, dtype=np.float64)
        if _bin_counts(v, float(widths[s]), int(nb), row) > 0:
            raise ValueError(f"series {SERIES[s]} has a negative value {v.min()!r}; "
                             "H_PP, A_ZP and T_ZZ are non-negative")
        out[s] = row / v.size
        counts[s] = v.size
    return out, counts


@numba.njit(cache=True)
def _bin_counts(v, w, nb, row):
    """``row[k]`` = number of values of ``v`` in bin ``k`` = ``floor(v / w)`` capped at
    ``nb`` (the overflow bin); returns the number of values below 0 or NaN (which the
    numpy expression also rejects).  Writes ``row`` only; deterministic."""
    for j in range(nb + 1):
        row[j] = 0
    bad = 0
    for i in range(v.shape[0]):
        b = np.floor(v[i] / w)
        if not (b >= 0.0):
            bad += 1
        elif b >= nb:
            row[nb] += 1
        else:
            row[int(b)] += 1
    return bad


def series_pdfs(waves: dict[str, list[np.ndarray]], analysis_cfg: dict) -> xr.Dataset:
    """The 27 binned PDFs of one record's waves (from :func:`crossings.record_waves`).

    Returns a Dataset with ``pdf`` (series, bin) — probability mass per bin, summing to 1
    for a non-empty series — ``n_values`` (series), and coordinates ``parameter``,
    ``channel``, ``bin_width`` (series, SI), ``bin_lower`` (series, bin) and
    ``value_units`` (series).
    """
    widths = series_widths(analysis_cfg)
    nb = n_bins(analysis_cfg)
    values = [waves[p][c] for p in PARAMETERS for c in range(len(CHANNEL_NAMES))]
    masses, counts = histogram_masses(values, widths, nb)
    return pdf_dataset(masses, counts, widths, nb)


def pdf_parts(masses, counts, widths, nb) -> tuple[dict, dict]:
    """Data variables and coordinates of the PDFs (series, bin), for one Dataset constructor."""
    lower = widths[:, None] * np.arange(nb + 1)[None, :]
    coords = {
        "series": list(SERIES),
        "bin": np.arange(nb + 1),
        "parameter": ("series", [s.split(":")[0] for s in SERIES]),
        "series_channel": ("series", [s.split(":")[1] for s in SERIES]),
        "bin_width": ("series", widths, {"units": "SI unit of the series (value_units)"}),
        "value_units": ("series", series_units()),
        "bin_lower": (("series", "bin"), lower, {"long_name": "lower bin edge; the last bin is an overflow to +inf"}),
    }
    data = {"pdf": (("series", "bin"), masses, {"units": "1", "long_name": "probability mass per bin"}),
            "n_values": (("series",), counts, {"units": "1"})}
    return data, coords


def pdf_dataset(masses, counts, widths, nb) -> xr.Dataset:
    """Wrap masses (series, bin) and counts (series) with the series/bin coordinates."""
    data, coords = pdf_parts(masses, counts, widths, nb)
    return xr.Dataset(data, coords=coords)


def mean_pdf(pdf: np.ndarray, counts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Mean PDF over seeds (axis 0) of ``pdf`` (seed, series, bin), over seeds with values.

    Returns the mean masses (series, bin) and the total count per series.  A series no
    seed has any value in stays all zeros.
    """
    has = (counts > 0).astype(float)  # (seed, series)
    n_has = has.sum(axis=0)
    summed = np.einsum("ks,ksb->sb", has, pdf)
    mean = np.divide(summed, n_has[:, None], out=np.zeros_like(summed), where=n_has[:, None] > 0)
    return mean, counts.sum(axis=0)


def bhattacharyya(p: np.ndarray, q: np.ndarray, q_counts: np.ndarray | None = None) -> np.ndarray:
    """BHA = Σ_bins √(p q) over the last axis; NaN where the measured mass ``q`` is empty.

    ``p`` is the numerical (model) and ``q`` the measured probability mass; the
    coefficient is symmetric in its arguments.  ``q_counts`` (optional) marks empty
    measured series; without it a series whose ``q`` sums to 0 is empty.
    """
    p = np.asarray(p, dtype=float)
    q = np.asarray(q, dtype=float)
    if p.shape != q.shape:
        raise ValueError(f"PDF shapes differ: model {p.shape} vs measured {q.shape} (fixed bins expected)")
    bc = np.sqrt(p * q).sum(axis=-1)
    empty = (q.sum(axis=-1) == 0) if q_counts is None else (np.asarray(q_counts) == 0)
    return np.where(empty, np.nan, bc)


def joint_bhattacharyya(bha_series: np.ndarray) -> float:
    """Joint BHA of the 27 series: mean of the defined per-series coefficients (see module doc)."""
    b = np.asarray(bha_series, dtype=float)
    if not np.any(np.isfinite(b)):
        return float("nan")
    return float(np.nanmean(b))
