"""Golden tests of the Cummins time-domain solver (references outside the solver).

The hydrodynamic input is :func:`mooredsim.solver.radiation.closed_form_database`:
kernels K(t) = Σ a e^{−αt} cos βt whose A(ω), B(ω) are known in closed form, so the
frequency-domain references (natural periods, damping, Capytaine's RAO) are exact and
independent of the time-domain code.
"""

from __future__ import annotations

import dataclasses

import warnings

import numpy as np
import pytest
import scipy.linalg
import scipy.optimize
import xarray as xr
from capytaine.post_pro import rao as capytaine_rao

from mooredsim.solver.radiation import DOFS, closed_form_database
from mooredsim.solver.run import make_forcing, prepare_model, run_system, simulate_batch, system_arrays
from test_solver_support import ship_system

DT = 0.2


@pytest.fixture(scope="module")
def db_uncoupled():
    return closed_form_database(coupling=0.0)


@pytest.fixture(scope="module")
def db_coupled():
    return closed_form_database(coupling=0.3)


def _forcing(db, force_fn, ramp, dur, dt=DT, radiation="state_space", integrator="verlet", **kw):
    model = prepare_model(db, dt, radiation, integrator=integrator)
    n = int(round((ramp + dur) / dt))
    t = np.arange(2 * n + 1) * 0.5 * dt
    return make_forcing(model, force_fn(t), ramp_s=ramp, duration_s=dur, **kw), t


def _free_system():
    return ship_system(n_lines=0, n_fenders=0)


def _decay_reference(db, k):
    """(damped period, log decrement) implied by the database for dof k.

    ω_n from (M + A(ω)) ω² = C iterated (A interpolated on the database's ω grid),
    ζ = B(ω_n) / (2 (M + A(ω_n)) ω_n), δ = 2πζ/√(1 − ζ²), T_d = 2π / (ω_n √(1 − ζ²)).
    """
    om = db.omega.values
    M = db.inertia_matrix.values[k, k]
    C = db.hydrostatic_stiffness.values[k, k]
    A = db.added_mass.values[:, k, k]
    B = db.radiation_damping.values[:, k, k]
    w = np.sqrt(C / (M + db.added_mass_inf.values[k, k]))
    for _ in range(100):
        w = np.sqrt(C / (M + np.interp(w, om, A)))
    zeta = np.interp(w, om, B) / (2 * (M + np.interp(w, om, A)) * w)
    return 2 * np.pi / (w * np.sqrt(1 - zeta ** 2)), 2 * np.pi * zeta / np.sqrt(1 - zeta ** 2)


def _exact_pole(db, k, w0):
    """Root of s²(M + A∞) + s K̂(s) + C = 0 (closed-form K̂ of the damped cosines)."""
    M = db.inertia_matrix.values[k, k] + db.added_mass_inf.values[k, k]
    C = db.hydrostatic_stiffness.values[k, k]
    tl = db.time_lag.values
    Kk = db.retardation_kernel.values[:, k, k]
    # recover the terms' amplitudes by least squares on the stored kernel (α, β known defaults)
    terms = ((0.3, 0.6), (0.5, 1.0), (0.8, 1.6))
    basis = np.stack([np.exp(-a * tl) * np.cos(b * tl) for a, b in terms], axis=1)
    amp = np.linalg.lstsq(basis, Kk, rcond=None)[0]

    def f(s):
        Kh = sum(c * (s + a) / ((s + a) ** 2 + b ** 2) for c, (a, b) in zip(amp, terms))
        return s * s * M + s * Kh + C

    s = scipy.optimize.newton(f, complex(-0.01, w0), tol=1e-12, maxiter=200)
    return 2 * np.pi / s.imag, 2 * np.pi * (-s.real) / s.imag


def _measure_decay(t, y):
    """Damped period from up-crossings and mean log decrement of successive maxima."""
    up = np.nonzero((y[:-1] < 0) & (y[1:] >= 0))[0]
    tc = t[up] - y[up] * (t[up + 1] - t[up]) / (y[up + 1] - y[up])
    period = np.mean(np.diff(tc[:6]))
    peaks = []
    for a, b in zip(up[:-1], up[1:]):
        seg = slice(a, b + 1)
        i = a + int(np.argmax(y[seg]))
        # parabolic refinement of the maximum
        y0, y1, y2 = y[i - 1], y[i], y[i + 1]
        peaks.append(y1 + 0.125 * (y0 - y2) ** 2 / (2 * y1 - y0 - y2))
    peaks = np.array(peaks[:5])
    return period, np.mean(np.log(peaks[:-1] / peaks[1:]))


@pytest.mark.parametrize("k,offset,dur", [(2, 0.3, 80.0), (3, 0.05, 200.0), (4, 0.01, 80.0)])
def test_free_decay_matches_database_period_and_decrement(db_uncoupled, k, offset, dur):
    """Heave/roll/pitch decay: period within 1 % and log decrement within 10 % of the
    database-implied values (the frequency-dependent damping makes ζ = B(ω_n)/… an
    approximation of order ζ·dB/dω); against the exact complex pole of the closed-form
    system within 0.5 % (period) and 3 % (decrement)."""
    fo, _ = _forcing(db_uncoupled, lambda t: np.zeros((t.size, 6)), 0.0, dur)
    off = np.zeros(6)
    off[k] = offset
    ds = run_system(fo, _free_system(), initial_offset=off)
    assert not ds.attrs["failed"]
    y = ds.motion.values[:, k] - ds.equilibrium.values[k]
    T_meas, d_meas = _measure_decay(ds.time.values, y)
    T_ref, d_ref = _decay_reference(db_uncoupled, k)
    assert abs(T_meas / T_ref - 1) < 0.01, (T_meas, T_ref)
    assert abs(d_meas / d_ref - 1) < 0.10, (d_meas, d_ref)
    T_ex, d_ex = _exact_pole(db_uncoupled, k, 2 * np.pi / T_ref)
    assert abs(T_meas / T_ex - 1) < 0.005, (T_meas, T_ex)
    assert abs(d_meas / d_ex - 1) < 0.03, (d_meas, d_ex)


