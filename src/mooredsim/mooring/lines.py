"""Massless, tension-only mooring lines: numba force functions and curve helpers.

Model (quasi-static, as in SHIP-MOORINGS / aNySIM / OrcaFlex "massless lines"; the
physics notes give dt = 0.2 s as far too coarse for a lumped-mass line):

* A line runs straight from its fairlead (body frame ``B``, rotated with the ship,
  ``r_f = r_G + R p_B`` with ``R = Rz(ψ) Ry(θ) Rx(φ)``, docs/conventions.md) to its
  bollard (berth frame ``E``).  Length ``L = |r_b − r_f|``.
* Strain ``ε = L / L0 − 1`` with ``L0`` the unstretched length.  Tension
  ``T = f(ε)`` from the line's strain→tension table, linear between points and
  linear beyond the last point (extrapolated with the last segment's slope);
  ``T = 0`` for ``ε ≤ 0`` (no compression).
* Pretension fixes ``L0`` at the **rest geometry** (CoG at ``cog_rest_E``, zero
  angles): ``L0 = L_rest / (1 + ε_pre)`` with ``ε_pre = f⁻¹(T_pre)``.  The tension in
  the static equilibrium then differs from the nominal pretension by the offset of the
  ship under the mean loads, as it does on a real berth after the lines are made fast.
* Breakage: a line whose tension reaches its MBL is removed for the rest of the run
  (permanent); the solver stamps the time.  MBLs come from the config's diameter
  table (OCIMF MEG4 design break force ≈ MBL).
* Generalised force: the line force ``F`` at the fairlead gives the force on the CoG
  and the moment ``M = (R p_B) × F`` in earth axes; the angular equations use the
  Euler angles as generalised coordinates, so the moment is projected with the
  Euler-rate matrix ``Q = Tᵀ M`` (principle of virtual work, ``ω = T η̇``; see
  docs/solver.md).  This makes the line forces exactly conservative in (x, η).

Units: m, N, dimensionless strain.
"""

from __future__ import annotations

import numba
import numpy as np


@numba.njit(cache=True, inline="always")
def table_eval(x, xs, ys):
    """Piecewise-linear ``y(x)`` through (xs, ys), linear beyond the last point.

    ``xs`` increasing; below ``xs[0]`` the first segment is extended (callers clip at
    zero for tension-/compression-only elements).
    """
    n = xs.shape[0]
    if x <= xs[1]:
        return ys[0] + (ys[1] - ys[0]) * (x - xs[0]) / (xs[1] - xs[0])
    for k in range(1, n - 1):
        if x <= xs[k + 1]:
            return ys[k] + (ys[k + 1] - ys[k]) * (x - xs[k]) / (xs[k + 1] - xs[k])
    return ys[n - 2] + (ys[n - 1] - ys[n - 2]) * (x - xs[n - 2]) / (xs[n - 1] - xs[n - 2])


@numba.njit(cache=True, inline="always")
def table_integral(x, xs, ys):
    """∫₀ˣ y dx of the same piecewise-linear curve (for energies), x ≥ xs[0] = 0."""
    n = xs.shape[0]
    acc = 0.0
    for k in range(n - 1):
        a = xs[k]
        if x <= a:
            break
        hi = x if (k == n - 2 or x < xs[k + 1]) else xs[k + 1]
        acc += 0.5 * (table_eval(a, xs, ys) + table_eval(hi, xs, ys)) * (hi - a)
    return acc


def check_curve(name: str, xs: np.ndarray, ys: np.ndarray, what: str, monotone: bool = True) -> None:
    """Raise ``ValueError`` naming the element when a curve is unusable."""
    xs = np.asarray(xs, float)
    ys = np.asarray(ys, float)
    if xs.ndim != 1 or xs.shape != ys.shape or xs.size < 2:
        raise ValueError(f"{what} {name!r}: curve needs ≥ 2 points of equal length, got {xs.shape} and {ys.shape}")
    if not (np.all(np.isfinite(xs)) and np.all(np.isfinite(ys))):
        raise ValueError(f"{what} {name!r}: curve contains NaN or inf")
    if abs(xs[0]) > 1e-12 or abs(ys[0]) > 1e-9 * max(1.0, abs(ys).max()):
        raise ValueError(f"{what} {name!r}: curve must start at (0, 0), got ({xs[0]}, {ys[0]})")
    if np.any(np.diff(xs) <= 0):
        raise ValueError(f"{what} {name!r}: curve abscissae must increase strictly")
    if np.any(ys < 0):
        raise ValueError(f"{what} {name!r}: curve has negative values")
    if monotone and np.any(np.diff(ys) < 0):
        raise ValueError(f"{what} {name!r}: curve must be non-decreasing (its inverse sets the unstretched length)")


