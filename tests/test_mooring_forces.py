"""Line and fender force functions: tension-/compression-only, curves, hysteresis,
friction, pretension and the conservative generalised forces."""

from __future__ import annotations

import dataclasses
import math

import numba
import numpy as np
import pytest

from mooredsim.mooring.fenders import check_fenders, fenders_force, tanh_inline
from mooredsim.mooring.lines import (check_curve, lines_energy, lines_force, strain_at_tension, table_eval,
                                     table_integral, unstretched_lengths)
from mooredsim.solver.kernel import rotation_matrices
from mooredsim.solver.run import system_arrays
from test_solver_support import SPC_DEFL, SPC_REAC, ship_system


def _RT(q):
    R, Tm = np.zeros((3, 3)), np.zeros((3, 3))
    rotation_matrices(q[3], q[4], q[5], R, Tm)
    return R, Tm


def _lines(sa, q):
    R, Tm = _RT(q)
    f, T = np.zeros(6), np.zeros(sa["n_lines"])
    lines_force(q, R, Tm, sa["fair_B"], sa["boll_E"], sa["L0"], sa["l_strain"], sa["l_tension"], sa["broken"], T, f)
    return f, T


def _fenders(sa, q, v):
    R, Tm = _RT(q)
    f, Rn = np.zeros(6), np.zeros(sa["n_fenders"])
    fenders_force(q, v, R, Tm, sa["f_pos"], sa["half_beam"], sa["f_defl"], sa["f_reac"], sa["f_h"], sa["f_mu"],
                  sa["v_reg"], Rn, f)
    return f, Rn


def test_rotation_matrix_matches_scipy_zyx():
    """R = Rz(ψ)Ry(θ)Rx(φ) equals scipy's intrinsic 'ZYX' rotation to 1e-15."""
    from scipy.spatial.transform import Rotation

    q = np.array([0, 0, 0, 0.3, -0.2, 1.1])
    R, _ = _RT(q)
    assert np.allclose(R, Rotation.from_euler("ZYX", [1.1, -0.2, 0.3]).as_matrix(), atol=1e-15)


def test_table_interpolates_and_extrapolates_linearly():
    """Between points = np.interp; beyond the last point the last slope continues;
    the integral equals a fine trapezoid of the curve (1e-9 relative)."""
    xs, ys = np.array([0.0, 0.1, 0.3]), np.array([0.0, 1.0, 5.0])
    for x in (0.05, 0.1, 0.2, 0.29):
        assert table_eval(x, xs, ys) == pytest.approx(np.interp(x, xs, ys), rel=1e-14)
    assert table_eval(0.5, xs, ys) == pytest.approx(5.0 + 20.0 * 0.2, rel=1e-14)
    g = np.linspace(0, 0.45, 90001)
    assert table_integral(0.45, xs, ys) == pytest.approx(np.trapezoid([table_eval(v, xs, ys) for v in g], g), rel=1e-9)


def test_pretension_sets_unstretched_length_at_rest_geometry():
    """At the rest position every line carries exactly its pretension (1e-9 relative)."""
    s = ship_system(pretension=7.5e4)
    sa = system_arrays(s)
    _, T = _lines(sa, sa["x_ref"])
    assert np.allclose(T, 7.5e4, rtol=1e-9)
    assert strain_at_tension(7.5e4, s.line_strain[0], s.line_tension[0]) > 0


def test_lines_are_tension_only():
    """A line shorter than its unstretched length carries nothing; a longer one pulls
    toward its bollard; with all lines slack the force is exactly zero."""
    s = ship_system(pretension=1.0e4)
    sa = system_arrays(s)
    q = sa["x_ref"] + np.array([0.0, -2.0, 0, 0, 0, 0])  # toward the bollards
    f, T = _lines(sa, q)
    L = np.linalg.norm(sa["boll_E"] - (q[:3] + sa["fair_B"]), axis=1)
    assert np.any(L < sa["L0"]) and np.any(L > sa["L0"])
    assert np.all(T[L < sa["L0"]] == 0.0) and np.all(T[L > sa["L0"]] > 0.0)
    q = sa["x_ref"] + np.array([0.0, -8.0, -3.0, 0, 0, 0])
    f, T = _lines(sa, q)
    assert np.all(T == 0.0) and np.all(f == 0.0)


def test_broken_line_carries_nothing():
    """A line flagged broken adds no force, whatever its stretch."""
    s = ship_system()
    sa = system_arrays(s)
    q = sa["x_ref"] + np.array([0.0, 0.5, 0, 0, 0, 0])
    f_all, T_all = _lines(sa, q)
    sa["broken"][2] = True
    f_b, T_b = _lines(sa, q)
    assert T_all[2] > 0 and T_b[2] == 0.0
    assert not np.allclose(f_all, f_b)