def _off_berth_system(linear_lines=False):
    # lines balanced by a constant off-berth force: fenders out of contact
    return ship_system(fender_gap=2.0, pretension=6.0e4, linear_lines=linear_lines)


OFF_BERTH = np.array([0.0, 5.0e5, 0.0, 0.0, 0.0, 0.0])


def _mooring_stiffness(sys_, x_eq, h=1e-5):
    """−∂F/∂q of lines + fenders at the equilibrium (central differences)."""
    from mooredsim.mooring.fenders import fenders_force
    from mooredsim.mooring.lines import lines_force
    from mooredsim.solver.kernel import rotation_matrices

    sa = system_arrays(sys_)

    def F(q):
        R, Tm, f = np.zeros((3, 3)), np.zeros((3, 3)), np.zeros(6)
        rotation_matrices(q[3], q[4], q[5], R, Tm)
        lines_force(q, R, Tm, sa["fair_B"], sa["boll_E"], sa["L0"], sa["l_strain"], sa["l_tension"], sa["broken"],
                    np.zeros(sa["n_lines"]), f)
        fenders_force(q, np.zeros(6), R, Tm, sa["f_pos"], sa["half_beam"], sa["f_defl"], sa["f_reac"], sa["f_h"],
                      sa["f_mu"], sa["v_reg"], np.zeros(sa["n_fenders"]), f)
        return f

    K = np.zeros((6, 6))
    for j in range(6):
        e = np.zeros(6)
        e[j] = h
        K[:, j] = -(F(x_eq + e) - F(x_eq - e)) / (2 * h)
    return K


# ω = 0.3–1.1 rad/s, away from the roll resonance (ω ≈ 0.47 rad/s, ζ ≈ 1 %), whose transient
# would need ≫ 1/(ζω) ≈ 200 s to die out
@pytest.mark.parametrize("omega_idx,beta_deg", [(5, 135.0), (7, 90.0), (13, 45.0), (17, 0.0), (21, 135.0)])
def test_regular_wave_amplitude_matches_capytaine_rao(db_coupled, omega_idx, beta_deg):
    """Steady amplitude in a regular wave (a = 0.05 m) equals |RAO|·a from
    ``capytaine.post_pro.rao`` with the linearised mooring stiffness, within 3 %, for
    every dof whose response is ≥ 10 % of the largest translation / rotation."""
    db = db_coupled
    w = float(db.omega.values[omega_idx])
    beta = np.deg2rad(beta_deg)
    X = db.excitation_force.sel(wave_direction=beta, method="nearest").isel(omega=omega_idx).values
    a = 0.05
    T = 2 * np.pi / w
    n_per = int(np.ceil(150.0 / T))
    dur = round(n_per * T / DT) * DT + 200.0
    fo, _ = _forcing(db, lambda t: OFF_BERTH + np.real(X[None, :] * a * np.exp(-1j * w * t)[:, None]), 250.0, dur)
    sys_ = _off_berth_system(linear_lines=True)
    ds = run_system(fo, sys_)
    assert not ds.attrs["failed"], ds.attrs["failure_reason"]
    taut = ds.line_tension.isel(time=0).values > 0
    assert np.all(ds.line_tension.values[:, taut] > 0)  # no taut line goes slack: linear regime
    assert float(ds.fender_reaction.max()) == 0.0
    K = _mooring_stiffness(sys_, ds.equilibrium.values)
    Kda = xr.DataArray(K, dims=("influenced_dof", "radiating_dof"),
                       coords={"influenced_dof": list(DOFS), "radiating_dof": list(DOFS)})
    ref = capytaine_rao(db.sel(wave_direction=[beta], method="nearest"), stiffness=Kda)
    ref = np.abs(ref.isel(omega=omega_idx, wave_direction=0).sel(radiating_dof=list(DOFS)).values) * a
    t = ds.time.values
    m = t >= t[-1] - (n_per * T)
    basis = np.stack([np.cos(w * t[m]), np.sin(w * t[m]), np.ones(m.sum()), t[m] - t[m].mean()], axis=1)
    amp = np.empty(6)
    for k in range(6):
        c = np.linalg.lstsq(basis, ds.motion.values[m, k], rcond=None)[0]
        amp[k] = np.hypot(c[0], c[1])
    for k in range(6):
        grp = slice(0, 3) if k < 3 else slice(3, 6)
        if ref[k] >= 0.1 * ref[grp].max():
            assert abs(amp[k] / ref[k] - 1) < 0.03, (DOFS[k], amp[k], ref[k])


def _irregular(db, seed=5, hs=0.2):
    rng = np.random.default_rng(seed)
    om = np.linspace(0.3, 1.4, 60)
    dw = om[1] - om[0]
    S = hs ** 2 / 16 * np.exp(-((om - 0.7) / 0.2) ** 2) / (0.2 * np.sqrt(np.pi))
    amp = np.sqrt(2 * S * dw) * np.exp(1j * rng.uniform(0, 2 * np.pi, om.size))
    X = db.excitation_force.sel(wave_direction=np.deg2rad(45.0), method="nearest")
    Xw = np.stack([np.interp(om, db.omega.values, X.values[:, k].real) + 1j * np.interp(om, db.omega.values, X.values[:, k].imag)
                   for k in range(6)], axis=1)

    def f(t):
        return OFF_BERTH + np.real(np.exp(-1j * np.outer(t, om)) @ (amp[:, None] * Xw))
    return f


