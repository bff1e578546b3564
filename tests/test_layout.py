"""Assembly of the mooring system from the study-case tables (mooredsim.mooring.layout).

Reference values are computed by hand from config/*.csv and docs/conventions.md."""

from __future__ import annotations

import copy

import numpy as np
import pytest

from mooredsim.catalog.design import build_catalog, catalog_row
from mooredsim.config import load_config
from mooredsim.mooring.layout import _pad_piecewise, build_system

from conftest import REPO

COG = (-2.0, 0.0, 10.5)  # CoG: 2 m aft of midship, on the centreline, 10.5 m above the keel


@pytest.fixture(scope="module")
def cfg():
    return load_config(REPO / "config" / "config.yaml", base_dir=REPO)


@pytest.fixture(scope="module")
def opt1(cfg):
    return catalog_row(build_catalog(cfg), 310)


@pytest.fixture(scope="module")
def sys_c(cfg, opt1):
    return build_system(cfg, "c", opt1, 1.5, COG)


def idx(system, line):
    return system.line_names.index(line)


def test_rest_position_from_fender_faces_and_half_beam(sys_c):
    # x: midship_x_m (0) + x_CoG; y: fender face (0) + B/2 = 13.2; z: sea level - T + z_CoG
    np.testing.assert_allclose(sys_c.cog_rest_E, [-2.0, 13.2, 1.5 - 6.4 + 10.5], atol=1e-12)
    assert sys_c.half_beam == pytest.approx(13.2)


def test_fender_contacts_lie_on_the_starboard_side_plane(sys_c):
    """At rest the starboard side plane y_B = -B/2, i.e. y_E = y_G - B/2, passes through
    every (undeflected) fender face contact point."""
    side_y_E = sys_c.cog_rest_E[1] - sys_c.half_beam
    np.testing.assert_allclose(sys_c.fender_pos_E[:, 1], side_y_E, atol=1e-12)


def test_aft_breast_rest_length_by_hand(sys_c):
    """L7: fairlead FS3 (-72, -12.6, 12) ship frame, bollard B12 (-72, -13.2, 4.8) in E.
    Fairlead in E = (0 - 72, 13.2 - 12.6, 1.5 - 6.4 + 12) = (-72, 0.6, 7.1);
    length = sqrt(0^2 + 13.8^2 + 2.3^2) = 13.9903 m."""
    i = idx(sys_c, "L7")
    np.testing.assert_allclose(sys_c.line_fairlead_B[i], [-72 + 2.0, -12.6, 12.0 - 10.5], atol=1e-12)
    np.testing.assert_allclose(sys_c.line_bollard_E[i], [-72.0, -13.2, 4.8], atol=1e-12)
    assert sys_c.meta["line_rest_length"][i] == pytest.approx(np.hypot(13.8, 2.3), abs=1e-9)


def test_sea_level_raises_fairleads_not_bollards(cfg, opt1):
    low = build_system(cfg, "c", opt1, 0.49, COG)
    high = build_system(cfg, "c", opt1, 2.56, COG)
    fl_low = low.cog_rest_E + low.line_fairlead_B
    fl_high = high.cog_rest_E + high.line_fairlead_B
    np.testing.assert_allclose(fl_high - fl_low, np.tile([0.0, 0.0, 2.07], (9, 1)), atol=1e-12)
    np.testing.assert_array_equal(high.line_bollard_E, low.line_bollard_E)
    np.testing.assert_array_equal(high.fender_pos_E, low.fender_pos_E)
    # fairleads (z 7.1 m at 1.5 m) are above the bollards (4.8 m): higher water, longer lines
    assert np.all(high.meta["line_rest_length"] > low.meta["line_rest_length"])


def test_unit_conversions_to_si(sys_c):
    i = idx(sys_c, "L7")  # Opt. 1: 75 mm, 180 kN, low_new
    assert sys_c.line_diameter[i] == pytest.approx(0.075)
    assert sys_c.line_pretension[i] == pytest.approx(180e3)
    assert sys_c.line_mbl[i] == pytest.approx(769.0e3)  # config/line_mbl.csv, 75 mm
    assert sys_c.line_tension[i, 0] == 0.0 and sys_c.line_strain[i, 0] == 0.0
    j = list(sys_c.line_strain[i]).index(0.15)  # low_new reaches the MBL at 15 % strain
    assert sys_c.line_tension[i, j] == pytest.approx(769.0e3)
    assert sys_c.line_pretension[idx(sys_c, "L3")] == 0.0
    assert sys_c.line_diameter[idx(sys_c, "L1")] == pytest.approx(0.068)
    f02 = sys_c.fender_names.index("F02")  # SPC 1.0 m high, rated 860 kN at 70 %
    k = np.argmin(np.abs(sys_c.fender_deflection[f02] - 0.70))
    assert sys_c.fender_deflection[f02, k] == pytest.approx(0.70)
    assert sys_c.fender_reaction[f02, k] == pytest.approx(860e3)
    assert sys_c.fender_reaction[f02].max() == pytest.approx(1.65 * 860e3)


def test_fender_catalog_values(sys_c):
    h = dict(zip(sys_c.fender_names, sys_c.fender_hysteresis))
    assert h == {"F01": 0.2, "F02": 0.0, "F03": 0.0, "F04": 0.0, "F05": 0.0}  # Opt. 1, % -> fraction
    z = dict(zip(sys_c.fender_names, sys_c.fender_pos_E[:, 2]))
    assert z["F01"] == pytest.approx(2.5) and z["F04"] == pytest.approx(3.0)  # Z and Z + 0.5 m
    assert sys_c.fender_type == ["cylindrical", "spc", "spc", "cylindrical", "spc"]
    np.testing.assert_allclose(sys_c.fender_mu, [0.4, 0.2, 0.2, 0.4, 0.2])


