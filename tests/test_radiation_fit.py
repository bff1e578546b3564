"""The passive frequency-domain state-space radiation model (mooredsim.hydro.vectorfit)
against the panel database it realises (the coarse test database, ``coarse_db``).

References outside the realisation: the database's A(ω), B(ω) themselves, the
frequency-domain solve ``X = F / (−ω²(M + A) − iωB + C + K_m)`` with the same A, B,
the free-decay period and decrement implied by A(ω), B(ω), and the direct-convolution
path on the stored K(t).
"""

from __future__ import annotations

import numpy as np
import pytest

from mooredsim.hydro import vectorfit as vf
from mooredsim.hydro.checks import DatabaseError, check_database
from mooredsim.solver.radiation import DOFS
from mooredsim.solver.run import make_forcing, prepare_model, run_system
from test_solver import OFF_BERTH, _measure_decay, _mooring_stiffness, _off_berth_system
from test_solver_support import ship_system

DT = 0.2


def _fits(db):
    """{(i, j): (A, B, C)} of the stored realisations."""
    out = {}
    for c in range(db.sizes["coupling"]):
        n = int(db.ss_order.values[c])
        i, j = int(db.ss_radiating.values[c]), int(db.ss_influenced.values[c])
        out[(i, j)] = (db.ss_A.values[c, :n, :n], db.ss_B.values[c, :n], db.ss_C.values[c, :n])
    return out


def _realised_H(db, omega):
    from mooredsim.hydro.statespace import frequency_response

    H = np.zeros((len(omega), 6, 6), complex)
    for (i, j), (A, B, C) in _fits(db).items():
        H[:, i, j] = H[:, j, i] = frequency_response(A, B, C, 0.0, omega)
    return H


def test_vector_fit_recovers_an_exact_rational_function():
    """Two damped modes and a real pole: the fitted poles and the response are recovered
    (to 1e-8 of the peak) from 60 samples of the response alone."""
    poles = np.array([-0.05 + 0.6j, -0.3 + 1.4j, -0.8])
    coef = np.array([1.0, 0.3, -0.5, 2.0, 0.7])
    w = np.linspace(0.02, 3.0, 60)
    f = vf.evaluate(1j * w, poles, coef)
    p = vf.vector_fit(1j * w, f, np.ones(w.size), 3)
    c = vf.residues(1j * w, f, np.ones(w.size), p, zero_dc=False)
    assert np.max(np.abs(vf.evaluate(1j * w, p, c) - f)) < 1e-8 * np.max(np.abs(f))
    cplx = np.sort_complex(p[p.imag > 0])
    assert np.allclose(cplx, np.sort_complex(poles[:2]), rtol=1e-6)
    # the default residues keep Ĥ(0) = 0 (B(0) = 0) exactly, at the price of the fit
    c0 = vf.residues(1j * w, f, np.ones(w.size), p)
    assert abs(vf.evaluate(np.zeros(1), p, c0)[0]) < 1e-12 * np.max(np.abs(f))
    assert abs(vf.evaluate(np.zeros(1), p, c)[0]) > 0.1 * np.max(np.abs(f))


def test_state_space_block_form_has_the_pole_residue_response():
    from mooredsim.hydro.statespace import frequency_response

    poles = np.array([-0.1 + 0.7j, -0.3])
    coef = np.array([1.3, -0.4, 0.8])
    A, B, C = vf.to_state_space(poles, coef)
    w = np.array([0.0, 0.2, 1.1, 5.0])
    assert np.allclose(frequency_response(A, B, C, 0.0, w), vf.evaluate(1j * w, poles, coef), rtol=1e-12)