def test_state_space_and_convolution_agree_in_irregular_sea(db_coupled):
    """Motions with state-space and direct-convolution memory agree within 2 % RMS
    (RMS of the difference over the RMS of the motion about its mean, per dof)."""
    f = _irregular(db_coupled)
    out = {}
    for rad in ("state_space", "convolution"):
        fo, _ = _forcing(db_coupled, f, 100.0, 600.0, radiation=rad)
        ds = run_system(fo, _off_berth_system())
        assert not ds.attrs["failed"]
        out[rad] = ds.motion.values
    a, b = out["state_space"], out["convolution"]
    for k in range(6):
        ref = np.sqrt(np.mean((a[:, k] - a[:, k].mean()) ** 2))
        assert np.sqrt(np.mean((a[:, k] - b[:, k]) ** 2)) < 0.02 * ref, DOFS[k]


def _energy(fo, sys_, ds):
    from mooredsim.mooring.lines import lines_energy
    from mooredsim.solver.kernel import rotation_matrices

    sa = system_arrays(sys_)
    M, C = fo.model.Mtot, fo.model.Chs
    q, v = ds.motion.values, ds.velocity.values
    dq = q - sa["x_ref"]
    E = 0.5 * np.einsum("ni,ij,nj->n", v, M, v) + 0.5 * np.einsum("ni,ij,nj->n", dq, C, dq) - q @ OFF_BERTH
    R, Tm = np.zeros((3, 3)), np.zeros((3, 3))
    for i in range(len(E)):
        rotation_matrices(q[i, 3], q[i, 4], q[i, 5], R, Tm)
        E[i] += lines_energy(q[i], R, sa["fair_B"], sa["boll_E"], sa["L0"], sa["l_strain"], sa["l_tension"], sa["broken"])
    return E


def _energy_system():
    full = ship_system(fender_gap=2.0, pretension=2.0e5, mbl=3.0e6, linear_lines=True)
    keep = [0, 1, 3, 4, 5, 7, 8]  # without the two 8 m springs, which would go slack
    return dataclasses.replace(
        full, line_names=[full.line_names[i] for i in keep], line_fairlead_B=full.line_fairlead_B[keep],
        line_bollard_E=full.line_bollard_E[keep], line_strain=full.line_strain[keep],
        line_tension=full.line_tension[keep], line_mbl=full.line_mbl[keep],
        line_pretension=full.line_pretension[keep], line_diameter=full.line_diameter[keep])


def _energy_error(integrator, dt, dur):
    """Relative energy error ``(E(t) − E(0)) / (E(0) − E_eq)`` of the undamped, unforced
    moored ship (no radiation damping, constant off-berth force, geometrically nonlinear
    taut lines), with the run and the time axis."""
    db = closed_form_database(peak_damping=(0.0,) * 6)
    sys_ = _energy_system()
    fo, _ = _forcing(db, lambda t: np.tile(OFF_BERTH, (t.size, 1)), 0.0, dur, dt=dt, radiation="none",
                     integrator=integrator)
    ds = run_system(fo, sys_, initial_offset=[0.1, 0.05, 0.05, 0.01, 0.002, 0.002])
    assert not ds.attrs["failed"]
    assert np.isnan(ds.line_broken_time.values).all() and float(ds.fender_reaction.max()) == 0.0
    assert float(ds.line_tension.min()) > 0.0  # smooth regime: no slack/taut switching
    E = _energy(fo, sys_, ds)
    E_eq = _energy(fo, sys_, ds.isel(time=[0]).assign(motion=ds.equilibrium.expand_dims(time=1),
                                                    velocity=ds.velocity.isel(time=[0]) * 0))[0]
    return (E - E[0]) / (E[0] - E_eq), ds, fo, sys_


def test_undamped_unforced_run_conserves_energy_to_rk4_accuracy():
    """RK4 (``simulation.integrator: rk4``), no radiation damping, constant off-berth
    force, geometrically nonlinear taut lines: the total energy drifts < 0.5 % of the
    oscillation energy over 300 s at dt = 0.2 s (measured 0.1 %: RK4's dissipation
    ~ (ω dt)⁶ per cycle at the 6 s heave/pitch modes), and halving dt reduces the drift
    by ≥ 10 (RK4: energy error ∝ dt⁴–dt⁵; measured 32).  (Kinks of the tabulated curves
    and slack/taut switching lower the local order; they are excluded here.)"""
    drift = {dt: np.max(np.abs(_energy_error("rk4", dt, 300.0)[0])) for dt in (0.2, 0.1)}
    assert drift[0.2] < 5e-3, drift
    assert drift[0.2] / drift[0.1] > 10, drift


def test_verlet_energy_error_is_bounded_second_order_and_does_not_drift():
    """Velocity Verlet (the default) on the same conservative system is symplectic
    (Hairer, Lubich & Wanner, *Geometric Numerical Integration*, 2006, §I.1.4, §IX.3):
    the energy error oscillates without secular drift and is O(dt²).

    * bound: for ``q̈ = −ω² q`` the scheme conserves ``v² + ω² q² (1 − (ω dt)²/4)``
      exactly, so ``E = ½(v² + ω²q²)`` departs from its initial value by at most
      ``(ω dt)²/4`` of the oscillation energy; with ω_max the highest natural
      frequency of the linearised moored ship (M + A∞, C + K_mooring) this bounds the
      error at dt = 0.2 s (measured 0.82 % against the bound ≈ 1.1 %);
    * order: halving dt divides the error by 4 ± 10 % (measured 4.00);
    * no drift: the mean error over the last 150 s of 600 s equals that over the first
      150 s within 5 % of the error amplitude (measured 0.2 %; RK4 loses energy
      linearly in time)."""
    err, ds, fo, sys_ = _energy_error("verlet", 0.2, 600.0)
    err_h, *_ = _energy_error("verlet", 0.1, 600.0)
    K = _mooring_stiffness(sys_, ds.equilibrium.values)
    w2 = scipy.linalg.eigvals(fo.model.Chs + K, fo.model.Mtot).real
    bound = (np.sqrt(w2.max()) * 0.2) ** 2 / 4
    amp = np.max(np.abs(err))
    assert amp <= bound, (amp, bound)
    ratio = amp / np.max(np.abs(err_h))
    assert 3.6 < ratio < 4.4, ratio
    t = ds.time.values
    first, last = err[t < 150.0].mean(), err[t >= t[-1] - 150.0].mean()
    assert abs(last - first) < 0.05 * amp, (first, last, amp)