def check_curves(names, xs, ys, what: str, monotone: bool = True) -> None:
    """:func:`check_curve` for every row of the tables ``xs``, ``ys`` (n, k) at once (a
    run validates 14 curves; one array pass instead of 14 calls); on any failure the rows
    are checked one by one so that the error names the element."""
    xs = np.asarray(xs, float)
    ys = np.asarray(ys, float)
    names = list(names)
    if xs.ndim == 2 and xs.shape == ys.shape and xs.shape[1] >= 2 and xs.shape[0] == len(names):
        with np.errstate(invalid="ignore"):
            ok = (np.isfinite(xs).all(axis=1) & np.isfinite(ys).all(axis=1) & (np.abs(xs[:, 0]) <= 1e-12)
                  & (np.abs(ys[:, 0]) <= 1e-9 * np.maximum(1.0, np.abs(ys).max(axis=1)))
                  & (np.diff(xs, axis=1) > 0).all(axis=1) & (ys >= 0).all(axis=1))
            if monotone:
                ok &= (np.diff(ys, axis=1) >= 0).all(axis=1)
        if ok.all():
            return
    for i, name in enumerate(names):
        check_curve(name, xs[i], ys[i], what, monotone)


def strain_at_tension(tension: float, strain: np.ndarray, tens: np.ndarray) -> float:
    """Inverse of the strain→tension table (monotone), linear beyond the last point."""
    strain = np.asarray(strain, float)
    tens = np.asarray(tens, float)
    if tension <= 0.0:
        return 0.0
    if tension <= tens[-1]:
        # first index where the curve reaches the tension (plateaus: smallest strain)
        k = int(np.searchsorted(tens, tension, side="left"))
        k = max(k, 1)
        t0, t1 = tens[k - 1], tens[k]
        return float(strain[k - 1] + (strain[k] - strain[k - 1]) * (tension - t0) / (t1 - t0))
    slope = (tens[-1] - tens[-2]) / (strain[-1] - strain[-2])
    return float(strain[-1] + (tension - tens[-1]) / slope)


def unstretched_lengths(system) -> np.ndarray:
    """``L0`` (m) of every line from its pretension at the rest geometry (see module doc)."""
    rest = np.asarray(system.cog_rest_E, float)
    L_rest = np.linalg.norm(system.line_bollard_E - (rest + system.line_fairlead_B), axis=1)
    L0 = np.empty(system.n_lines)
    check_curves(system.line_names, system.line_strain, system.line_tension, "line")
    for i, name in enumerate(system.line_names):
        if not system.line_pretension[i] >= 0:
            raise ValueError(f"line {name!r}: pretension must be ≥ 0 N, got {system.line_pretension[i]}")
        if system.line_pretension[i] >= system.line_mbl[i]:
            raise ValueError(f"line {name!r}: pretension {system.line_pretension[i]:.4g} N ≥ MBL {system.line_mbl[i]:.4g} N")
        eps = strain_at_tension(system.line_pretension[i], system.line_strain[i], system.line_tension[i])
        L0[i] = L_rest[i] / (1.0 + eps)
    return L0


@numba.njit(cache=True, inline="always")
def add_generalised(Tm, fx, fy, fz, mx, my, mz, f_out):
    """Add a force (fx, fy, fz) and an earth-axes moment about G (mx, my, mz) to the
    generalised force ``f_out`` (6,): ``(F, Tmᵀ M)`` (virtual work, ``ω = Tm η̇``)."""
    f_out[0] += fx
    f_out[1] += fy
    f_out[2] += fz
    f_out[3] += Tm[0, 0] * mx + Tm[1, 0] * my + Tm[2, 0] * mz
    f_out[4] += Tm[0, 1] * mx + Tm[1, 1] * my + Tm[2, 1] * mz
    f_out[5] += Tm[0, 2] * mx + Tm[1, 2] * my + Tm[2, 2] * mz