def test_line_generalised_force_is_minus_gradient_of_line_energy():
    """Under large rotations Q = Tᵀ M equals −∂V/∂q (central differences, 1e-6 relative):
    the lines are exactly conservative in the generalised coordinates."""
    s = ship_system(pretension=1.0e5)
    sa = system_arrays(s)
    q = sa["x_ref"] + np.array([0.3, 0.6, 0.1, 0.08, 0.05, 0.2])
    f, _ = _lines(sa, q)

    def V(qq):
        R, _ = _RT(qq)
        return lines_energy(qq, R, sa["fair_B"], sa["boll_E"], sa["L0"], sa["l_strain"], sa["l_tension"], sa["broken"])

    g = np.array([-(V(q + e) - V(q - e)) / 2e-6 for e in np.eye(6) * 1e-6])
    assert np.allclose(f, g, rtol=1e-6, atol=1e-6 * np.abs(f).max())


def _fender_system(h=0.0, mu=0.0):
    return ship_system(n_lines=0, n_fenders=1, hysteresis=h, mu=mu, fender_gap=0.0)


def test_fender_is_compression_only_and_follows_its_curve():
    """Out of contact: 0 N.  Pushed in by δ at rest (no rotation, no velocity): the
    reaction is the loading curve at δ (SPC curve, including its buckling dip), along +y_E."""
    sa = system_arrays(_fender_system())
    x = sa["x_ref"].copy()
    f, Rn = _fenders(sa, x + np.array([0, 0.3, 0, 0, 0, 0]), np.zeros(6))
    assert Rn[0] == 0.0 and np.all(f == 0.0)
    for d in (0.2, 0.5, 0.9, 1.1):
        f, Rn = _fenders(sa, x - np.array([0, d, 0, 0, 0, 0]), np.zeros(6))
        assert Rn[0] == pytest.approx(np.interp(d, SPC_DEFL, SPC_REAC), rel=1e-12)
        assert f[1] == pytest.approx(Rn[0]) and f[0] == 0.0 and f[2] == 0.0


def test_fender_hysteresis_loading_unloading_and_continuity():
    """Loading (δ̇ ≫ v_reg): R₀; unloading: (1 − h) R₀ (1e-6); at δ̇ = 0: (1 − h/2) R₀;
    the factor is continuous across δ̇ = 0 (a step of 1e-6 m/s changes it < 1e-4 h)."""
    h = 0.2
    sa = system_arrays(_fender_system(h=h))
    x = sa["x_ref"] - np.array([0, 0.4, 0, 0, 0, 0])
    r0 = np.interp(0.4, SPC_DEFL, SPC_REAC)
    _, R_load = _fenders(sa, x, np.array([0, -1.0, 0, 0, 0, 0]))  # moving toward the pier: compressing
    _, R_unl = _fenders(sa, x, np.array([0, 1.0, 0, 0, 0, 0]))
    _, R_rest = _fenders(sa, x, np.zeros(6))
    _, R_eps = _fenders(sa, x, np.array([0, 1e-6, 0, 0, 0, 0]))
    assert R_load[0] == pytest.approx(r0, rel=1e-6)
    assert R_unl[0] == pytest.approx((1 - h) * r0, rel=1e-6)
    assert R_rest[0] == pytest.approx((1 - h / 2) * r0, rel=1e-12)
    assert abs(R_eps[0] - R_rest[0]) < 1e-4 * h * r0


def test_fender_friction_is_regularised_coulomb_vector():
    """Tangential force = −μR tanh(|v_t|/v_reg) v_t/|v_t| (1e-9 relative), opposing the
    sliding direction in x–z, with the yaw/roll moments of a force at the contact point."""
    mu = 0.3
    s = _fender_system(mu=mu)
    sa = system_arrays(s)
    x = sa["x_ref"] - np.array([0, 0.4, 0, 0, 0, 0])
    vt = np.array([0.02, 0.0, -0.015])
    f, Rn = _fenders(sa, x, np.array([vt[0], 0.0, vt[2], 0, 0, 0]))
    sp = np.hypot(vt[0], vt[2])
    mag = mu * Rn[0] * np.tanh(sp / s.fender_v_reg)
    assert f[0] == pytest.approx(-mag * vt[0] / sp, rel=1e-9)
    assert f[2] == pytest.approx(-mag * vt[2] / sp, rel=1e-9)
    # moments about the CoG of F at the contact point c (no rotation: Tm = I)
    c = np.array([s.fender_pos_E[0, 0], -s.half_beam, s.fender_pos_E[0, 2] - x[2]])
    assert np.allclose(f[3:], np.cross(c, f[:3]), rtol=1e-9)