def test_same_seed_is_bit_identical_in_batch_and_separate_runs(db_coupled):
    """The same forcing and system give bit-identical outputs whether run alone or
    inside a batch with other systems (no state leaks between runs)."""
    fo, _ = _forcing(db_coupled, _irregular(db_coupled, seed=9), 50.0, 100.0)
    s1 = _off_berth_system()
    s2 = ship_system(pretension=1.0e5, fender_gap=2.0)
    alone = run_system(fo, s1)
    batch = simulate_batch(fo, [s2, s1, s2])
    for var in ("motion", "velocity", "acceleration_sensor", "line_tension"):
        assert np.array_equal(alone[var].values, batch[1][var].values)
        assert np.array_equal(batch[0][var].values, batch[2][var].values)
    assert not np.array_equal(alone.motion.values, batch[0].motion.values)


@pytest.mark.parametrize("integrator,radiation", [("verlet", "state_space"), ("rk4", "state_space"),
                                                   ("verlet", "convolution"), ("rk4", "convolution")])
def test_maxima_record_is_the_history_run_with_its_maxima(db_coupled, integrator, radiation):
    """``record="maxima"`` gives the motions, sensor acceleration, breakage times and
    equilibrium of the history run bit for bit, no velocity, and as tension / reaction
    maxima ``numpy.nanmax`` of the history's rows (those after the ramp, up to a
    failure), for both integrators and with the convolution (which reads the velocity
    history back); a run whose lines all break and one without equilibrium included."""
    f = lambda t: OFF_BERTH + np.outer(np.sin(2 * np.pi * t / 60.0), [0.0, 4.0e5, 0, 0, 0, 0])  # noqa: E731
    fo, _ = _forcing(db_coupled, f, 60.0, 240.0, radiation=radiation, integrator=integrator)
    on = lambda t: np.outer(1.0 + 0.5 * np.sin(2 * np.pi * t / 40.0), [1.0e5, -4.0e5, 0, 0, 0, 5.0e6])  # noqa: E731
    fo_on, _ = _forcing(db_coupled, on, 60.0, 240.0, radiation=radiation, integrator=integrator)
    systems = [ship_system(fender_gap=2.0, pretension=6.0e4, mbl=7.0e4),  # lines break, after the ramp
               ship_system(n_lines=0, fender_gap=2.0),  # no equilibrium
               _off_berth_system(), ship_system(hysteresis=0.1, mu=0.3)]  # the last pushed onto the fenders
    kw = dict(max_offset_m=1.0e4, max_angle_rad=1.0e3, sensor_B=(10.0, -3.0, 8.0))
    for k, sys_ in enumerate(systems):
        fo_k = fo_on if k == 3 else fo
        # the third starts 1.5 m off its equilibrium: its largest tensions are in the
        # ramp, which the record (and so its maxima) leaves out
        kw["initial_offset"] = [0.0, -1.5, 0.0, 0.0, 0.0, 0.0] if k == 2 else None
        hist = run_system(fo_k, sys_, **kw)
        mx = run_system(fo_k, sys_, record="maxima", **kw)
        assert "velocity" not in mx and "line_tension" not in mx and "fender_reaction" not in mx
        for var in ("motion", "acceleration_sensor", "line_broken_time", "equilibrium"):
            assert np.array_equal(mx[var].values, hist[var].values, equal_nan=True), var
        assert mx.attrs["failed"] == hist.attrs["failed"]
        for var, h in (("line_tension_max", "line_tension"), ("fender_reaction_max", "fender_reaction")):
            ref = hist[h].values
            with np.errstate(invalid="ignore"), warnings.catch_warnings():
                warnings.simplefilter("ignore", RuntimeWarning)  # all-NaN columns (no equilibrium)
                want = np.nanmax(ref, axis=0) if ref.shape[1] else np.zeros(0)
            assert np.array_equal(mx[var].values, want, equal_nan=True), (var, mx[var].values, want)
    broke = run_system(fo, systems[0], record="maxima", **kw)
    assert broke.attrs["failed"] and np.isfinite(broke.line_broken_time.values).all()
    assert np.isfinite(broke.line_tension_max.values).all()
    loaded = run_system(fo_on, systems[3], record="maxima", **kw)
    assert not loaded.attrs["failed"] and (loaded.fender_reaction_max.values > 0).all()
    with pytest.raises(ValueError, match="record"):
        run_system(fo, systems[2], record="max")


