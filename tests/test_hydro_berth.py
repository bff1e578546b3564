"""The berth structure in the panel model (mooredsim.hydro.berth): caissons as fixed bodies,
the damping lid on the hull–caisson gap, and the caisson mode of the database.

Coarse meshes only (seconds each on 2 cores); the row-length convergence study is `slow`.
"""

from __future__ import annotations

import json
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
import yaml

from mooredsim.hydro import berth as bm
from mooredsim.hydro.config import coarse_config

REPO = Path(__file__).resolve().parents[1]
DOFS = ["Surge", "Sway", "Heave", "Roll", "Pitch", "Yaw"]
DEPTH = 22.9


@pytest.fixture(scope="module")
def study():
    from mooredsim.config import load_config

    return load_config(REPO / "config" / "config.yaml")


@pytest.fixture(scope="module")
def coarse_ship(study):
    from mooredsim.hydro.hull import build_ship_body

    c = coarse_config(study)
    return build_ship_body(c["ship"], c["hydro"], c["constants"])


def _diag(ds, var):
    return np.array([ds[var].sel(radiating_dof=d, influenced_dof=d).values for d in DOFS]).T


def test_study_geometry_puts_the_hull_one_metre_from_the_caisson_faces(study, coarse_ship):
    """Rest position of the mooring layout: starboard side on the fender face (y = 0), caisson
    faces at y = −1 m (caissons.csv), so the gap is 1.0 m; the CoG sits at the LCB, so the
    caissons are shifted by −x_G in the hydrodynamic frame."""
    m = bm.build_berth_model({**study, "hydro": {**study["hydro"], "caissons": {"panel_size_m": 8.0,
                                                                                  "damping_lid_epsilon": 0.0}}},
                             coarse_ship, DEPTH)
    assert m.gap_m == pytest.approx(1.0, abs=1e-6)
    x_g = float(coarse_ship.cog_ship_frame[0])
    assert m.rects[2]["x0"] == pytest.approx(-11.0 - x_g)
    assert m.rects[0]["y_face"] == pytest.approx(-1.0 - 0.5 * study["ship"]["beam_m"])
    with pytest.raises(ValueError, match=r"caissons_table\[9\].*y_face_m"):
        bm.caissons_in_hydro_frame([{"caisson": 9, "x_start_m": 0, "x_end_m": 1, "y_face_m": -5, "y_back_m": -1}],
                                   0.0, 13.2)


def test_caisson_solve_without_damping_lid_equals_capytaine_multibody(study, coarse_ship):
    """With ε = 0 the module's own linear solve must reproduce Capytaine's ``fill_dataset`` on
    the same Multibody (ship with 6 dofs + caissons without dofs) to round-off: catches a wrong
    boundary condition, force integration over the caissons, or a transposed A/B."""
    import capytaine as cpt
    import xarray as xr

    cfg = {**study, "hydro": {**study["hydro"], "caissons": {"panel_size_m": 8.0, "damping_lid_epsilon": 0.0}}}
    m = bm.build_berth_model(cfg, coarse_ship, DEPTH)
    om, beta = np.array([0.7]), np.array([np.pi / 4, 3 * np.pi / 2])
    mine = bm.solve_berth_sweep(m, om, beta, water_depth=DEPTH, rho=1025.0, g=9.81, omega_lid=9.0)
    solver = cpt.BEMSolver(green_function=cpt.Delhommeau(finite_depth_prony_decomposition_method="fortran"))
    ref = solver.fill_dataset(xr.Dataset(coords={"omega": om, "wave_direction": beta, "radiating_dof": m.dof_names(),
                                                 "water_depth": [DEPTH], "rho": [1025.0], "g": [9.81]}),
                              m.bodies[False], progress_bar=False, _check_wavelength=False).squeeze()
    n = m.dof_names()
    for var in ("added_mass", "radiation_damping"):
        r = ref[var].sel(radiating_dof=n, influenced_dof=n).transpose("radiating_dof", "influenced_dof").values
        v = mine[var].isel(omega=0).values
        assert np.abs(v - r).max() <= 1e-8 * np.abs(r).max(), var
    r = ref["excitation_force"].sel(influenced_dof=n).transpose("wave_direction", "influenced_dof").values
    v = mine["excitation_force"].isel(omega=0).values
    assert np.abs(v - r).max() <= 1e-8 * np.abs(r).max()
    # the structure breaks port/starboard symmetry: sway-heave coupling is not zero
    a = mine["added_mass"].isel(omega=0).sel(radiating_dof="Sway", influenced_dof="Heave")
    assert abs(float(a)) > 1e-3 * float(mine["added_mass"].isel(omega=0).sel(radiating_dof="Heave",
                                                                              influenced_dof="Heave"))