def test_fender_contact_point_under_roll_uses_hull_plane():
    """With roll φ the hull side plane y_B = −B/2 passes the fender centre at
    y = y_G + (−B/2 cos φ − z_rel sin φ)… checked against the plane geometry: the
    deflection is y_face − c_y of the body-plane point under the fender (1e-12 m)."""
    from scipy.spatial.transform import Rotation

    s = _fender_system()
    sa = system_arrays(s)
    q = sa["x_ref"] + np.array([0.0, -0.2, 0.0, 0.02, 0.01, 0.015])
    R = Rotation.from_euler("ZYX", [q[5], q[4], q[3]]).as_matrix()
    p = R.T @ (s.fender_pos_E[0] - q[:3])
    c = q[:3] + R @ np.array([p[0], -s.half_beam, p[2]])
    delta = s.fender_pos_E[0, 1] - c[1]
    _, Rn = _fenders(sa, q, np.zeros(6))
    assert Rn[0] == pytest.approx(np.interp(delta, SPC_DEFL, SPC_REAC), rel=1e-10)


def test_bad_curves_are_rejected_with_the_element_named():
    """Non-increasing abscissae, a curve not starting at (0, 0), a softening line or a
    hysteresis ≥ 1 raise ValueError naming the line or fender."""
    with pytest.raises(ValueError, match="line 'L1'.*increase"):
        check_curve("L1", [0.0, 0.1, 0.1], [0.0, 1.0, 2.0], "line")
    with pytest.raises(ValueError, match="start at"):
        check_curve("L1", [0.01, 0.1], [0.0, 1.0], "line")
    with pytest.raises(ValueError, match="non-decreasing"):
        check_curve("L2", [0.0, 0.1, 0.2], [0.0, 2.0, 1.0], "line")
    check_curve("F01", [0.0, 0.1, 0.2], [0.0, 2.0, 1.0], "fender", monotone=False)
    with pytest.raises(ValueError, match="fender 'F01'.*hysteresis"):
        check_fenders(_fender_system(h=1.0))
    s = ship_system(pretension=7.0e5, mbl=6.0e5)
    with pytest.raises(ValueError, match="line 'L1'.*MBL"):
        unstretched_lengths(s)


def test_curve_tables_are_checked_at_once_and_the_bad_row_is_named():
    """``check_curves`` (the one-pass check of a run's 14 curves) accepts what
    ``check_curve`` accepts and, when one row is bad (non-monotone, NaN, not from the
    origin), raises the same error naming that row's element; a line system with one
    softening curve is refused by ``unstretched_lengths`` naming it."""
    from mooredsim.mooring.lines import check_curves

    xs = np.array([[0.0, 0.1, 0.2]] * 3)
    ys = np.array([[0.0, 1.0, 2.0]] * 3)
    check_curves(["A", "B", "C"], xs, ys, "line")
    bad = ys.copy()
    bad[1] = [0.0, 2.0, 1.0]
    with pytest.raises(ValueError, match="line 'B'.*non-decreasing"):
        check_curves(["A", "B", "C"], xs, bad, "line")
    check_curves(["A", "B", "C"], xs, bad, "fender", monotone=False)
    nan = xs.copy()
    nan[2, 1] = np.nan
    with pytest.raises(ValueError, match="fender 'C'.*NaN"):
        check_curves(["A", "B", "C"], nan, ys, "fender", monotone=False)
    off = xs.copy()
    off[0, 0] = 0.01
    with pytest.raises(ValueError, match="line 'A'.*start at"):
        check_curves(["A", "B", "C"], off, ys, "line")
    s = ship_system()
    t = s.line_tension.copy()
    t[3, 1:] = t[3, 1:][::-1]
    with pytest.raises(ValueError, match=f"line '{s.line_names[3]}'.*non-decreasing"):
        unstretched_lengths(dataclasses.replace(s, line_tension=t))


@numba.njit(cache=True)
def _tanh_inline_array(x, out):
    for i in range(x.shape[0]):
        out[i] = tanh_inline(x[i])