def _independent_static(sys_, f_mean, C, x_ref):
    """Quasi-static equilibrium from plain formulas: scipy Rotation, virtual work by
    numerical differentiation of the attachment points, np.interp tables."""
    from scipy.spatial.transform import Rotation

    def rot(q):
        return Rotation.from_euler("ZYX", [q[5], q[4], q[3]]).as_matrix()

    def interp_ext(x, xs, ys):
        if x > xs[-1]:
            return ys[-1] + (ys[-1] - ys[-2]) / (xs[-1] - xs[-2]) * (x - xs[-1])
        return float(np.interp(x, xs, ys))

    L_rest = np.linalg.norm(sys_.line_bollard_E - (sys_.cog_rest_E + sys_.line_fairlead_B), axis=1)
    L0 = np.array([L_rest[i] / (1 + np.interp(sys_.line_pretension[i], sys_.line_tension[i], sys_.line_strain[i]))
                   for i in range(sys_.n_lines)])

    def gen_force(q):
        R = rot(q)
        Q = np.array(f_mean, float) - C @ (q - x_ref)
        for i in range(sys_.n_lines):
            def point(qq, i=i):
                return qq[:3] + rot(qq) @ sys_.line_fairlead_B[i]
            d = sys_.line_bollard_E[i] - point(q)
            L = np.linalg.norm(d)
            eps = L / L0[i] - 1
            T = interp_ext(eps, sys_.line_strain[i], sys_.line_tension[i]) if eps > 0 else 0.0
            F = T * d / L
            for k in range(6):
                e = np.zeros(6)
                e[k] = 1e-6
                Q[k] += F @ (point(q + e) - point(q - e)) / 2e-6
        for j in range(sys_.n_fenders):
            p = R.T @ (sys_.fender_pos_E[j] - q[:3])
            cB = np.array([p[0], -sys_.half_beam, p[2]])
            c = q[:3] + R @ cB
            delta = sys_.fender_pos_E[j, 1] - c[1]
            if delta > 0:
                Rn = interp_ext(delta, sys_.fender_deflection[j], sys_.fender_reaction[j]) * (1 - sys_.fender_hysteresis[j] / 2)
                F = np.array([0.0, Rn, 0.0])
                for k in range(6):
                    e = np.zeros(6)
                    e[k] = 1e-6
                    Q[k] += F @ ((q + e)[:3] + rot(q + e) @ cB - (q - e)[:3] - rot(q - e) @ cB) / 2e-6
        return Q

    scale = np.array([1e5] * 3 + [1e6] * 3)
    sol = scipy.optimize.root(lambda q: gen_force(q) / scale, x_ref, method="hybr", options={"xtol": 1e-13})
    assert np.abs(gen_force(sol.x) / scale).max() < 1e-6
    return sol.x


def test_static_offset_matches_independent_quasi_static_solution(db_coupled):
    """A constant force (surge, toward the pier, yaw) moves the ship onto the fenders:
    the solver's equilibrium equals an independent quasi-static solution within 1 mm /
    1e-5 rad, and a run started there stays within 1e-6 m (kernel forces = static forces)."""
    f_mean = np.array([2.0e5, -6.0e5, 0.0, 0.0, 0.0, 1.5e7])
    sys_ = ship_system(hysteresis=0.1, mu=0.3)
    fo, _ = _forcing(db_coupled, lambda t: np.tile(f_mean, (t.size, 1)), 0.0, 60.0)
    ds = run_system(fo, sys_)
    assert not ds.attrs["failed"]
    assert float(ds.fender_reaction.isel(time=0).min()) > 0  # all fenders loaded
    ref = _independent_static(sys_, f_mean, fo.model.Chs, system_arrays(sys_)["x_ref"])
    eq = ds.equilibrium.values
    assert np.abs(eq[:3] - ref[:3]).max() < 1e-3
    assert np.abs(eq[3:] - ref[3:]).max() < 1e-5
    assert np.abs(ds.motion.values - eq).max() < 1e-6


def test_line_breakage_is_permanent_and_time_stamped(db_coupled):
    """A line with a low MBL breaks when its tension reaches it: tension < MBL before the
    stamped time, exactly 0 from then on; intact lines keep NaN break times."""
    f = lambda t: OFF_BERTH + np.outer(np.sin(2 * np.pi * t / 60.0), [0.0, 4.0e5, 0, 0, 0, 0])  # noqa: E731
    fo, _ = _forcing(db_coupled, f, 60.0, 240.0)
    strong = ship_system(fender_gap=2.0, pretension=6.0e4, mbl=3.0e6)  # no line can break
    probe = run_system(fo, strong)
    i = 4  # breast line
    tmax = float(probe.line_tension.isel(line=i).max())
    mbl = np.full(strong.n_lines, 3.0e6)
    mbl[i] = 0.9 * tmax
    sys_b = dataclasses.replace(strong, line_mbl=mbl)
    ds = run_system(fo, sys_b)
    tb = float(ds.line_broken_time.values[i])
    assert np.isfinite(tb)
    T = ds.line_tension.values[:, i]
    t = ds.time.values
    assert np.all(T[t < tb - 1e-9] < mbl[i])
    assert np.all(T[t >= tb - 1e-9] == 0.0)
    # the stamped step is the first whose (pre-break) tension would reach the MBL: the
    # step before it was below, and the intact probe run reaches the MBL there
    k = int(np.argmin(np.abs(t - tb)))
    assert probe.line_tension.values[k, i] >= mbl[i]
    assert np.all(probe.line_tension.values[:k, i] < mbl[i])
    others = np.delete(ds.line_broken_time.values, i)
    assert np.all(np.isnan(others))
    assert not ds.attrs["failed"]


def test_precomputed_system_arrays_give_the_same_runs_and_fresh_breakage_flags(db_coupled):
    """``run_system(..., arrays=system_arrays(system))`` (a catalog job forms them once per
    system for its seeds) equals the run without, to the last bit, run after run: a run
    that breaks a line does not leave it broken for the next run with the same arrays."""
    from mooredsim.solver.run import system_arrays

    f = lambda t: OFF_BERTH + np.outer(np.sin(2 * np.pi * t / 60.0), [0.0, 4.0e5, 0, 0, 0, 0])  # noqa: E731
    fo, _ = _forcing(db_coupled, f, 60.0, 240.0)
    sys_b = ship_system(fender_gap=2.0, pretension=6.0e4, mbl=7.0e4)  # lines break after the ramp
    ref = run_system(fo, sys_b, record="maxima")
    assert np.isfinite(ref.line_broken_time.values).any()
    sa = system_arrays(sys_b)
    for _ in range(2):
        got = run_system(fo, sys_b, record="maxima", arrays=sa)
        for var in ref.data_vars:
            assert np.array_equal(got[var].values, ref[var].values, equal_nan=True), var
        assert got.attrs["failed"] == ref.attrs["failed"]
    assert not sa["broken"].any()  # the caller's arrays are not written