@numba.njit(cache=True, inline="always")
def add_generalised_scalar(R00, R10, R20, sp, cp, fx, fy, fz, mx, my, mz, f_out):
    """:func:`add_generalised` with ``Tm`` given by its non-trivial entries: first column
    ``(R00, R10, R20)`` (``Rz Ry x̂``, equal to R's first column), second ``(−sin ψ,
    cos ψ, 0)``, third ``ẑ`` (:func:`mooredsim.solver.kernel.rotation_scalars`).  The
    zero and unit entries are multiplied as in :func:`add_generalised` (no fast-math, so
    ``0.0 * m`` is kept and the sums are those of the array form to the last bit)."""
    f_out[0] += fx
    f_out[1] += fy
    f_out[2] += fz
    f_out[3] += R00 * mx + R10 * my + R20 * mz
    f_out[4] += (-sp) * mx + cp * my + 0.0 * mz
    f_out[5] += 0.0 * mx + 0.0 * my + 1.0 * mz


@numba.njit(cache=True)
def curve_slopes(xs, ys):
    """Segment slopes ``(ys[i, k+1] − ys[i, k]) / (xs[i, k+1] − xs[i, k])`` of a set of
    piecewise-linear curves (n, p) (last column 0, unused)."""
    n, p = xs.shape
    slope = np.zeros((n, p))
    for i in range(n):
        for k in range(p - 1):
            slope[i, k] = (ys[i, k + 1] - ys[i, k]) / (xs[i, k + 1] - xs[i, k])
    return slope


@numba.njit(cache=True, inline="always")
def curve_eval(x, i, xs, ys, slope):
    """Curve ``i`` of a set at ``x`` (as :func:`table_eval`, with slopes from
    :func:`curve_slopes`): the segment is the first k with ``x ≤ xs[i, k+1]``, the last
    one beyond the table; ``ys[i, k] + slope[i, k] (x − xs[i, k])``."""
    p2 = xs.shape[1] - 2
    k = 0
    while k < p2 and x > xs[i, k + 1]:
        k += 1
    return ys[i, k] + slope[i, k] * (x - xs[i, k])


@numba.njit(cache=True)
def line_tables(L0, strain, tension):
    """Per-line constants of :func:`lines_sum_pre`: ``(inv_L0, L0_sq, slope)`` with
    ``inv_L0 = 1/L0`` (1/m), ``L0_sq = L0²`` (m²) and ``slope[i, k]`` the tension slope
    of segment k of line i's table (N per unit strain; last column 0, unused)."""
    n = L0.shape[0]
    inv = np.empty(n)
    sq = np.empty(n)
    for i in range(n):
        inv[i] = 1.0 / L0[i]
        sq[i] = L0[i] * L0[i]
    return inv, sq, curve_slopes(strain, tension)


@numba.njit(cache=True, inline="always")
def lines_sum_pre(pos, R, fair_B, boll_E, inv_L0, L0_sq, strain, tension, slope, broken, tens_out):
    """Resultant of all intact lines: ``(fx, fy, fz, mx, my, mz)``, force (N) and moment
    about G in earth axes (N·m); writes the tensions to ``tens_out`` (N, 0 when slack or
    broken).  ``inv_L0``, ``L0_sq``, ``slope`` from :func:`line_tables`; the other
    arguments as :func:`lines_force`.  :func:`lines_sum_scalar` with ``pos`` and ``R``
    read from their arrays (same arithmetic, same result to the last bit).
    """
    return lines_sum_scalar(pos[0], pos[1], pos[2], R[0, 0], R[0, 1], R[0, 2], R[1, 0], R[1, 1], R[1, 2],
                            R[2, 0], R[2, 1], R[2, 2], fair_B, boll_E, inv_L0, L0_sq, strain, tension, slope,
                            broken, tens_out, np.empty(7 * fair_B.shape[0]))