def _box_beside_caisson(eps: float):
    """A 40 × 10 × 5 m box with a 40-m caisson 1 m off its starboard side, 20 m depth (coarse)."""
    import capytaine as cpt

    box = cpt.mesh_parallelepiped(size=(40.0, 10.0, 10.0), center=(0, 0, 0), resolution=(10, 3, 4)).immersed_part()
    sb = SimpleNamespace(body=SimpleNamespace(mesh=box, lid_mesh=None), cog=np.zeros(3))
    rect = [{"caisson": "c", "x0": -20.0, "x1": 20.0, "y_face": -6.0, "y_back": -14.0}]
    return bm.BerthModel(sb, rect, depth=20.0, panel_size=4.0, epsilon=eps, lid_depth=0.5)


#: 1.0-1.5 rad/s: the gap's piston resonance of this geometry is at 1.25 rad/s (measured:
#: |F3| 3.1e6 N/m there against 0.5e6 at 1.0 rad/s without the lid)
GAP_BAND = np.linspace(1.0, 1.5, 11)


def test_damping_lid_damps_the_gap_resonance_and_nothing_else():
    """The 1-m gap between a box and a caisson resonates at 1.25 rad/s (sharp peaks of |F3|,
    B33 and B22).  With the damping lid the peak of |F3| must fall with ε (ε = 0, 0.05, 0.2:
    measured 3.08, 1.26, 0.57e6 N/m) while the damping stays positive — the lid with the
    wrong sign of its dissipative term made B33 and B22 negative there — and the response
    away from the resonance (1.0 rad/s) must stay within 5 %; with ε = 0 the lid has no panels."""
    peak, off = {}, {}
    for eps in (0.0, 0.05, 0.2):
        m = _box_beside_caisson(eps)
        assert (m.patch is None) == (eps == 0)
        ds = bm.solve_berth_sweep(m, GAP_BAND, [np.pi / 2], water_depth=20.0, rho=1025.0, g=9.81, omega_lid=99.0)
        f3 = np.abs(ds["excitation_force"].sel(influenced_dof="Heave").values[:, 0])
        peak[eps], off[eps] = f3.max(), f3[0]
        for d in ("Sway", "Heave"):
            assert np.all(ds["radiation_damping"].sel(radiating_dof=d, influenced_dof=d).values > 0), (eps, d)
    assert peak[0.0] > 4 * off[0.0]                      # the resonance is there
    assert peak[0.05] < 0.6 * peak[0.0] and peak[0.2] < 0.6 * peak[0.05]
    assert off[0.05] == pytest.approx(off[0.0], rel=0.05) and off[0.2] == pytest.approx(off[0.0], rel=0.05)