def test_failed_runs_are_flagged_and_batch_continues(db_coupled):
    """All lines broken → failed with reason; no static equilibrium → failed; the other
    systems of the batch are unaffected."""
    f = lambda t: OFF_BERTH + np.outer(np.sin(2 * np.pi * t / 60.0), [0.0, 4.0e5, 0, 0, 0, 0])  # noqa: E731
    fo, _ = _forcing(db_coupled, f, 60.0, 240.0)
    weak = ship_system(fender_gap=2.0, pretension=6.0e4, mbl=7.0e4)
    no_lines = ship_system(n_lines=0, fender_gap=2.0)  # off-berth force, nothing holds
    good = _off_berth_system()
    res = simulate_batch(fo, [weak, no_lines, good], max_offset_m=1.0e4, max_angle_rad=1.0e3)
    assert res[0].attrs["failed"] and "all mooring lines broken" in res[0].attrs["failure_reason"]
    assert np.isnan(res[0].motion.values[-1]).all()
    assert res[1].attrs["failed"] and "equilibrium" in res[1].attrs["failure_reason"]
    assert not res[2].attrs["failed"]
    assert np.isfinite(res[2].motion.values).all()


def test_state_space_couplings_stored_once_are_applied_both_ways(db_coupled):
    """A database listing each off-diagonal coupling once (i ≤ j, as the hydro database
    does) gives the same motions as the full list (reciprocity), to 1e-10 relative."""
    keep = [k for k in range(db_coupled.sizes["coupling"])
            if db_coupled.ss_radiating.values[k] <= db_coupled.ss_influenced.values[k]]
    half = db_coupled.isel(coupling=keep)
    assert half.sizes["coupling"] < db_coupled.sizes["coupling"]
    f = _irregular(db_coupled)
    res = []
    for d in (db_coupled, half):
        fo, _ = _forcing(d, f, 50.0, 200.0)
        res.append(run_system(fo, _off_berth_system()).motion.values)
    assert np.allclose(res[0], res[1], rtol=1e-10, atol=1e-12)


def test_state_space_fit_error_detects_a_poor_realisation(db_coupled, caplog):
    """Exact realisations (closed form) have impulse-response error < 1e-8; scaling one
    coupling's C by 1.3 gives 30 % (1e-6) for it, and prepare_model warns naming it."""
    import logging

    from mooredsim.solver.radiation import state_space_fit_error

    err = state_space_fit_error(db_coupled)
    assert err.max() < 1e-8
    bad = db_coupled.copy(deep=True)
    k = int(np.nonzero((bad.ss_radiating.values == 2) & (bad.ss_influenced.values == 2))[0][0])
    bad["ss_C"][k] = bad["ss_C"][k] * 1.3
    err = state_space_fit_error(bad)
    assert err.values[k] == pytest.approx(0.3, rel=1e-6)
    with caplog.at_level(logging.WARNING, logger="mooredsim.solver"):
        prepare_model(bad, DT, "state_space")
    assert "Heave->Heave 30%" in caplog.text


def test_modal_radiation_form_equals_the_dense_realisation(db_coupled, monkeypatch):
    """The real modal form of the state-space memory (O(order) per stage) gives the same
    motions as the dense realisation it was converted from (forced by refusing every
    modal conversion), to rounding."""
    from mooredsim.solver import radiation

    f = _irregular(db_coupled)
    out = {}
    for label, cond_max in (("modal", radiation.MODAL_COND_MAX), ("dense", 0.0)):
        monkeypatch.setattr(radiation, "MODAL_COND_MAX", cond_max)
        rad = radiation.build_radiation(db_coupled, DT, "state_space")
        n_dense = int(np.count_nonzero(rad.dn_order)) if hasattr(rad, "dn_order") else None
        assert n_dense is None or (n_dense == 0) == (label == "modal"), (label, n_dense)
        fo, _ = _forcing(db_coupled, f, 100.0, 300.0, radiation="state_space")
        ds = run_system(fo, _off_berth_system())
        assert not ds.attrs["failed"]
        out[label] = ds.motion.values
    a, b = out["modal"], out["dense"]
    for k in range(6):
        ref = np.std(a[:, k])
        assert np.max(np.abs(a[:, k] - b[:, k])) <= 1e-9 * max(ref, 1e-12) + 1e-14, DOFS[k]


