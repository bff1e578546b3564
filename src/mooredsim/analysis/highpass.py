"""Butterworth high-pass design (second-order sections) without importing ``scipy.signal``.

The instrument chain of the measurements (``campaign.sensor``: a first- or
second-order Butterworth high-pass on the heave channel, :mod:`mooredsim.campaign.sensor`)
is designed with ``scipy.signal.butter(order, fc, "highpass", fs=fs, output="sos")``
and started with ``scipy.signal.sosfilt_zi``.  Importing ``scipy.signal`` costs about
0.8 s of CPU per process (it imports ``scipy.stats`` and parses docstrings at import;
measured in a catalog job, ``docs/catalog.md``), which every one of the 162 catalog
jobs of the full default paid for two 6-number arrays.

This module performs **the same floating-point operations in the same order** as
scipy's own code path for that call — ``iirfilter`` → ``buttap`` → ``lp2hp_zpk`` →
``bilinear_zpk`` → ``zpk2sos`` (pairing ``"nearest"``, with ``_cplxreal``,
``_nearest_real_complex_idx``, ``_single_zpksos``, ``zpk2tf`` and the polynomial
expansion of ``scipy.signal._polyutils.poly``) and ``sosfilt_zi`` → ``lfilter_zi``
(``I − companion(a)ᵀ`` solved with ``numpy.linalg.solve``) — transcribed from
SciPy 1.17 (BSD-3-Clause; scipy/signal/_filter_design.py, _signaltools.py,
_polyutils.py) for the orders the sensor model accepts (1 and 2), using numpy only.
The results are bit-identical to scipy's (tested with tolerance 0 over a grid of
orders, corner periods and sample rates, ``tests/test_analysis_speed.py``).

Reference for the filter itself: S. Butterworth, "On the theory of filter
amplifiers", Experimental Wireless 7 (1930) 536–541; the bilinear transform with
pre-warping: A. V. Oppenheim & R. W. Schafer, *Discrete-Time Signal Processing*,
3rd ed., Section 7.2.
"""

from __future__ import annotations

import numpy as np

#: orders of the sensor model's high-pass (``campaign.sensor.highpass.order``)
ORDERS = (1, 2)


def _poly(zeros: np.ndarray) -> np.ndarray:
    """Coefficients of ∏(x − zᵢ) (``scipy.signal._polyutils.poly`` with numpy)."""
    zeros = np.atleast_1d(np.asarray(zeros))
    if zeros.shape[0] == 0:
        return np.asarray(1.0, dtype=np.real(zeros).dtype)
    a = np.ones((1,), dtype=zeros.dtype)
    one = np.ones_like(zeros[0])
    for zero in zeros:
        a = np.convolve(a, np.stack((one, -zero)), mode="full")
    if np.iscomplexobj(a):
        roots = np.asarray(zeros, dtype=np.complex128)
        if np.all(np.sort(np.imag(roots)) == np.sort(np.imag(np.conj(roots)))):
            a = np.array(np.real(a), copy=True)
    return a


def _zpk2tf(z, p, k):
    """(b, a) of zeros, poles and gain, 1-D (``scipy.signal.zpk2tf``)."""
    z, p = np.asarray(z), np.asarray(p)
    k = np.asarray(k, dtype=np.result_type(np.real(z), np.real(p), k))
    if np.issubdtype(k.dtype, np.integer):
        k = k.astype(np.float64)
    z = np.atleast_1d(z)
    k = np.atleast_1d(k)
    b = np.multiply(k, _poly(z))
    a = np.atleast_1d(np.asarray(_poly(p)))
    return b, a


def _single_zpksos(z, p, k) -> np.ndarray:
    sos = np.zeros(6)
    b, a = _zpk2tf(z, p, k)
    sos[3 - len(b):3] = b
    sos[6 - len(a):6] = a
    return sos


def _cplxreal(z, tol=None):
    """Complex-conjugate pairs (positive imaginary part) and real values, sorted
    (``scipy.signal._filter_design._cplxreal``)."""
    z = np.atleast_1d(z)
    if z.size == 0:
        return z, z
    if tol is None:
        tol = 100 * np.finfo((1.0 * z).dtype).eps
    z = z[np.lexsort((abs(z.imag), z.real))]
    real_indices = abs(z.imag) <= tol * abs(z)
    zr = z[real_indices].real
    if len(zr) == len(z):
        return np.array([]), zr
    z = z[~real_indices]
    zp = z[z.imag > 0]
    zn = z[z.imag < 0]
    if len(zp) != len(zn):
        raise ValueError("high-pass design: a complex value without its conjugate")
    same_real = np.diff(zp.real) <= tol * abs(zp[:-1])
    diffs = np.diff(np.concatenate(([0], same_real, [0])))
    run_starts = np.nonzero(diffs > 0)[0]
    run_stops = np.nonzero(diffs < 0)[0]
    for i in range(len(run_starts)):
        start, stop = run_starts[i], run_stops[i] + 1
        for chunk in (zp[start:stop], zn[start:stop]):
            chunk[...] = chunk[np.lexsort([abs(chunk.imag)])]
    if any(abs(zp - zn.conj()) > tol * abs(zn)):
        raise ValueError("high-pass design: a complex value without its conjugate")
    return (zp + zn.conj()) / 2, zr


