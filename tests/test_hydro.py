"""Tests of the hydro stage against references outside this project.

References: Hulme (1982) hemisphere tables; box-barge hydrostatics (textbook, e.g.
Biran & López-Pulido, *Ship Hydrostatics and Stability*, 2nd ed., ch. 2–3); Ogilvie
(1964) A(ω)–K(t) relations; natural periods typical of a 150–170 m RoPax.
The coarse ship database is built once per module (``coarse_config``, < 30 s unloaded).
"""

from __future__ import annotations

import copy
from pathlib import Path

import numpy as np
import pytest
import yaml

from mooredsim.hydro import build_database, coarse_config, load_database, save_database
from mooredsim.hydro.checks import DatabaseError, check_database
from mooredsim.hydro.retardation import kernel_consistency

REPO = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def cfg():
    with open(REPO / "config" / "config.yaml") as f:
        return yaml.safe_load(f)


@pytest.fixture(scope="module")
def coarse_db(cfg):
    return build_database(coarse_config(cfg))


# --- Hulme (1982), J. Fluid Mech. 121, 443–463, Tables 1 (heave) and 2 (surge): -----------
# A / (2/3 π ρ a³) and B / (ω 2/3 π ρ a³) of a floating hemisphere of radius a, deep water.
HULME_HEAVE = {0.5: (0.5861, 0.3391), 1.0: (0.4284, 0.2484)}
HULME_SURGE = {0.8: (0.6421, 0.2653), 1.0: (0.5740, 0.3535)}


def test_hemisphere_heave_and_surge_coefficients_match_hulme_1982():
    """Added mass and damping of a hemisphere (1,500 panels) within 3 % of Hulme (1982).

    Solved through mooredsim's sweep (finite-depth fortran Prony Green function) at a
    depth of 20 radii, deep water for ka ≥ 0.5 (tanh(kh) = 1 − 1e-8).
    """
    import capytaine as cpt

    from mooredsim.hydro.sweep import solve_sweep

    mesh = cpt.mesh_sphere(radius=1.0, resolution=(50, 60), axial_symmetry=True).immersed_part()
    body = cpt.FloatingBody(mesh=mesh, dofs=cpt.rigid_body_dofs(only=["Surge", "Heave"], rotation_center=(0, 0, 0)))
    ka = np.array(sorted(set(HULME_HEAVE) | set(HULME_SURGE)))
    g, rho = 9.81, 1000.0
    om = np.sqrt(ka * g)
    ds = solve_sweep(body, om, [0.0], water_depth=20.0, rho=rho, g=g, kochin=False, diffraction=False).squeeze()
    norm = 2 / 3 * np.pi * rho
    for table, dof in ((HULME_HEAVE, "Heave"), (HULME_SURGE, "Surge")):
        for k, (a_ref, b_ref) in table.items():
            w = float(np.sqrt(k * g))
            a = float(ds["added_mass"].sel(omega=w, radiating_dof=dof, influenced_dof=dof)) / norm
            b = float(ds["radiation_damping"].sel(omega=w, radiating_dof=dof, influenced_dof=dof)) / norm / w
            assert a == pytest.approx(a_ref, rel=0.03), f"{dof} added mass at ka={k}"
            assert b == pytest.approx(b_ref, rel=0.03), f"{dof} damping at ka={k}"


def _write_box_gdf(path: Path, L: float, B: float, T: float, n: int = 6) -> None:
    """WAMIT GDF file of the immersed box −L/2..L/2 × −B/2..B/2 × −T..0 (open at the waterplane)."""
    quads = []
    xs, ys, zs = np.linspace(-L / 2, L / 2, n + 1), np.linspace(-B / 2, B / 2, n + 1), np.linspace(-T, 0, n + 1)
    for i in range(n):
        for j in range(n):
            quads.append([(xs[i], ys[j], -T), (xs[i], ys[j + 1], -T), (xs[i + 1], ys[j + 1], -T), (xs[i + 1], ys[j], -T)])
            for y in (-B / 2, B / 2):
                q = [(xs[i], y, zs[j]), (xs[i + 1], y, zs[j]), (xs[i + 1], y, zs[j + 1]), (xs[i], y, zs[j + 1])]
                quads.append(q if y < 0 else q[::-1])
            for x in (-L / 2, L / 2):
                q = [(x, ys[i], zs[j]), (x, ys[i], zs[j + 1]), (x, ys[i + 1], zs[j + 1]), (x, ys[i + 1], zs[j])]
                quads.append(q if x < 0 else q[::-1])
    lines = ["box barge", "1.0 9.81", "0 0", str(len(quads))]
    lines += [f"{v[0]:.6f} {v[1]:.6f} {v[2]:.6f}" for q in quads for v in q]
    path.write_text("\n".join(lines) + "\n")