@numba.njit(cache=True, inline="always")
def lines_sum_scalar(x0, y0, z0, R00, R01, R02, R10, R11, R12, R20, R21, R22,
                     fair_B, boll_E, inv_L0, L0_sq, strain, tension, slope, broken, tens_out, work):
    """:func:`lines_sum_pre` with the CoG position ``(x0, y0, z0)`` (m, earth frame E) and
    the rotation ``R = Rz Ry Rx`` (body→earth, entries ``Rij``) as scalars, so that the
    generated kernel keeps them in registers from :func:`mooredsim.solver.kernel.
    rotation_scalars` instead of a store to and a load from a work array per step.

    The tension is the table of the module docstring (:func:`curve_eval`).  A slack line
    is recognised on ``L² ≤ L0²`` before the square root.

    Two passes over the lines (``work``: scratch of at least 7 n floats): the first forms
    each taut line's lever arm ``r = R p_B`` and force ``F = (T/L) d`` with only the
    rotation and the position live (12 values), and stores them with a taut flag; the second sums
    ``Σ F`` and ``Σ r × F`` in six local scalars.  In one pass the rotation, position and
    six sums (18 values) exceed the 16 floating-point registers of x86-64, and the sums
    went through the stack at every line (``inspect_asm``).  The operations and their
    order are those of the single pass, so the result is the same to the last bit.
    """
    n = fair_B.shape[0]
    for i in range(n):
        if broken[i]:
            tens_out[i] = 0.0
            work[7 * i + 6] = 0.0
            continue
        px = fair_B[i, 0]
        py = fair_B[i, 1]
        pz = fair_B[i, 2]
        rx = R00 * px + R01 * py + R02 * pz
        ry = R10 * px + R11 * py + R12 * pz
        rz = R20 * px + R21 * py + R22 * pz
        dx = boll_E[i, 0] - (x0 + rx)
        dy = boll_E[i, 1] - (y0 + ry)
        dz = boll_E[i, 2] - (z0 + rz)
        L2 = dx * dx + dy * dy + dz * dz
        if L2 <= L0_sq[i]:
            tens_out[i] = 0.0
            work[7 * i + 6] = 0.0
            continue
        L = np.sqrt(L2)
        T = curve_eval(L * inv_L0[i] - 1.0, i, strain, tension, slope)
        if T < 0.0:
            T = 0.0
        tens_out[i] = T
        s = T / L
        o = 7 * i
        work[o] = rx
        work[o + 1] = ry
        work[o + 2] = rz
        work[o + 3] = s * dx
        work[o + 4] = s * dy
        work[o + 5] = s * dz
        work[o + 6] = 1.0
    sfx = 0.0
    sfy = 0.0
    sfz = 0.0
    smx = 0.0
    smy = 0.0
    smz = 0.0
    for i in range(n):
        o = 7 * i
        if work[o + 6] == 0.0:
            continue
        rx = work[o]
        ry = work[o + 1]
        rz = work[o + 2]
        fx = work[o + 3]
        fy = work[o + 4]
        fz = work[o + 5]
        sfx += fx
        sfy += fy
        sfz += fz
        smx += ry * fz - rz * fy
        smy += rz * fx - rx * fz
        smz += rx * fy - ry * fx
    return sfx, sfy, sfz, smx, smy, smz


@numba.njit(cache=True, inline="always")
def lines_sum(pos, R, fair_B, boll_E, L0, strain, tension, broken, tens_out):
    """:func:`lines_sum_pre` with its constants computed here (allocates; for the
    equilibrium solver and tests — the integrator computes them once per run)."""
    inv, sq, slope = line_tables(L0, strain, tension)
    return lines_sum_pre(pos, R, fair_B, boll_E, inv, sq, strain, tension, slope, broken, tens_out)


@numba.njit(cache=True, inline="always")
def lines_force(pos, R, Tm, fair_B, boll_E, L0, strain, tension, broken, tens_out, f_out):
    """Add the generalised force of all intact lines to ``f_out`` (6,); write tensions.

    Parameters (SI): ``pos`` (6,) CoG position in E and Euler angles; ``R`` body→earth
    rotation; ``Tm`` Euler-rate matrix (ω = Tm η̇); ``fair_B`` (n, 3); ``boll_E`` (n, 3);
    ``L0`` (n,) m; ``strain``/``tension`` (n, p) tables; ``broken`` (n,) bool.
    ``tens_out`` (n,) receives the tension in N (0 when slack or broken).
    """
    fx, fy, fz, mx, my, mz = lines_sum(pos, R, fair_B, boll_E, L0, strain, tension, broken, tens_out)
    add_generalised(Tm, fx, fy, fz, mx, my, mz, f_out)


@numba.njit(cache=True, inline="always")
def lines_energy(pos, R, fair_B, boll_E, L0, strain, tension, broken):
    """Elastic energy stored in the intact lines, J (``Σ L0 ∫₀^ε T dε``)."""
    e = 0.0
    for i in range(fair_B.shape[0]):
        if broken[i]:
            continue
        r = R @ fair_B[i]
        d = boll_E[i] - (pos[:3] + r)
        eps = np.sqrt(d @ d) / L0[i] - 1.0
        if eps > 0.0:
            e += L0[i] * table_integral(eps, strain[i], tension[i])
    return e