def _nearest_real_complex_idx(fro, to, which):
    order = np.argsort(np.abs(fro - to))
    if which == "any":
        return order[0]
    mask = np.isreal(fro[order])
    if which == "complex":
        mask = ~mask
    return order[np.nonzero(mask)[0][0]]


def _zpk2sos_nearest(z, p, k) -> np.ndarray:
    """Second-order sections of a digital (z, p, k), pairing ``"nearest"``
    (``scipy.signal.zpk2sos``)."""
    z, p = np.asarray(z), np.asarray(p)
    k = np.asarray(k)
    if len(z) == len(p) == 0:
        return np.asarray([[k, 0.0, 0.0, 1.0, 0.0, 0.0]])
    p = np.concatenate((p, np.zeros(max(len(z) - len(p), 0))))
    z = np.concatenate((z, np.zeros(max(len(p) - len(z), 0))))
    n_sections = (max(len(p), len(z)) + 1) // 2
    if len(p) % 2 == 1:
        p = np.concatenate((p, [0.0]))
        z = np.concatenate((z, [0.0]))
    z = np.concatenate(_cplxreal(z))
    p = np.concatenate(_cplxreal(p))
    if not np.isreal(k):
        raise ValueError("high-pass design: the gain is not real")
    k = k.real

    def idx_worst(q):
        return np.argmin(np.abs(1 - np.abs(q)))

    sos = np.zeros((n_sections, 6))
    for si in range(n_sections - 1, -1, -1):
        p1_idx = idx_worst(p)
        p1 = p[p1_idx]
        p = np.delete(p, p1_idx)
        if np.isreal(p1) and np.isreal(p).sum() == 0:
            z1_idx = _nearest_real_complex_idx(z, p1, "real")
            z1 = z[z1_idx]
            z = np.delete(z, z1_idx)
            sos[si] = _single_zpksos([z1, 0], [p1, 0], 1)
        elif (len(p) + 1 == len(z) and not np.isreal(p1) and np.isreal(p).sum() == 1
              and np.isreal(z).sum() == 1):
            z1_idx = _nearest_real_complex_idx(z, p1, "complex")
            z1 = z[z1_idx]
            z = np.delete(z, z1_idx)
            sos[si] = _single_zpksos([z1, z1.conj()], [p1, p1.conj()], 1)
        else:
            if np.isreal(p1):
                prealidx = np.flatnonzero(np.isreal(p))
                p2_idx = prealidx[idx_worst(p[prealidx])]
                p2 = p[p2_idx]
                p = np.delete(p, p2_idx)
            else:
                p2 = p1.conj()
            if len(z) > 0:
                z1_idx = _nearest_real_complex_idx(z, p1, "any")
                z1 = z[z1_idx]
                z = np.delete(z, z1_idx)
                if not np.isreal(z1):
                    sos[si] = _single_zpksos([z1, z1.conj()], [p1, p2], 1)
                elif len(z) > 0:
                    z2_idx = _nearest_real_complex_idx(z, p1, "real")
                    z2 = z[z2_idx]
                    z = np.delete(z, z2_idx)
                    sos[si] = _single_zpksos([z1, z2], [p1, p2], 1)
                else:
                    sos[si] = _single_zpksos([z1], [p1, p2], 1)
            else:
                sos[si] = _single_zpksos([], [p1, p2], 1)
    if len(p) or len(z):
        raise RuntimeError("high-pass design: poles or zeros left unpaired")
    sos[0][:3] *= k
    return sos