def test_box_barge_mass_properties_and_stiffness_match_analytic(cfg, tmp_path):
    """A user mesh of a 100 × 20 × 5 m box: mass ρLBT, KG = KB + BM − GM, K33, K44, K55 within 1 %.

    (Capytaine integrates the waterplane moments with one point per panel: with 20 panels
    across the beam and along the length the midpoint-rule deficits of BM and BM_L are 0.7 %.)

    Analytic: KB = T/2, BM = B²/(12T), BM_L = L²/(12T), K33 = ρgLB, K44 = ρg∇ GM,
    K55 = ρg∇ (KB + BM_L − KG).
    """
    from mooredsim.hydro.hull import build_ship_body

    L, B, T, GM, rho, g = 100.0, 20.0, 5.0, 1.5, 1025.0, 9.81
    stl = tmp_path / "box.gdf"
    _write_box_gdf(stl, L, B, T, n=12)
    ship = copy.deepcopy(cfg["ship"])
    ship["hull"] = {"mesh_file": str(stl)}
    ship["gm_m"] = GM
    hydro = copy.deepcopy(cfg["hydro"])
    hydro["mesh"]["lid_depth_m"] = 0.5
    sb = build_ship_body(ship, hydro, {"rho_kg_m3": rho, "g_m_s2": g})
    V = L * B * T
    KB, BM, BML = T / 2, B ** 2 / (12 * T), L ** 2 / (12 * T)
    KG = KB + BM - GM
    assert sb.mass == pytest.approx(rho * V, rel=1e-3)
    assert sb.KG == pytest.approx(KG, rel=1e-2)
    K = sb.body.compute_hydrostatic_stiffness(rho=rho, g=g).values
    assert K[2, 2] == pytest.approx(rho * g * L * B, rel=1e-2)
    assert K[3, 3] == pytest.approx(rho * g * V * GM, rel=1e-2)
    assert K[4, 4] == pytest.approx(rho * g * V * (KB + BML - KG), rel=1e-2)


def test_parametric_hull_matches_configured_block_coefficient_and_displacement(coarse_db, cfg):
    """The hull form's Cb equals the config (1e-6); the coarse mesh's displacement is within 3 %
    of ρ Cb Lpp B T (5 flat panels around the half girth cut the bilge: −2 % measured; the
    default mesh is within 0.3 %)."""
    from mooredsim.hydro.hull import solve_hull_form

    s = cfg["ship"]
    form = solve_hull_form(s["hull"], s["lpp_m"], s["beam_m"], s["draught_m"])
    assert form.block_coefficient() == pytest.approx(s["hull"]["block_coefficient"], rel=1e-6)
    ref = cfg["constants"]["rho_kg_m3"] * s["hull"]["block_coefficient"] * s["lpp_m"] * s["beam_m"] * s["draught_m"]
    assert coarse_db.attrs["displacement_kg"] == pytest.approx(ref, rel=0.03)
    assert coarse_db.attrs["displacement_kg"] < ref  # inscribed panels lose volume, never gain
    assert coarse_db.attrs["GM_m"] == pytest.approx(s["gm_m"])