def test_verlet_and_rk4_agree_in_irregular_sea(db_coupled):
    """The default scheme (verlet) against RK4 at the same dt = 0.2 s, irregular sea.

    * smooth regime (ship held off the berth, fenders out of contact), 600 s: sample by
      sample, RMS of the difference < 4 % of each dof's RMS motion about its mean and
      < 2 % of each line's tension RMS about its mean (measured ≤ 2.4 % / 0.8 %; both
      schemes are then within ≈ 2–3 % of an RK4 run at dt = 0.05 s);
    * study-case-like regime (toward the pier, fenders in and out of contact with
      hysteresis 0.1 and friction μ = 0.2 at ``v_reg`` = 0.01 m/s), 1200 s: the records
      part sample by sample after a few hundred seconds whatever the scheme (an RK4 run
      against the same RK4 run started 1e-9 m away does too, and a single record's
      horizontal standard deviations then move by up to ≈ 25 %; docs/solver.md
      "Sensitivity"), so statistics pooled over four seeds (7–10) are compared, each
      against the spread measured between those two RK4 runs plus a margin: pooled
      heave and pitch standard deviations within 1 % (spread 0.1 %; verlet 0.2 %), roll
      within 10 % (2.5 %; verlet 5.6 %), surge, sway and yaw within 20 % (8 %; verlet
      ≤ 11 %, sway lower), the fenders' contact fractions within 0.03 (0.008; verlet
      0.015), mean tensions of the lines that carry load (mean ≥ 20 % of the largest)
      within 5 % (3 %; verlet 3 %)."""
    f = _irregular(db_coupled, seed=5)
    out = {}
    for integ in ("verlet", "rk4"):
        fo, _ = _forcing(db_coupled, f, 100.0, 600.0, integrator=integ)
        ds = run_system(fo, _off_berth_system())
        assert not ds.attrs["failed"]
        assert float(ds.fender_reaction.max()) == 0.0
        out[integ] = ds
    a, b = out["verlet"], out["rk4"]
    for k in range(6):
        ref = np.std(b.motion.values[:, k])
        assert np.sqrt(np.mean((a.motion.values[:, k] - b.motion.values[:, k]) ** 2)) < 0.04 * ref, DOFS[k]
    Ta, Tb = a.line_tension.values, b.line_tension.values
    assert np.all(np.sqrt(np.mean((Ta - Tb) ** 2, axis=0)) < 0.02 * np.std(Tb, axis=0))

    pier = np.array([0.0, -3.0e5, 0.0, 0.0, 0.0, 0.0])
    var = {i: np.zeros(6) for i in ("verlet", "rk4")}
    contact = {i: np.zeros(5) for i in var}
    tension = {i: np.zeros(9) for i in var}
    for seed in (7, 8, 9, 10):
        f2 = _irregular(db_coupled, seed=seed, hs=0.5)
        for integ in var:
            fo, _ = _forcing(db_coupled, lambda t: f2(t) - OFF_BERTH + pier, 100.0, 1200.0, integrator=integ)
            ds = run_system(fo, ship_system(hysteresis=0.1, mu=0.2))
            assert not ds.attrs["failed"]
            var[integ] += ds.motion.var("time").values
            contact[integ] += (ds.fender_reaction.values > 0).mean(axis=0) / 4
            tension[integ] += ds.line_tension.mean("time").values / 4
    cb = contact["rk4"]
    assert np.all(cb > 0.02) and np.all(cb < 0.98), cb  # intermittent contact at every fender
    assert np.all(np.abs(contact["verlet"] - cb) < 0.03), (contact["verlet"], cb)
    r = np.sqrt(var["verlet"] / var["rk4"]) - 1
    tol = np.array([0.20, 0.20, 0.01, 0.10, 0.01, 0.20])
    assert np.all(np.abs(r) < tol), r
    ma, mb = tension["verlet"], tension["rk4"]
    loaded = mb >= 0.2 * mb.max()
    assert loaded.sum() >= 3
    assert np.all(np.abs(ma[loaded] / mb[loaded] - 1) < 0.05), ma / mb


@pytest.mark.parametrize("integrator,order", [("verlet", 2), ("rk4", 4)])
def test_integrator_convergence_order_by_dt_halving(db_coupled, integrator, order):
    """Self-convergence in a smooth regime (coupled state-space radiation memory, taut
    geometrically nonlinear lines, fenders out of contact, constant load so the mean does
    not depend on the grid; decay from an offset, 200 s): the largest difference between
    the runs at dt and dt/2 (on the common 0.2-s samples) falls by 2^p when dt is halved
    (0.2 → 0.1 → 0.05 s), p = 2 for verlet (velocity Verlet; the predicted velocity and
    the first-order-hold radiation step keep it second order) and p = 4 for RK4:
    ratio within ±12 % of 2^p for every dof (measured 3.89–4.00 and 16.0–16.2)."""
    sys_ = _energy_system()
    res = {}
    for dt in (0.2, 0.1, 0.05):
        fo, _ = _forcing(db_coupled, lambda t: np.tile(OFF_BERTH, (t.size, 1)), 0.0, 200.0, dt=dt,
                         integrator=integrator)
        ds = run_system(fo, sys_, initial_offset=[0.1, 0.05, 0.05, 0.01, 0.002, 0.002])
        assert not ds.attrs["failed"]
        assert float(ds.line_tension.min()) > 0.0 and float(ds.fender_reaction.max()) == 0.0
        res[dt] = ds.motion.values[::int(round(0.2 / dt))]
    e1 = np.max(np.abs(res[0.2] - res[0.1]), axis=0)
    e2 = np.max(np.abs(res[0.1] - res[0.05]), axis=0)
    ratio = e1 / e2
    assert np.all(np.abs(ratio / 2 ** order - 1) < 0.12), ratio