def test_passivity_enforcement_makes_a_non_passive_6x6_fit_passive():
    """Two dofs with an off-diagonal coupling larger than √(B11 B22) in part of the band:
    the unconstrained fit is indefinite; after enforcement the smallest scaled eigenvalue
    is ≥ 0 on the dense grid and the diagonal fits barely move."""
    w = np.concatenate([[0.0], np.linspace(0.05, 2.0, 50)])
    s = 1j * w
    p = np.array([-0.3 + 0.8j])
    F = np.zeros((w.size, 6, 6), complex)
    F[:, 0, 0] = vf.evaluate(s, p, [1.0, 0.0])
    F[:, 1, 1] = vf.evaluate(s, p, [1.0, 0.2])
    F[:, 0, 1] = F[:, 1, 0] = vf.evaluate(s, p, [1.15, 0.1])
    for k in range(2, 6):
        F[:, k, k] = F[:, 0, 0]
    pairs = [(0, 0), (0, 1), (1, 1)] + [(k, k) for k in range(2, 6)]
    Bmax = np.array([F[:, k, k].real.max() for k in range(6)])
    fits = {q: (p, vf.residues(s, F[:, q[0], q[1]], np.ones(w.size), p)) for q in pairs}
    grid = vf.passivity_frequencies(w.max(), [p])
    lam0, _ = vf.smallest_scaled_eigenvalue(vf.realised_damping(grid, pairs, fits), Bmax)
    assert lam0.min() < -0.05
    out, n_con = vf.enforce_passivity(s, F, {q: np.ones(w.size) for q in pairs}, fits, pairs, Bmax)
    lam, _ = vf.smallest_scaled_eigenvalue(vf.realised_damping(grid, pairs, out), Bmax)
    assert lam.min() >= -1e-12 and n_con > 0  # 0 at ω = 0 (Ĥ(0) = 0), round-off
    for k in (2, 3):
        assert np.allclose(out[(k, k)][1], fits[(k, k)][1], atol=1e-9)


def test_database_realisation_meets_impedance_damping_and_passivity_criteria(coarse_db, study_cfg):
    """Every coupling of the built database: max impedance-relative and damping errors
    within ``hydro.state_space`` limits (recomputed here from A, B of the database, not
    read from the stored report), stable, and the 6×6 realised damping positive
    semidefinite from ω = 0 to 1000× the last database frequency; the load check agrees."""
    from mooredsim.hydro.database import radiation_fit_data

    ss = study_cfg["hydro"]["state_space"]
    omega, H, Z, Bmax, band, _, _ = radiation_fit_data(coarse_db)
    Hf = _realised_H(coarse_db, omega)
    for (i, j), (A, B, C) in _fits(coarse_db).items():
        assert np.max(np.linalg.eigvals(A).real) < 0
        eZ, eB = vf.coupling_errors(omega, H[:, i, j], Hf[:, i, j], Z, Bmax, i, j)
        assert eZ[band].max() <= ss["impedance_error_max"] * (1 + 1e-9), (DOFS[i], DOFS[j], eZ[band].max())
        assert eB[band].max() <= ss["damping_error_max"] * (1 + 1e-9), (DOFS[i], DOFS[j], eB[band].max())
    grid = np.concatenate([[0.0], np.geomspace(1e-4, 1e3 * float(coarse_db.omega.max()), 3000)])
    lam, _ = vf.smallest_scaled_eigenvalue(_realised_H(coarse_db, grid).real, Bmax)
    assert lam.min() >= -1e-9, (lam.min(), grid[np.argmin(lam)])
    assert not [f for f in check_database(coarse_db) if "state-space" in f.message]


def test_build_fails_naming_the_worst_coupling_and_frequency(coarse_db, study_cfg):
    import copy
    import logging

    from mooredsim.hydro.database import _add_state_space

    hydro = copy.deepcopy(study_cfg["hydro"])
    hydro["state_space"].update(max_order=2, impedance_error_max=1e-4)
    with pytest.raises(DatabaseError, match=r"impedance-relative error .* in coupling \w+-\w+ at omega = [0-9.]+ rad/s"):
        _add_state_space(coarse_db.drop_dims(["coupling", "ss_row", "ss_col"]), hydro, logging.getLogger("test"))


def test_load_check_rejects_a_non_passive_realisation(coarse_db):
    """Flipping the sign of the Sway-Roll residues makes B indefinite at low frequency: an error on load."""
    ds = coarse_db.copy(deep=True)
    c = list(ds.coupling.values).index("Sway-Roll")
    ds["ss_C"].values[c] *= -3.0
    assert [f for f in check_database(ds) if f.level == "error" and "not passive" in f.message]


# ---------------------------------------------------------------------------------
# time domain against the frequency domain and the convolution path
# ---------------------------------------------------------------------------------

def _model(db, radiation):
    return prepare_model(db, DT, radiation)


def _run(db, radiation, force_fn, ramp, dur, system, **kw):
    model = _model(db, radiation)
    n = int(round((ramp + dur) / DT))
    t = np.arange(2 * n + 1) * 0.5 * DT
    fo = make_forcing(model, force_fn(t), ramp_s=ramp, duration_s=dur)
    return run_system(fo, system, **kw)