def test_added_mass_rebuilt_from_kernel_matches_database_within_3_percent(coarse_db):
    """Ogilvie: A∞ − (1/ω)∫K sin ωt dt reproduces A(ω) within 3 % of max|A_ii| over T = 5–30 s
    (the required limit is 5 %; measured 1.1 %, yaw, with the Ogilvie-consistent A∞ and the
    power-law damping tail; 3.8 % in heave with Capytaine's finite-depth ω = ∞ value)."""
    cons = kernel_consistency(coarse_db, period_range_s=(5.0, 30.0))
    assert float(cons.max()) < 0.03, dict(zip(cons["dof"].values, cons.values))
    assert coarse_db.attrs["added_mass_inf_source"] == "ogilvie" and "added_mass_inf_panel" in coarse_db
    # the check is sensitive: a wrong A∞ (20 % off in heave) breaks it
    d = coarse_db.copy(deep=True)
    d["added_mass_inf"].loc[dict(radiating_dof="Heave", influenced_dof="Heave")] *= 1.2
    assert float(kernel_consistency(d).sel(dof="Heave")) > 0.05


def test_natural_periods_in_ropax_ranges(coarse_db):
    """Heave and pitch 6–9 s, roll 12–20 s: typical of 150–170 m RoPax ferries (e.g. the
    measured and computed values compiled by Journée & Massie, *Offshore Hydromechanics*
    (2001) §6.4 for ships of this size; the paper's Fig. 14 RAO peaks)."""
    from mooredsim.hydro.rao import natural_periods

    tn = natural_periods(coarse_db)
    assert 6.0 <= tn["Heave"] <= 9.0
    assert 6.0 <= tn["Pitch"] <= 9.0
    assert 12.0 <= tn["Roll"] <= 20.0


def test_state_space_couplings_are_the_twelve_of_a_symmetric_hull(coarse_db):
    """The fitted couplings are exactly the non-zero ones of a port/starboard symmetric
    hull; the fit criteria, stability and passivity are tested in tests/test_radiation_fit.py."""
    ds = coarse_db
    assert ds.sizes["coupling"] == 12  # 11 13 15 22 24 26 33 35 44 46 55 66
    pairs = {(int(i), int(j)) for i, j in zip(ds["ss_radiating"].values, ds["ss_influenced"].values)}
    assert pairs == {(0, 0), (0, 2), (0, 4), (1, 1), (1, 3), (1, 5), (2, 2), (2, 4), (3, 3), (3, 5), (4, 4), (5, 5)}


def test_least_squares_inequality_matches_the_kkt_solution():
    """LSI (Lawson & Hanson 1974, ch. 23) on min ‖x − (2, 1)‖ s.t. x₁ + x₂ ≤ 1, x₂ ≥ 0:
    the projection of (2, 1) on the half-plane is (1, 0) (KKT, by hand); unconstrained when
    the minimiser is feasible; infeasible constraints raise."""
    from mooredsim.hydro.statespace import least_squares_inequality

    E, f = np.eye(2), np.array([2.0, 1.0])
    G, h = np.array([[-1.0, -1.0], [0.0, 1.0]]), np.array([-1.0, 0.0])
    np.testing.assert_allclose(least_squares_inequality(E, f, G, h), [1.0, 0.0], atol=1e-10)
    np.testing.assert_allclose(least_squares_inequality(E, f, G, np.array([-5.0, 0.0])), f, atol=1e-12)
    with pytest.raises(ValueError, match="infeasible"):
        least_squares_inequality(E, f, np.array([[1.0, 0.0], [-1.0, 0.0]]), np.array([1.0, 0.0]))


def test_power_law_tail_recovers_an_algebraic_decay_and_drops_spikes():
    """Above ω_m = 1.6 rad/s: B = 5 (ω_m/ω)³ with ±12 % spikes at two frequencies (as on the
    default mesh) → p = 3 within 0.1 and the spikes gone (tail within 2 % of the exact
    decay); below ω_m the damping is returned unchanged (bit for bit)."""
    from mooredsim.hydro.retardation import power_law_tail

    om = np.linspace(0.04, 3.0, 75)
    wm = om[om <= 1.6][-1]
    exact = np.where(om <= wm, 5.0 * np.sin(om), 5.0 * np.sin(wm) * (wm / om) ** 3)
    noisy = exact.copy()
    k = np.nonzero(om > wm)[0]
    noisy[k[3]] += 0.12 * exact.max()
    noisy[k[10]] -= 0.12 * exact.max()
    out, p = power_law_tail(om, noisy[:, None, None], 1.6)
    assert abs(float(p[0, 0]) - 3.0) <= 0.1
    np.testing.assert_array_equal(out[om <= wm, 0, 0], noisy[om <= wm])
    assert np.max(np.abs(out[k, 0, 0] - exact[k])) <= 0.02 * exact.max()