def test_inline_tanh_matches_libm_within_3_ulp():
    """The fenders' ``tanh_inline`` (no libm call) against ``numpy.tanh`` (libm): at
    most 3 ulp of the reference on a dense grid over [−25, 25], on small arguments
    (|x| ≤ 1e-3, 1e-8, where tanh x ≈ x must keep its relative accuracy) and at the
    reduction's boundaries (2|x| = k ln2 ± ln2/2); exactly odd; ±1 beyond |x| = 19.1
    where libm also rounds to ±1.  Measured on the same grid: 3 ulp; dropping the
    polynomial's last term (r¹³/13!) gives 6 ulp, the one before 156 ulp, without the
    low part of the ln 2 split 3e6 ulp."""
    rng = np.random.default_rng(7)
    ln2 = np.log(2.0)
    k = np.arange(0, 56)
    edges = np.concatenate([(k + 0.5) * ln2 / 2, k * ln2 / 2])
    edges = np.concatenate([edges, np.nextafter(edges, 0), np.nextafter(edges, 1e9)])
    x = np.concatenate([np.linspace(0.0, 25.0, 400_001), rng.uniform(0, 1e-3, 20_000), rng.uniform(0, 1e-8, 1000),
                        edges, [5e-324, 1e-300, 19.1, np.nextafter(19.1, 20)]])
    x = np.concatenate([x, -x])
    out = np.empty_like(x)
    _tanh_inline_array(x, out)
    ref = np.tanh(x)
    ulp = np.spacing(np.abs(ref))
    err_ulp = np.abs(out - ref) / ulp
    assert err_ulp.max() <= 3.0, f"max {err_ulp.max()} ulp at x = {x[np.argmax(err_ulp)]}"
    n = x.size // 2
    assert np.array_equal(out[n:], -out[:n])
    assert np.all(out[np.abs(x) > 19.1] == np.sign(x[np.abs(x) > 19.1]))


def test_scalar_force_path_equals_array_path_bit_for_bit():
    """The integrator's scalar path (kernel.mechanical_force_pre: rotation_scalars, ω and
    Tmᵀ from R's first column and (−sin ψ, cos ψ), lines_sum_scalar / fenders_sum_scalar)
    gives the generalised force, tensions and reactions of the array path
    (kernel.mechanical_force: rotation_matrices into R/Tm arrays, lines_sum, fenders_sum,
    add_generalised) to the last bit (tolerance 0: same products in the same order), at
    small angles (Taylor sincos) and large ones (libm), fenders in and out of contact with
    hysteresis and friction."""
    from mooredsim.mooring.lines import curve_slopes, line_tables
    from mooredsim.solver.kernel import hydrostatic_force, mechanical_force, mechanical_force_pre

    sa = system_arrays(ship_system(hysteresis=0.15, mu=0.25))
    l_inv, l_sq, l_slope = line_tables(sa["L0"], sa["l_strain"], sa["l_tension"])
    f_slope = curve_slopes(sa["f_defl"], sa["f_reac"])
    F0, C0 = np.zeros((1, 6)), np.zeros((6, 6))
    rng = np.random.default_rng(7)
    n_contact = 0
    for k in range(400):
        ang = 0.01 if k % 2 else 0.3
        q = sa["x_ref"] + np.concatenate([rng.uniform(-1.5, 1.5, 3), rng.uniform(-ang, ang, 3)])
        v = np.concatenate([rng.uniform(-0.5, 0.5, 3), rng.uniform(-0.05, 0.05, 3)])
        R, Tm = np.zeros((3, 3)), np.zeros((3, 3))
        fa, Ta, Ra = np.zeros(6), np.zeros(sa["n_lines"]), np.zeros(sa["n_fenders"])
        mechanical_force(q, v, F0, 0, C0, sa["x_ref"], sa["fair_B"], sa["boll_E"], sa["L0"], sa["l_strain"],
                         sa["l_tension"], sa["broken"], sa["f_pos"], sa["half_beam"], sa["f_defl"], sa["f_reac"],
                         sa["f_h"], sa["f_mu"], sa["v_reg"], R, Tm, Ta, Ra, fa)
        fs, Ts, Rs = np.zeros(6), np.zeros(sa["n_lines"]), np.zeros(sa["n_fenders"])
        hydrostatic_force(F0, 0, C0, q, sa["x_ref"], False, fs)
        mechanical_force_pre(q, v, sa["fair_B"], sa["boll_E"], l_inv, l_sq, sa["l_strain"], sa["l_tension"], l_slope,
                             sa["broken"], sa["f_pos"], sa["half_beam"], sa["f_defl"], sa["f_reac"], f_slope, sa["f_h"],
                             sa["f_mu"], sa["v_reg"], Ts, Rs, fs, np.full(7 * sa["n_lines"], np.nan))
        assert np.array_equal(fs, fa), (k, fs - fa)
        assert np.array_equal(Ts, Ta) and np.array_equal(Rs, Ra), k
        n_contact += int(np.any(Ra > 0.0))
    assert 40 <= n_contact <= 360, n_contact  # both regimes sampled


