"""Matrix exponential of the small matrices of the radiation model.

:func:`expm` is the scaling and squaring method with Padé approximants of Higham (2005),
*The scaling and squaring method for the matrix exponential revisited*, SIAM J. Matrix
Anal. Appl. 26(4), 1179–1193, Algorithm 2.3: the lowest Padé degree m ∈ {3, 5, 7, 9}
whose bound θ_m covers ‖A‖₁ (backward error below the unit roundoff 2⁻⁵³), else degree
13 after scaling A by 2⁻ˢ so that ‖A/2ˢ‖₁ ≤ θ₁₃, then s squarings.  It is the
algorithm ``scipy.linalg.expm`` descends from (Al-Mohy & Higham 2009 add norm
estimates that save squarings for non-normal matrices; the results agree to rounding,
tested).

Why here: the solver's exact first-order-hold maps (:func:`mooredsim.solver.radiation.
foh_discretisation`) need the exponential of a few matrices of order ≤ 8 once per job,
and importing ``scipy.linalg`` for them cost a catalog job ≈ 0.3 s CPU (scipy's import
rewrites the docstrings of its array-API functions), about as much as the exponentials'
whole use.
"""

from __future__ import annotations

import numpy as np

#: θ_m of Higham (2005), Table 2.3: ‖A‖₁ ≤ θ_m keeps the backward error of the
#: [m/m] Padé approximant below 2⁻⁵³
THETA = {3: 1.495585217958292e-2, 5: 2.539398330063230e-1, 7: 9.504178996162932e-1,
         9: 2.097847961257068e0, 13: 5.371920351148152e0}

#: Padé coefficients b_0 … b_m (Higham 2005, Algorithm 2.3)
PADE = {
    3: (120.0, 60.0, 12.0, 1.0),
    5: (30240.0, 15120.0, 3360.0, 420.0, 30.0, 1.0),
    7: (17297280.0, 8648640.0, 1995840.0, 277200.0, 25200.0, 1512.0, 56.0, 1.0),
    9: (17643225600.0, 8821612800.0, 2075673600.0, 302702400.0, 30270240.0, 2162160.0,
        110880.0, 3960.0, 90.0, 1.0),
    13: (64764752532480000.0, 32382376266240000.0, 7771770303897600.0, 1187353796428800.0,
         129060195264000.0, 10559470521600.0, 670442572800.0, 33522128640.0, 1323241920.0,
         40840800.0, 960960.0, 16380.0, 182.0, 1.0),
}


def _expm_one(A: np.ndarray) -> np.ndarray:
    n = A.shape[0]
    eye = np.eye(n)
    norm = float(np.max(np.sum(np.abs(A), axis=0))) if n else 0.0
    for m in (3, 5, 7, 9):
        if norm <= THETA[m]:
            b = PADE[m]
            powers = [eye, A @ A]
            while len(powers) <= m // 2:
                powers.append(powers[-1] @ powers[1])
            # U = A Σ b_{2j+1} A^{2j}, V = Σ b_{2j} A^{2j}
            U = A @ sum(b[2 * j + 1] * powers[j] for j in range(m // 2 + 1))
            V = sum(b[2 * j] * powers[j] for j in range(m // 2 + 1))
            return np.linalg.solve(V - U, V + U)
    s = max(0, int(np.ceil(np.log2(norm / THETA[13])))) if norm > THETA[13] else 0
    A = A / 2.0 ** s
    b = PADE[13]
    A2 = A @ A
    A4 = A2 @ A2
    A6 = A2 @ A4
    U = A @ (A6 @ (b[13] * A6 + b[11] * A4 + b[9] * A2) + b[7] * A6 + b[5] * A4 + b[3] * A2 + b[1] * eye)
    V = A6 @ (b[12] * A6 + b[10] * A4 + b[8] * A2) + b[6] * A6 + b[4] * A4 + b[2] * A2 + b[0] * eye
    E = np.linalg.solve(V - U, V + U)
    for _ in range(s):
        E = E @ E
    return E


def expm(A) -> np.ndarray:
    """``e^A`` of a real square matrix ``A`` (..., n, n), for each matrix of a stack.

    Raises ``ValueError`` for a non-square or non-finite input (a NaN would otherwise
    come back as a matrix of NaN without a word).
    """
    A = np.asarray(A, dtype=np.float64)
    if A.ndim < 2 or A.shape[-1] != A.shape[-2]:
        raise ValueError(f"expm needs square matrices (..., n, n); got shape {A.shape}")
    if not np.all(np.isfinite(A)):
        raise ValueError("expm: the matrix has non-finite entries")
    flat = A.reshape(-1, A.shape[-1], A.shape[-1])
    out = np.empty_like(flat)
    for k in range(flat.shape[0]):
        out[k] = _expm_one(flat[k])
    return out.reshape(A.shape)