def test_ogilvie_added_mass_inf_recovers_the_analytic_value():
    """K(t) = a e^{−αt} cos βt − c e^{−γt}, c = aγα/(α² + β²) so that B(0) = 0 (as for a
    floating body), has closed-form B(ω) and A(ω) − A∞ (Ogilvie 1964 transforms).  From B
    and A on the database grid, K by :func:`retardation_kernel` (90 s, tapered) and the band
    0.21–1.6 rad/s, A∞ is recovered within 0.5 % of max|A − A∞| (measured 0.03 %)."""
    from mooredsim.hydro.retardation import ogilvie_added_mass_inf, retardation_kernel

    om = np.linspace(0.04, 3.0, 75)
    al, be, ga, a, ainf = 0.3, 0.6, 0.5, 2.0e6, 3.0e7
    c = a * ga * al / (al ** 2 + be ** 2)
    B = a / 2 * (al / (al ** 2 + (om - be) ** 2) + al / (al ** 2 + (om + be) ** 2)) - c * ga / (ga ** 2 + om ** 2)
    A = ainf - (a / (2 * om) * ((om + be) / (al ** 2 + (om + be) ** 2) + (om - be) / (al ** 2 + (om - be) ** 2))
                - c / (ga ** 2 + om ** 2))
    t, K = retardation_kernel(om, B[:, None, None], memory_s=90.0, dt_s=0.2, omega_cut=om[-1])
    est = ogilvie_added_mass_inf(t, K, om, A[:, None, None], (2 * np.pi / 30, 1.6))
    assert abs(float(est[0, 0]) - ainf) <= 0.005 * np.max(np.abs(A - ainf))


def test_database_contract_and_round_trip(coarse_db, tmp_path):
    """The documented variables, dims and units exist; save/load returns the same complex values."""
    ds = coarse_db
    for name, dims in {
        "added_mass": ("omega", "radiating_dof", "influenced_dof"),
        "radiation_damping": ("omega", "radiating_dof", "influenced_dof"),
        "added_mass_inf": ("radiating_dof", "influenced_dof"),
        "excitation_force": ("omega", "wave_direction", "influenced_dof"),
        "mean_drift_force": ("omega", "wave_direction", "influenced_dof"),
        "hydrostatic_stiffness": ("influenced_dof", "radiating_dof"),
        "inertia_matrix": ("influenced_dof", "radiating_dof"),
        "retardation_kernel": ("time_lag", "radiating_dof", "influenced_dof"),
    }.items():
        assert ds[name].dims == dims, name
        assert "units" in ds[name].attrs, name
    assert np.all(np.diff(ds["omega"].values) > 0) and ds["omega"].values[0] > 0
    assert ds["wave_direction"].max() < 2 * np.pi
    assert np.allclose(ds["mean_drift_force"].sel(influenced_dof=["Heave", "Roll", "Pitch"]), 0)
    p = tmp_path / "db.nc"
    save_database(ds, p)
    back = load_database(p)
    assert np.iscomplexobj(back["excitation_force"].values)
    np.testing.assert_allclose(back["excitation_force"].values, ds["excitation_force"].values, rtol=1e-12)
    np.testing.assert_allclose(back["ss_A"].values, ds["ss_A"].values)