def _lines_sum_one_pass(x0, y0, z0, R, fair_B, boll_E, inv_L0, L0_sq, strain, tension, slope, broken, tens_out):
    """The former single-pass line sum (SOLVER 4 before the two-pass form), in plain Python
    floats (IEEE double, correctly rounded sqrt, no fused multiply-add): the reference of
    the two-pass :func:`lines_sum_scalar`."""
    sfx = sfy = sfz = smx = smy = smz = 0.0
    for i in range(fair_B.shape[0]):
        if broken[i]:
            tens_out[i] = 0.0
            continue
        px, py, pz = (float(c) for c in fair_B[i])
        rx = R[0][0] * px + R[0][1] * py + R[0][2] * pz
        ry = R[1][0] * px + R[1][1] * py + R[1][2] * pz
        rz = R[2][0] * px + R[2][1] * py + R[2][2] * pz
        dx = float(boll_E[i, 0]) - (x0 + rx)
        dy = float(boll_E[i, 1]) - (y0 + ry)
        dz = float(boll_E[i, 2]) - (z0 + rz)
        L2 = dx * dx + dy * dy + dz * dz
        if L2 <= float(L0_sq[i]):
            tens_out[i] = 0.0
            continue
        L = math.sqrt(L2)
        e = L * float(inv_L0[i]) - 1.0
        k = 0
        while k < strain.shape[1] - 2 and e > float(strain[i, k + 1]):
            k += 1
        T = float(tension[i, k]) + float(slope[i, k]) * (e - float(strain[i, k]))
        if T < 0.0:
            T = 0.0
        tens_out[i] = T
        s = T / L
        fx, fy, fz = s * dx, s * dy, s * dz
        sfx += fx
        sfy += fy
        sfz += fz
        smx += ry * fz - rz * fy
        smy += rz * fx - rx * fz
        smz += rx * fy - ry * fx
    return sfx, sfy, sfz, smx, smy, smz


def test_two_pass_line_sum_equals_single_pass_bit_for_bit():
    """``lines.lines_sum_scalar`` (two passes: lever arms and forces of the taut lines
    stored with a taut flag, then Σ F and Σ r × F) equals the former single pass
    (:func:`_lines_sum_one_pass`, the same operations in plain Python floats) with
    tolerance 0 — resultant and every tension — on 400 random states with slack, taut
    and broken lines (a line summed twice, a slack or broken one summed, a stale flag
    from the previous call, or another summation order fails it).  The scratch starts
    as NaN and is reused between calls, as in the kernel."""
    from mooredsim.mooring.lines import line_tables, lines_sum_scalar
    from mooredsim.solver.kernel import rotation_scalars

    sa = system_arrays(ship_system())
    l_inv, l_sq, l_slope = line_tables(sa["L0"], sa["l_strain"], sa["l_tension"])
    nl = sa["n_lines"]
    work = np.full(7 * nl, np.nan)
    rng = np.random.default_rng(11)
    n_slack = n_taut = 0
    for k in range(400):
        q = sa["x_ref"] + np.concatenate([rng.uniform(-2.0, 2.0, 3), rng.uniform(-0.05, 0.05, 3)])
        broken = rng.random(nl) < 0.15
        R00, R01, R02, R10, R11, R12, R20, R21, R22, _, _ = rotation_scalars(q[3], q[4], q[5])
        T2 = np.full(nl, np.nan)
        got = lines_sum_scalar(q[0], q[1], q[2], R00, R01, R02, R10, R11, R12, R20, R21, R22, sa["fair_B"],
                               sa["boll_E"], l_inv, l_sq, sa["l_strain"], sa["l_tension"], l_slope, broken, T2, work)
        T1 = np.full(nl, np.nan)
        ref = _lines_sum_one_pass(float(q[0]), float(q[1]), float(q[2]),
                                  ((R00, R01, R02), (R10, R11, R12), (R20, R21, R22)), sa["fair_B"], sa["boll_E"],
                                  l_inv, l_sq, sa["l_strain"], sa["l_tension"], l_slope, broken, T1)
        assert np.array_equal(np.array(got), np.array(ref)), (k, np.array(got) - np.array(ref))
        assert np.array_equal(T2, T1), k
        n_taut += int(np.sum(T1 > 0.0))
        n_slack += int(np.sum((T1 == 0.0) & ~broken))
    assert n_taut > 400 and n_slack > 400, (n_taut, n_slack)  # both regimes sampled