def test_curve_padding_keeps_the_piecewise_linear_curve():
    x = np.array([0.0, 0.1, 0.3, 0.5])
    y = np.array([0.0, 2.0, 3.0, 7.0])
    xp, yp = _pad_piecewise(x, y, 7)
    assert len(xp) == 7 and np.all(np.diff(xp) > 0)
    q = np.linspace(0, 0.5, 101)
    np.testing.assert_allclose(np.interp(q, xp, yp), np.interp(q, x, y), atol=1e-12)


def test_cylindrical_fender_curve_is_unchanged_by_padding(sys_c):
    f01 = sys_c.fender_names.index("F01")  # OD 1.0 m, rated 1000 kN at 50 % deflection
    q = np.linspace(0.0, 0.55, 56)
    ref_d = np.array([0, 5, 10, 20, 30, 40, 50, 55]) / 100.0
    ref_r = np.array([0, 10, 19, 36, 53, 73, 100, 125]) / 100.0 * 1000e3
    np.testing.assert_allclose(np.interp(q, sys_c.fender_deflection[f01], sys_c.fender_reaction[f01]),
                               np.interp(q, ref_d, ref_r), rtol=1e-12)


def test_plans_select_their_lines(cfg, opt1):
    a = build_system(cfg, "a", opt1, 1.5, COG)
    b = build_system(cfg, "b", opt1, 1.5, COG)
    assert a.line_names == ["L1", "L2", "L3", "L4", "L5", "L6", "L8"]
    assert b.n_lines == 8 and "L7" in b.line_names and "L9" not in b.line_names
    assert a.meta["line_roles"][0] == "head" and b.meta["line_roles"][idx(b, "L7")] == "aft_breast"


def test_unknown_plan_and_plan_with_unknown_line_raise(cfg, opt1):
    with pytest.raises(KeyError, match="'z'"):
        build_system(cfg, "z", opt1, 1.5, COG)
    bad = copy.deepcopy(cfg)
    bad["mooring"]["plans"]["x"] = ["L1", "L42"]
    with pytest.raises(ValueError, match="L42"):
        build_system(bad, "x", opt1, 1.5, COG)


def test_bad_cog_and_missing_catalog_column_raise(cfg, opt1):
    with pytest.raises(ValueError, match="centreline"):
        build_system(cfg, "b", opt1, 1.5, (-2.0, 0.5, 10.5))
    row = opt1.drop("L7_pretension_kN")
    with pytest.raises(KeyError, match="L7_pretension_kN"):
        build_system(cfg, "b", row, 1.5, COG)


def test_mbl_between_table_diameters_scales_with_cross_section():
    from mooredsim.mooring.layout import mbl_for_diameter

    table = {64.0: 560.0, 68.0: 632.2, 72.0: 708.8, 75.0: 769.0}
    assert mbl_for_diameter(table, 68.0) == 632.2
    # the table is MBL = 0.1367 d² kN: an off-table 70 mm rope follows the same law
    assert mbl_for_diameter(table, 70.0) == pytest.approx(0.13672 * 70.0**2, rel=2e-3)
    assert mbl_for_diameter(table, 66.0) > 560.0
    with pytest.raises(ValueError, match=r"line L1: diameter 80.0 mm is outside mooring.mbl_table"):
        mbl_for_diameter(table, 80.0, "line L1")


def _assert_systems_identical(a, b):
    """Every field of two MooringSystems equal bit for bit (arrays: exact equality)."""
    import dataclasses

    for f in dataclasses.fields(a):
        va, vb = getattr(a, f.name), getattr(b, f.name)
        if f.name == "meta":
            assert va.keys() == vb.keys()
            for k in va:
                if isinstance(va[k], np.ndarray):
                    assert va[k].dtype == vb[k].dtype and np.array_equal(va[k], vb[k]), k
                else:
                    assert va[k] == vb[k], k
        elif isinstance(va, np.ndarray):
            assert va.dtype == vb.dtype and va.shape == vb.shape and np.array_equal(va, vb), f.name
        else:
            assert va == vb, f.name


@pytest.mark.parametrize("plan", ["a", "b", "c"])
def test_with_sea_level_is_build_system_bit_for_bit(cfg, opt1, plan):
    """with_sea_level (the catalog job's per-hour shortcut) equals a fresh build_system
    at the new sea level exactly (reference: build_system itself; tolerance: none), and
    the moved system differs from the original where the sea level enters."""
    from mooredsim.mooring.layout import with_sea_level

    base = build_system(cfg, plan, opt1, 0.37, COG)
    for sea in (-1.21, 0.0, 0.37, 2.9):
        moved = with_sea_level(base, cfg, sea, COG)
        _assert_systems_identical(moved, build_system(cfg, plan, opt1, sea, COG))
    moved = with_sea_level(base, cfg, 2.9, COG)
    assert moved.cog_rest_E[2] - base.cog_rest_E[2] == pytest.approx(2.9 - 0.37, abs=1e-12)
    assert base.meta["sea_level_m"] == 0.37  # the original is not modified
    assert not np.array_equal(moved.meta["line_rest_length"], base.meta["line_rest_length"])