def test_beam_sea_drift_pushes_the_ship_along_the_wave_direction(coarse_db):
    """Far-field mean drift in sway for β = π/2 (waves going to +y) is positive at short waves
    and bounded by the total-reflection limit ½ρgL (Maruo 1960) per unit amplitude²."""
    ds = coarse_db
    f = ds["mean_drift_force"].sel(influenced_dof="Sway").sel(wave_direction=np.pi / 2, method="nearest")
    w = ds["omega"].values
    band = (w > 0.8) & (w < 1.2)
    L = 159.0
    limit = 0.5 * ds.attrs["rho"] * ds.attrs["g"] * L
    assert np.all(f.values[band] > 0)
    assert np.all(f.values[band] < 1.2 * limit)


def test_load_checks_name_coupling_and_frequency(coarse_db, tmp_path):
    """Negative damping, NaN and headings in degrees are errors naming the coupling/frequency."""
    ds = coarse_db.copy(deep=True)
    w = float(ds["omega"][5])
    ds["radiation_damping"].loc[dict(omega=w, radiating_dof="Heave", influenced_dof="Heave")] = -1e9
    msgs = [f.message for f in check_database(ds) if f.level == "error"]
    assert any("Heave→Heave" in m and f"{w:.4f}" in m and "negative" in m for m in msgs), msgs

    ds = coarse_db.copy(deep=True)
    ds["added_mass"].loc[dict(omega=w, radiating_dof="Roll", influenced_dof="Roll")] = np.nan
    msgs = [f.message for f in check_database(ds) if f.level == "error"]
    assert any("added_mass" in m and "Roll" in m and "NaN" in m and str(w)[:6] in m for m in msgs), msgs

    ds = coarse_db.assign_coords(wave_direction=np.rad2deg(coarse_db["wave_direction"].values))
    msgs = [f.message for f in check_database(ds) if f.level == "error"]
    assert any("wave_direction" in m and "degrees" in m for m in msgs), msgs
    p = tmp_path / "deg.nc"
    save_database(ds, p)
    with pytest.raises(DatabaseError, match="wave_direction"):
        load_database(p)

    ds = coarse_db.drop_vars("diffraction_force")
    msgs = [f.message for f in check_database(ds) if f.level == "error"]
    assert any("diffraction_force" in m and "missing" in m for m in msgs), msgs


def test_omega_zero_is_refused_before_the_fortran_core():
    """ω = 0 kills the interpreter inside the fortran Prony method: refused with a clear error."""
    from mooredsim.hydro.sweep import check_omega

    with pytest.raises(ValueError, match="omega"):
        check_omega([0.0, 0.5])
    with pytest.raises(ValueError, match="ascending"):
        check_omega([0.5, 0.4])


@pytest.mark.slow
def test_lid_removes_irregular_frequency_spikes_in_the_wave_band(cfg):
    """Coarse hull, heave, ω = 1.2–1.6 rad/s (T 3.9–5.2 s): without the lid the spike check
    fires (irregular frequency ≈ 1.35–1.4 rad/s, measured here), with the lid it does not."""
    from mooredsim.hydro.checks import _spikes
    from mooredsim.hydro.hull import build_ship_body
    from mooredsim.hydro.sweep import solve_sweep

    c = coarse_config(cfg)
    sb = build_ship_body(c["ship"], c["hydro"], c["constants"])
    om = np.arange(1.2, 1.6001, 0.025)
    found = {}
    for name, body in (("lid", sb.body), ("no lid", sb.body_no_lid)):
        ds = solve_sweep(body.with_only_dofs(["Heave"]), om, [0.0], water_depth=22.9, rho=1025.0, g=9.81,
                         kochin=False, diffraction=False).squeeze()
        found[name] = len(_spikes(om, ds["added_mass"].values)) + len(_spikes(om, ds["radiation_damping"].values))
    assert found["no lid"] > 0
    assert found["lid"] == 0