def _fd_rao(db, w, X, K):
    """X / (−ω²(M + A) − iωB + C + K_m) with A, B interpolated at ω (e^{-iωt})."""
    om = db.omega.values
    mat = ("omega", "influenced_dof", "radiating_dof")
    A = np.array([[np.interp(w, om, db.added_mass.transpose(*mat).values[:, i, j]) for j in range(6)] for i in range(6)])
    B = np.array([[np.interp(w, om, db.radiation_damping.transpose(*mat).values[:, i, j]) for j in range(6)]
                  for i in range(6)])
    M = db.inertia_matrix.transpose("influenced_dof", "radiating_dof").values
    C = db.hydrostatic_stiffness.transpose("influenced_dof", "radiating_dof").values
    return np.linalg.solve(-w ** 2 * (M + A) - 1j * w * B + C + K, X)


def _regular_amplitudes(db, radiation, T, beta_deg, a=0.05):
    w = 2 * np.pi / T
    Xw = db.excitation_force.sel(wave_direction=np.deg2rad(beta_deg), method="nearest")
    X = np.array([np.interp(w, db.omega.values, Xw.values[:, k].real) + 1j * np.interp(w, db.omega.values,
                                                                                          Xw.values[:, k].imag)
                  for k in range(6)])
    n_per = int(np.ceil(200.0 / T))
    dur = round(n_per * T / DT) * DT + 600.0
    sys_ = _off_berth_system(linear_lines=True)
    ds = _run(db, radiation, lambda t: OFF_BERTH + np.real(X[None, :] * a * np.exp(-1j * w * t)[:, None]),
              300.0, dur, sys_)
    assert not ds.attrs["failed"], ds.attrs["failure_reason"]
    assert float(ds.fender_reaction.max()) == 0.0
    t = ds.time.values
    m = t >= t[-1] - n_per * T
    basis = np.stack([np.cos(w * t[m]), np.sin(w * t[m]), np.ones(m.sum()), t[m] - t[m].mean()], axis=1)
    amp = np.array([np.hypot(*np.linalg.lstsq(basis, ds.motion.values[m, k], rcond=None)[0][:2]) for k in range(6)])
    K = _mooring_stiffness(sys_, ds.equilibrium.values)
    ref = np.abs(_fd_rao(db, w, X, K)) * a
    return amp, ref


def _assert_rao(amp, ref, tol, label):
    for k in range(6):
        grp = slice(0, 3) if k < 3 else slice(3, 6)
        if ref[k] >= 0.1 * ref[grp].max():
            assert abs(amp[k] / ref[k] - 1) < tol, (label, DOFS[k], amp[k], ref[k])


PERIODS = (7.0, 9.0, 11.0, 14.0, 18.0)
HEADINGS = (90.0, 135.0, 180.0)


@pytest.mark.parametrize("T", PERIODS)
@pytest.mark.parametrize("beta_deg", HEADINGS)
def test_regular_wave_state_space_matches_frequency_domain_within_3_percent(coarse_db, T, beta_deg):
    """Steady amplitude of every dof (≥ 10 % of the largest translation / rotation) in a
    regular wave within 3 % of the frequency-domain solve with the same A, B and the
    linearised mooring stiffness.  Measured: worst −2.6 % (sway, 14 s, 180°), roll +2.4 %;
    the former realisation +8.6 % (sway) and +6.2 % (roll)."""
    amp, ref = _regular_amplitudes(coarse_db, "state_space", T, beta_deg)
    _assert_rao(amp, ref, 0.03, (T, beta_deg))


@pytest.mark.slow
@pytest.mark.parametrize("T", PERIODS)
@pytest.mark.parametrize("beta_deg", HEADINGS)
def test_regular_wave_convolution_matches_frequency_domain_within_3_percent(coarse_db, T, beta_deg):
    """The same for the convolution path (measured: worst +1.4 %)."""
    amp, ref = _regular_amplitudes(coarse_db, "convolution", T, beta_deg)
    _assert_rao(amp, ref, 0.03, (T, beta_deg))