def test_verlet_radiation_step_is_the_exact_first_order_hold_of_each_realisation(db_coupled):
    """The verlet kernel's radiation step (shifted, normalised modes of
    ``radiation.verlet_modes`` advanced by ``kernel.memory_modes_step``, predicted
    velocity through ``vm_H``; modes in the packed layout of ``kernel.pack_modes``)
    equals, to rounding (1e-9 of the force scale), the direct
    recursion on each stored realisation ``z_{n+1} = Φ (z_n + Γ1 (v_n − v*_n)) + Γ0 v_n
    + Γ1 v*_{n+1}``, ``μ = C z + D v*`` with ``Φ, Γ0, Γ1`` integrated independently by
    ``scipy.integrate.solve_ivp`` for an input linear over the step (rtol 1e-12), over
    40 steps of random accepted and predicted velocities."""
    from scipy.integrate import solve_ivp

    from mooredsim.solver.kernel import memory_feedthrough, memory_modes_step, pack_modes
    from mooredsim.solver.radiation import build_radiation

    rad = build_radiation(db_coupled, DT, "state_space")
    w, rad_u, seg_u = pack_modes(rad.vm_cf, rad.vm_rad, rad.vm_seg)
    assert rad.vm_cf.shape[0] > 0 and rad.dn_order.size == 0
    rng = np.random.default_rng(3)
    n = 40
    v = rng.normal(size=(n + 1, 6)) * 0.1
    vs = v + rng.normal(size=(n + 1, 6)) * 0.01  # predicted velocities
    # direct recursion, coupling by coupling
    mats = []
    for k in range(len(rad.ss_order)):
        r = int(rad.ss_order[k])
        A, B = rad.ss_A[k, :r, :r], rad.ss_B[k, :r]

        def resp(z0, u0, u1):
            return solve_ivp(lambda t, z: A @ z + B * (u0 + (u1 - u0) * t / DT), (0.0, DT), z0, rtol=1e-12,
                             atol=1e-14).y[:, -1]
        Phi = np.stack([resp(np.eye(r)[j], 0.0, 0.0) for j in range(r)], axis=1)
        G0 = resp(np.zeros(r), 1.0, 0.0)
        G1 = resp(np.zeros(r), 0.0, 1.0)
        # the kernel's shifted states start at s = z − Γ1 v* = 0: z_0 = Γ1 v*_0
        mats.append((Phi, G0, G1, G1 * vs[0, int(rad.ss_rad[k])]))
    muz, mu = np.zeros(6), np.zeros(6)
    for m in range(n):
        ref = np.zeros(6)
        for k, (Phi, G0, G1, z) in enumerate(mats):
            i, j = int(rad.ss_rad[k]), int(rad.ss_infl[k])
            z[:] = Phi @ (z + G1 * (v[m, i] - vs[m, i])) + G0 * v[m, i] + G1 * vs[m + 1, i]
            ref[j] += rad.ss_C[k, :len(z)] @ z + rad.ss_D[k] * vs[m + 1, i]
        memory_modes_step(w, v[m], rad_u, seg_u, muz)
        memory_feedthrough(vs[m + 1], rad.vm_H, muz, mu)
        assert np.allclose(mu, ref, rtol=0.0, atol=1e-9 * np.abs(ref).max()), (m, mu, ref)


def _block_matrix(rng, symmetric_hull=True):
    M = rng.normal(size=(6, 6)) * 10.0 ** rng.uniform(-3, 6, size=(6, 6))
    if symmetric_hull:
        M[(np.add.outer(np.arange(6), np.arange(6)) % 2) == 1] = 0.0
    return M


def test_block_structured_products_are_bit_identical_to_the_dense_ones():
    """The products of the verlet/RK4 kernels restricted to the port/starboard block
    pattern ({surge, heave, pitch} × {sway, roll, yaw} decoupled; ``kernel.matvec_blocks``,
    ``hydrostatic_force``, ``memory_feedthrough_blocks``) equal the dense products bit
    for bit (the skipped terms are exact zeros) on 50 random symmetric-hull matrices
    spanning 9 decades, and equal ``M @ v`` to 1e-13 relative; the pattern test
    ``is_block_pattern`` accepts them and rejects a matrix with one off-block entry (a
    non-symmetric hull, which then takes the dense path)."""
    import numba

    from mooredsim.solver import kernel as K

    @numba.njit
    def products(M, v, F, x, x_ref, muz, blocks):
        a = np.zeros(6)
        f = np.zeros(6)
        mu = np.zeros(6)
        if blocks:
            K.matvec_blocks(M, v, a)
            K.memory_feedthrough_blocks(v, M, muz, mu)
        else:
            K.matvec_dense(M, v, a)
            K.memory_feedthrough(v, M, muz, mu)
        K.hydrostatic_force(F, 1, M, x, x_ref, blocks, f)
        return a, f, mu

    rng = np.random.default_rng(7)
    for _ in range(50):
        M = _block_matrix(rng)
        assert K.is_block_pattern(M)
        v, x, x_ref, muz = (rng.normal(size=6) for _ in range(4))
        F = rng.normal(size=(3, 6)) * 1e5
        blk = products(M, v, F, x, x_ref, muz, True)
        dense = products(M, v, F, x, x_ref, muz, False)
        for b, d in zip(blk, dense):
            assert np.array_equal(b, d)
        scale = np.abs(M).max() * np.abs(v).max()
        assert np.allclose(blk[0], M @ v, rtol=0.0, atol=1e-13 * scale)
        assert np.allclose(blk[1], F[1] - M @ (x - x_ref), rtol=0.0, atol=1e-13 * (scale + np.abs(F).max()))
    M = _block_matrix(rng)
    M[2, 5] = 1e-3
    assert not K.is_block_pattern(M)


def test_run_on_the_dense_product_path_equals_the_block_path(db_coupled):
    """A run whose matrices leave the block pattern (an off-block entry of 1e-300 in
    ``(M + A∞)⁻¹``, so the kernel takes the dense products; the entry's contribution is
    absorbed by rounding) reproduces the block-path run bit for bit, with both
    integrators (irregular sea, lines and fenders in contact, 200 s)."""
    from mooredsim.solver.kernel import is_block_pattern

    f = _irregular(db_coupled, seed=7, hs=0.5)
    pier = np.array([0.0, -3.0e5, 0.0, 0.0, 0.0, 0.0])
    sys_ = ship_system(hysteresis=0.1, mu=0.2)
    for integrator in ("verlet", "rk4"):
        fo, _ = _forcing(db_coupled, lambda t: f(t) - OFF_BERTH + pier, 50.0, 200.0, integrator=integrator)
        assert is_block_pattern(fo.model.Minv) and is_block_pattern(fo.model.Chs)
        Minv = fo.model.Minv.copy()
        Minv[1, 0] = 1e-300
        fo_dense = dataclasses.replace(fo, model=dataclasses.replace(fo.model, Minv=Minv))
        assert not is_block_pattern(fo_dense.model.Minv)
        a = run_system(fo, sys_)
        b = run_system(fo_dense, sys_)
        assert not a.attrs["failed"]
        assert float(a.fender_reaction.max()) > 0.0
        for var in ("motion", "velocity", "line_tension", "fender_reaction"):
            assert np.array_equal(a[var].values, b[var].values), (integrator, var)