def test_caisson_database_records_the_missing_drift_and_breaks_the_135_225_symmetry(study, tmp_path):
    """A tiny caisson-mode database (3 frequencies, 45° directions): built and checked, the
    attributes name the mode and record that no mean drift was computed (all zeros), the
    summary states sweep and database times, and the free-floating |RAO| differs between 135°
    and 225° (waves through the caisson gaps against waves reflected from the pier), which the
    open-water and image-wall databases cannot show (both are symmetric about 180°)."""
    from mooredsim.hydro.database import build_database, save_database
    from mooredsim.hydro.rao import rao_map
    from mooredsim.hydro.stage import summary_file

    cfg = coarse_config(study)
    cfg["hydro"].update(n_omega=3, omega_min_rad_s=2 * np.pi / 14, omega_max_rad_s=2 * np.pi / 8,
                        wave_direction_step_deg=45.0)
    cfg["hydro"]["caissons"] = {"enabled": True, "panel_size_m": 8.0, "damping_lid_epsilon": 0.05}
    # three frequencies carry no radiation fit worth judging: this test is about the berth
    # model's records, the fit's accuracy is tested on full sweeps (test_radiation_fit.py)
    cfg["hydro"]["state_space"].update(impedance_error_max=1.0, damping_error_max=1.0)
    ds = build_database(cfg)
    assert ds.attrs["berth_model"] == "caissons" and ds.attrs["mean_drift_computed"] == 0
    assert np.all(ds["mean_drift_force"].values == 0)
    assert ds.attrs["caisson_gap_m"] == pytest.approx(1.0, abs=1e-6) and ds.attrs["n_damping_lid_panels"] > 0
    m = rao_map(ds, periods_s=[10.0], directions_deg=[135.0, 225.0]).isel(period=0)
    sway = m.sel(dof="Sway").values
    assert abs(sway[0] - sway[1]) > 0.05 * max(sway)
    p = tmp_path / "db.nc"
    save_database(ds, p)
    out = summary_file(str(p), str(tmp_path / "hydro.json"))
    assert out["berth_model"] == "caissons" and out["mean_drift_computed"] is False
    assert out["sweep_time_s"] > 0 and out["database_time_s"] > 0 and out["sweep_cpu_s"] > 0
    assert json.loads((tmp_path / "hydro.json").read_text())["sweep_time_s"] == out["sweep_time_s"]


def test_config_refuses_both_berth_models(study):
    from mooredsim.config import ConfigError, validate_config

    with open(REPO / "config" / "config.yaml") as f:
        raw = yaml.safe_load(f)
    raw["hydro"]["quay_wall"]["enabled"] = True
    raw["hydro"]["caissons"]["enabled"] = True
    with pytest.raises(ConfigError, match="hydro.caissons.enabled"):
        validate_config(raw, base_dir=REPO)


ROW_LENGTHS = (159.0, 318.0, 636.0)


@pytest.mark.slow
def test_long_caisson_row_converges_to_the_image_wall(coarse_ship):
    """A straight caisson row of length 1, 2 and 4 Lpp, 1 m from the hull, against the image
    method's infinite wall (same coarse hull, gap, depth) at T = 8 and 12 s: the largest
    difference of the diagonal added mass, damping and the excitation (waves from the basin
    side and along the wall), relative to the wall's largest value per dof, falls with the row
    length (1 → 2 → 4 Lpp) and is within 12 % at 4 Lpp (measured figures: docs/hydro.md)."""
    from mooredsim.hydro.quay import solve_with_quay_wall

    B, gap = 26.4, 1.0
    om = np.array([2 * np.pi / 12, 2 * np.pi / 8])
    beta_all = np.deg2rad(np.arange(0, 360, 45.0))
    beta = np.array([np.pi, 3 * np.pi / 2, 7 * np.pi / 4])
    wall, _ = solve_with_quay_wall(coarse_ship, om, beta_all, water_depth=DEPTH, rho=1025.0, g=9.81, gap_m=gap,
                                   beam_m=B)
    wall = wall.sel(wave_direction=beta)
    err = []
    for L in ROW_LENGTHS:
        rect = [{"caisson": "row", "x0": -L / 2, "x1": L / 2, "y_face": -B / 2 - gap, "y_back": -B / 2 - gap - 13.0}]
        m = bm.BerthModel(coarse_ship, rect, depth=DEPTH, panel_size=6.0, epsilon=0.0, lid_depth=0.7)
        ds = bm.solve_berth_sweep(m, om, beta, water_depth=DEPTH, rho=1025.0, g=9.81, omega_lid=99.0)
        e = [np.max(np.abs(_diag(ds, v) - _diag(wall, v)).max(axis=0) / np.abs(_diag(wall, v)).max(axis=0))
             for v in ("added_mass", "radiation_damping")]
        F, Fw = ds["excitation_force"].values, wall["excitation_force"].values
        e.append(np.max(np.abs(F - Fw).max(axis=(0, 1)) / np.abs(Fw).max(axis=(0, 1))))
        err.append(e)
    err = np.array(err)                    # (row length, [A, B, F])
    assert np.all(np.diff(err, axis=0) < 0), err
    assert np.all(err[-1] < ROW_TOLERANCE), err


#: largest relative difference to the image wall at a 4-Lpp row: measured 6.8 % (A, surge),
#: 8.4 % (B, roll), 10.6 % (F, roll) — docs/hydro.md, "Berth models"
ROW_TOLERANCE = 0.12