def _coupled_roll_reference(db):
    """(period, log decrement) of the free-floating roll resonance from the 6×6
    frequency-domain response G = Z⁻¹, Z = −ω²(M + A) − iωB + C (A, B cubic splines of
    the database): the peak of |G_44| and its half-power width, ζ = Δω / (2ω_p) — valid
    for light damping (roll, ζ ≈ 0.1 %) and including the sway–roll–yaw coupling."""
    from scipy.interpolate import CubicSpline

    om = db.omega.values
    mat = ("omega", "influenced_dof", "radiating_dof")
    A = CubicSpline(om, db.added_mass.transpose(*mat).values)
    B = CubicSpline(om, db.radiation_damping.transpose(*mat).values)
    M = db.inertia_matrix.transpose("influenced_dof", "radiating_dof").values
    C = db.hydrostatic_stiffness.transpose("influenced_dof", "radiating_dof").values
    w0 = np.sqrt(C[3, 3] / (M[3, 3] + db.added_mass_inf.values[3, 3]))
    w = np.linspace(0.7 * w0, 1.3 * w0, 20001)
    G = np.abs(np.linalg.inv(-w[:, None, None] ** 2 * (M + A(w)) - 1j * w[:, None, None] * B(w) + C)[:, 3, 3])
    i = int(np.argmax(G))
    half = G[i] / np.sqrt(2)
    lo, hi = w[:i][G[:i] < half][-1], w[i:][G[i:] < half][0]
    z = (hi - lo) / (2 * w[i])
    return 2 * np.pi / w[i], 2 * np.pi * z / np.sqrt(1 - z * z)


def _decay(db, radiation, k, offset, dur):
    off = np.zeros(6)
    off[k] = offset
    ds = _run(db, radiation, lambda t: np.zeros((t.size, 6)), 0.0, dur, ship_system(n_lines=0, n_fenders=0),
              initial_offset=off)
    assert not ds.attrs["failed"]
    y = ds.motion.values[:, k] - ds.equilibrium.values[k]
    return _measure_decay(ds.time.values, y)


@pytest.mark.parametrize("k,offset,dur", [(2, 0.3, 80.0), (3, 0.05, 300.0), (4, 0.01, 80.0)])
def test_free_decay_within_2_percent_period_and_10_percent_decrement(coarse_db, k, offset, dur):
    """Heave, roll, pitch free decay (no lines): against the convolution path on the
    stored K(t), and roll against the coupled frequency-domain resonance too.  (Heave and
    pitch are damped at ζ ≈ 0.17–0.19: the single-dof estimate ζ = B(ω_n)/(2(M + A)ω_n)
    is itself 3 % off in period there, so the convolution path is their reference.)"""
    T_ss, d_ss = _decay(coarse_db, "state_space", k, offset, dur)
    T_cv, d_cv = _decay(coarse_db, "convolution", k, offset, dur)
    assert abs(T_ss / T_cv - 1) < 0.02, (DOFS[k], T_ss, T_cv)
    assert abs(d_ss / d_cv - 1) < 0.10, (DOFS[k], d_ss, d_cv)
    if k == 3:
        T_fd, d_fd = _coupled_roll_reference(coarse_db)
        assert abs(T_ss / T_fd - 1) < 0.02, (T_ss, T_fd)
        assert abs(d_ss / d_fd - 1) < 0.10, (d_ss, d_fd)


def test_free_floating_ship_stays_bounded_for_3_hours(coarse_db):
    """No lines, no fenders, no forcing, a 3° roll and 0.3 m heave offset: the ship
    neither drifts nor blows up (a non-passive realisation feeds energy into the
    horizontal modes, which have no restoring force)."""
    off = np.array([0.0, 0.0, 0.3, np.deg2rad(3.0), 0.0, 0.0])
    ds = _run(coarse_db, "state_space", lambda t: np.zeros((t.size, 6)), 0.0, 10800.0,
              ship_system(n_lines=0, n_fenders=0), initial_offset=off)
    assert not ds.attrs["failed"]
    x = ds.motion.values - ds.equilibrium.values[None, :]
    assert np.all(np.isfinite(x))
    # the former realisation (not passive, Ĥ(0) ≠ 0): NaN at 2,152 s after 18.7 m of sway;
    # this one 0.05 m surge, 0.13 m sway (the convolution path 0.02 m, 0.21 m)
    assert np.max(np.abs(x[:, :2])) < 0.5, np.max(np.abs(x[:, :2]), axis=0)
    assert np.max(np.abs(x[:, 5])) < np.deg2rad(1.0)
    late = ds.time.values > ds.time.values[-1] - 1800.0
    assert np.max(np.abs(x[late, 3])) < 0.2 * off[3]