def butter_highpass_sos(order: int, corner_hz: float, fs_hz: float) -> np.ndarray:
    """Sections (n_sections, 6) ``(b0, b1, b2, 1, a1, a2)`` of a digital Butterworth
    high-pass of ``order`` (1 or 2), corner ``corner_hz`` (Hz, −3 dB), at ``fs_hz`` (Hz).

    Bit-identical to ``scipy.signal.butter(order, corner_hz, btype="highpass",
    fs=fs_hz, output="sos")`` (see the module docstring).
    """
    if int(order) != order or int(order) not in ORDERS:
        raise ValueError(f"high-pass order must be one of {ORDERS}, got {order}")
    n = int(order)
    fs_hz = float(fs_hz)
    if not (np.isfinite(fs_hz) and fs_hz > 0):
        raise ValueError(f"high-pass sample rate must be a positive number of Hz, got {fs_hz}")
    wn = np.asarray(corner_hz, dtype=np.float64)
    wn = wn / (fs_hz / 2)
    if not (0 < wn < 1):
        raise ValueError(f"high-pass corner must be 0 < corner < fs/2 (fs={fs_hz} -> fs/2={fs_hz / 2}), "
                         f"got {corner_hz} Hz")
    # analog prototype (buttap)
    z = np.asarray([], dtype=np.float64)
    m = np.arange(-n + 1, n, 2, dtype=np.float64)
    p = -np.exp(1j * np.pi * m / (2 * n))
    k = 1.0
    # pre-warping, scipy's digital design on fs = 2
    fs = 2.0
    warped = 2 * fs * np.tan(np.pi * wn / fs)
    # lp2hp_zpk
    wo = float(warped)
    degree = p.shape[0] - z.shape[0]
    z_hp = wo / z
    p_hp = wo / p
    z_hp = np.concatenate((z_hp, np.zeros(degree)))
    k_hp = k * np.real(np.prod(-z) / np.prod(-p))
    # bilinear_zpk
    degree = p_hp.shape[0] - z_hp.shape[0]
    fs2 = 2.0 * fs
    z_z = (fs2 + z_hp) / (fs2 - z_hp)
    p_z = (fs2 + p_hp) / (fs2 - p_hp)
    z_z = np.concatenate((z_z, -np.ones(degree)))
    k_z = k_hp * np.real(np.prod(fs2 - z_hp) / np.prod(fs2 - p_hp))
    return _zpk2sos_nearest(z_z, p_z, k_z)


def _companion(a: np.ndarray) -> np.ndarray:
    """Companion matrix of the polynomial ``a`` (``scipy.linalg.companion``, 1-D)."""
    n = a.shape[-1]
    first_row = -a[1:] / (1.0 * a[0])
    c = np.zeros((n - 1, n - 1), dtype=first_row.dtype)
    c[0] = first_row
    c[list(range(1, n - 1)), list(range(0, n - 2))] = 1
    return c


def _lfilter_zi(b: np.ndarray, a: np.ndarray) -> np.ndarray:
    """Steady-state initial state of ``lfilter`` for a unit step (``scipy.signal.lfilter_zi``)."""
    b = np.atleast_1d(np.asarray(b))
    a = np.atleast_1d(np.asarray(a))
    while a.shape[0] > 1 and a[0] == 0.0:
        a = a[1:]
    if a.shape[0] < 1:
        raise ValueError("high-pass section: no nonzero denominator coefficient")
    if a[0] != 1.0:
        b = b / a[0]
        a = a / a[0]
    n = max(a.shape[0], b.shape[0])
    if a.shape[0] < n:
        a = np.concatenate((a, np.zeros(n - a.shape[0], dtype=a.dtype)))
    elif b.shape[0] < n:
        b = np.concatenate((b, np.zeros(n - b.shape[0], dtype=b.dtype)))
    dt = np.result_type(a, b)
    i_minus_a = np.asarray(np.eye(n - 1) - _companion(a).T, dtype=dt)
    rhs = b[1:] - a[1:] * b[0]
    return np.linalg.solve(i_minus_a, rhs)


def sosfilt_zi(sos: np.ndarray) -> np.ndarray:
    """Initial states (n_sections, 2) of ``sosfilt`` for a unit-step steady state
    (``scipy.signal.sosfilt_zi``; scale it by the first sample, as the sensor chain does)."""
    sos = np.asarray(sos)
    if sos.ndim != 2 or sos.shape[1] != 6:
        raise ValueError(f"sos must have shape (n_sections, 6), got {sos.shape}")
    if sos.dtype.kind in "bui":
        sos = sos.astype(np.float64)
    n_sections = sos.shape[0]
    zi = np.empty((n_sections, 2), dtype=sos.dtype)
    scale = 1.0
    for section in range(n_sections):
        b = sos[section, :3]
        a = sos[section, 3:]
        zi[section] = scale * _lfilter_zi(b, a)
        scale *= b.sum() / a.sum()
    return zi