def test_quay_wall_doubles_long_wave_heave_excitation(cfg):
    """Method of images, beam sea at T = 25 s: the wall reflects the wave, so the heave
    excitation is that of the standing wave, |1 + e^{2ik y_c}| = 2|cos(k y_c)| times the
    open-water one (long-wave limit, Froude–Krylov dominated; y_c = B/2 + gap), within 5 %;
    and the sway radiation damping falls (the wall blocks the radiated sway waves)."""
    from mooredsim.hydro.hull import build_ship_body
    from mooredsim.hydro.quay import solve_with_quay_wall
    from mooredsim.hydro.sweep import solve_sweep

    c = coarse_config(cfg)
    sb = build_ship_body(c["ship"], c["hydro"], c["constants"])
    depth, gap, B = 22.9, 2.0, c["ship"]["beam_m"]
    om = np.array([2 * np.pi / 25.0])
    beta = np.array([np.pi / 2, 3 * np.pi / 2])
    opn = solve_sweep(sb.body, om, beta, water_depth=depth, rho=1025.0, g=9.81, kochin=False).squeeze()
    wall, _ = solve_with_quay_wall(sb, om, beta, water_depth=depth, rho=1025.0, g=9.81, gap_m=gap, beam_m=B)
    wall = wall.squeeze()
    k = float(opn["wavenumber"])
    ratio = abs(complex(wall["excitation_force"].sel(wave_direction=np.pi / 2, influenced_dof="Heave"))) / \
        abs(complex(opn["excitation_force"].sel(wave_direction=np.pi / 2, influenced_dof="Heave")))
    assert ratio == pytest.approx(2 * abs(np.cos(k * (B / 2 + gap))), rel=0.05)
    b_open = float(opn["radiation_damping"].sel(radiating_dof="Sway", influenced_dof="Sway"))
    b_wall = float(wall["radiation_damping"].sel(radiating_dof="Sway", influenced_dof="Sway"))
    assert b_wall < 0.3 * b_open


def test_graded_spacing_resolves_the_bilge_better_than_uniform(cfg):
    """Graded girth spacing (2 of 5 panels on the bilge arc) loses less displacement to the
    inscribed bilge chords than uniform spacing with the same panel count: reference the
    hull form's exact volume (section areas integrated, ``HullForm.volume``).  Measured
    deficits: graded < uniform, both < 3 %."""
    import capytaine as cpt

    from mooredsim.hydro.hull import girth_counts, half_hull_arrays, solve_hull_form, _orient_outward

    s = cfg["ship"]
    form = solve_hull_form(s["hull"], s["lpp_m"], s["beam_m"], s["draught_m"])
    assert sum(girth_counts(form, 5)) == 5 and girth_counts(form, 5)[1] >= 2
    exact = form.volume()
    deficit = {}
    for spacing in ("uniform", "graded"):
        v, f = half_hull_arrays(form, 24, 5, spacing)
        f = _orient_outward(v, f)
        mesh = cpt.ReflectionSymmetricMesh(half=cpt.Mesh(v, f, auto_check=False), plane="xOz")
        vol = cpt.FloatingBody(mesh=mesh, dofs=cpt.rigid_body_dofs()).disp_volume
        deficit[spacing] = (exact - vol) / exact
    assert 0 < deficit["graded"] < deficit["uniform"] < 0.03, deficit
    with pytest.raises(ValueError, match="panels_girth"):
        girth_counts(form, 3)


