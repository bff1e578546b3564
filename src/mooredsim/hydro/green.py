"""A deterministic finite-depth Green function for the infinite-frequency solve.

Capytaine's finite-depth Delhommeau Green function needs a Prony decomposition (a sum of
exponentials) of part of its wave term.  At ω = ∞ only the python implementation is
available (the fortran one refuses ω = ∞), and Capytaine 3.0's python search
(``capytaine.tools.prony_decomposition.find_best_exponential_decomposition``) is **random**:
each attempt stretches the fitted range ``[-0.1, 20]`` by ``1 + 0.01 U``, ``U`` drawn from
an unseeded ``numpy.random.default_rng()``, and it keeps the first number of terms whose
error passes 1e-4.  At ω = ∞ that is always the 3-term fit, whose mean-square error on a
fine grid (3e-5 – 8e-5) depends on the draw; on the coarse hull of the quick case the
heave A∞ of five identical runs spread over 3.01e7 – 3.24e7 kg (7 %), all of them 5–11 %
below the converged value.

:func:`infinite_frequency_prony` replaces that search by a deterministic one: the same
function and range, fitted for every even number of terms 4 … 30 (Capytaine's range), each
scored on one fixed fine grid; the fit of least error is kept (measured on the coarse hull:
15 terms, error 2.8e-11; heave A∞ 3.392e7 kg, within 0.3 % of the 8- to 12-term fits).
:class:`DeterministicDelhommeau` uses it at ω = ∞ (k h ≥ 1e5, Capytaine's own switch to the
asymptotic function) and the fortran decomposition (deterministic) at finite frequencies.
Method and measurements: docs/hydro.md, "Determinism".
"""

from __future__ import annotations

import functools
import warnings

import numpy as np

#: the fitted range of x and the numbers of exponentials tried (Capytaine's)
X_RANGE = (-0.1, 20.0)
N_EXP = tuple(range(4, 31, 2))
#: the grid on which each candidate fit is scored
_SCORE_POINTS = 4001


def infinite_frequency_function(x):
    """The part of the finite-depth Green function decomposed at ω = ∞: ``2 − 2/(1 + e^{-2x})``
    (Capytaine's asymptotic form, ``delhommeau.py``)."""
    x = np.asarray(x, dtype=float)
    return -2.0 / (1.0 + np.exp(-2.0 * x)) + 2.0


@functools.cache
def infinite_frequency_prony() -> tuple[np.ndarray, np.ndarray, float]:
    """``(lamda, a, mse)``: the exponential fit ``Σ a_i e^{lamda_i x}`` of
    :func:`infinite_frequency_function` on :data:`X_RANGE` of least mean-square error on a
    fixed 4,001-point grid, over the numbers of terms :data:`N_EXP`.  No random numbers:
    the same arrays in every process (given the same libraries and one BLAS thread)."""
    from capytaine.tools.prony_decomposition import exponential_decomposition

    lo, hi = X_RANGE
    xs = np.linspace(lo, hi, _SCORE_POINTS)
    fs = infinite_frequency_function(xs)
    best = None
    for n in N_EXP:
        x = np.linspace(lo, hi, 4 * n + 1)
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")  # curve_fit's covariance warnings: the error is scored below
                a, lam = exponential_decomposition(x, infinite_frequency_function(x), n)
        except (np.linalg.LinAlgError, RuntimeError, ValueError):
            continue  # this number of terms did not fit; try the next one
        if len(lam) == 0 or not (np.all(np.isfinite(a)) and np.all(np.isfinite(lam))):
            continue
        mse = float(np.mean(((np.exp(np.outer(xs, lam)) * a).sum(axis=1) - fs) ** 2))  # no BLAS call
        if best is None or mse < best[2]:
            best = (np.asarray(lam, float), np.asarray(a, float), mse)
    if best is None:
        raise RuntimeError(f"no Prony decomposition of the infinite-frequency Green function on {X_RANGE} "
                           f"with {N_EXP[0]}-{N_EXP[-1]} terms")
    return best


def _green_class():
    import capytaine as cpt

    class DeterministicDelhommeau(cpt.Delhommeau):
        """``capytaine.Delhommeau`` whose finite-depth Prony decomposition is deterministic:
        :func:`infinite_frequency_prony` at k h ≥ 1e5 (ω = ∞), the fortran one below."""

        def find_best_exponential_decomposition(self, dimensionless_wavenumber, *, method=None):
            if dimensionless_wavenumber >= 1e5:
                lam, a, _ = infinite_frequency_prony()
                return np.stack([lam, a])
            return super().find_best_exponential_decomposition(dimensionless_wavenumber, method="fortran")

    return DeterministicDelhommeau


@functools.cache
def deterministic_delhommeau_class():
    """The class :class:`DeterministicDelhommeau` (built on first use: Capytaine is imported lazily)."""
    return _green_class()


def DeterministicDelhommeau(**kwargs):
    """A :class:`DeterministicDelhommeau` Green function (keyword arguments of ``capytaine.Delhommeau``)."""
    return deterministic_delhommeau_class()(**kwargs)