def test_sweep_regimes_equal_separate_runs(cfg):
    """Split sweep (no lid below omega_lid, deep water where k h ≥ deep_water_kh): each
    frequency equals a run of the matching body and Green function alone (rtol 1e-9), and
    the coordinates say which was used.  Coarse hull, 3 frequencies, radiation only."""
    from mooredsim.hydro.hull import build_ship_body
    from mooredsim.hydro.sweep import finite_depth_wavenumber, solve_sweep

    c = coarse_config(cfg)
    sb = build_ship_body(c["ship"], c["hydro"], c["constants"])
    dofs = ["Heave", "Pitch"]
    body, nolid = sb.body.with_only_dofs(dofs), sb.body_no_lid.with_only_dofs(dofs)
    om = np.array([0.5, 0.9, 1.3])
    h = 22.9
    kh = finite_depth_wavenumber(om, h, 9.81) * h
    assert kh[1] < 3.5 < kh[2]
    kw = dict(rho=1025.0, g=9.81, kochin=False, diffraction=False)
    split = solve_sweep(body, om, [0.0], water_depth=h, body_no_lid=nolid, omega_lid=0.7, deep_water_kh=3.5, **kw)
    np.testing.assert_array_equal(split["green_water_depth"].values, [h, h, np.inf])
    low = solve_sweep(nolid, om[:1], [0.0], water_depth=h, **kw)
    mid = solve_sweep(body, om[1:2], [0.0], water_depth=h, **kw)
    high = solve_sweep(body, om[2:], [0.0], water_depth=np.inf, **kw)
    for i, ref in enumerate((low, mid, high)):
        for v in ("added_mass", "radiation_damping"):
            np.testing.assert_allclose(split[v].isel(omega=i).values, ref[v].isel(omega=0).values, rtol=1e-9)
    # the lid matters at 0.9 rad/s on this mesh: the split really switched bodies
    assert not np.allclose(mid["added_mass"].values, solve_sweep(nolid, om[1:2], [0.0], water_depth=h, **kw)
                           ["added_mass"].values, rtol=1e-4)
    # finite-depth dispersion: ω² = g k tanh(kh)
    k = finite_depth_wavenumber(om, h, 9.81)
    np.testing.assert_allclose(9.81 * k * np.tanh(k * h), om ** 2, rtol=1e-12)


@pytest.mark.slow
def test_default_lid_threshold_lies_below_the_first_irregular_frequency(cfg):
    """Default mesh, no lid, heave and pitch, ω = 1.20–1.64 rad/s: the spike check's first
    spike lies above the lid threshold (0.95 × the box estimate of the first irregular
    frequency, John 1950), and the sweep as configured (lid from the threshold) has no
    spike up to the mesh limit.  Measured: first spike 1.34 rad/s, threshold 1.284 rad/s."""
    from mooredsim.hydro.checks import _spikes
    from mooredsim.hydro.database import sweep_options
    from mooredsim.hydro.hull import build_ship_body
    from mooredsim.hydro.sweep import solve_sweep

    sb = build_ship_body(cfg["ship"], cfg["hydro"], cfg["constants"])
    omega_lid, _ = sweep_options(cfg["hydro"], sb, 9.81)
    om = np.arange(1.20, sb.omega_mesh_limit, 0.02)
    dofs = ["Heave", "Pitch"]
    kw = dict(rho=1025.0, g=9.81, kochin=False, diffraction=False)
    bare = solve_sweep(sb.body_no_lid.with_only_dofs(dofs), om, [0.0], water_depth=22.9, **kw)
    split = solve_sweep(sb.body.with_only_dofs(dofs), om, [0.0], water_depth=22.9,
                        body_no_lid=sb.body_no_lid.with_only_dofs(dofs), omega_lid=omega_lid, **kw)
    first, n_split = np.inf, 0
    for d in dofs:
        for v in ("added_mass", "radiation_damping"):
            sp = _spikes(om, bare[v].sel(radiating_dof=d, influenced_dof=d).values.ravel())
            if len(sp):
                first = min(first, om[sp].min())
            n_split += len(_spikes(om, split[v].sel(radiating_dof=d, influenced_dof=d).values.ravel()))
    assert np.isfinite(first) and first > omega_lid, (first, omega_lid)
    assert n_split == 0


@pytest.mark.slow
def test_default_mesh_within_2_percent_of_a_finer_mesh(cfg):
    """The convergence target: diagonal added mass and damping of sway, heave, roll
    and pitch of the default mesh within 2 % (of each coefficient's largest value over the
    band) of the 90 × 18 graded mesh at T = 5, 7, 10, 14, 20 s (docs/hydro.md table)."""
    from mooredsim.hydro.convergence import radiation_at_periods, relative_differences

    m = cfg["hydro"]["mesh"]
    periods = (5.0, 7.0, 10.0, 14.0, 20.0)
    base = radiation_at_periods(cfg, int(m["panels_length"]), int(m["panels_girth"]), periods)
    fine = radiation_at_periods(cfg, 90, 18, periods)
    diffs = relative_differences(base, fine)
    assert fine["n_panels"] > 2 * base["n_panels"]
    assert max(max(v) for v in diffs.values()) < 0.02, diffs
