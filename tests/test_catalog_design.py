"""The catalog of unknown-parameter configurations (paper Section 2.3.1, Tables 3-4)."""

from __future__ import annotations

import copy

import numpy as np
import pandas as pd
import pytest

from mooredsim.catalog.design import (build_catalog, catalog_row, catalog_size, find_config,
                                      level_values, selected_config_ids)
from mooredsim.config import load_config

from conftest import REPO

LINES = [f"L{i}" for i in range(1, 10)]
FENDERS = ["F01", "F02", "F03", "F04", "F05"]


@pytest.fixture(scope="module")
def cfg():
    return load_config(REPO / "config" / "config.yaml", base_dir=REPO)


@pytest.fixture(scope="module")
def cat(cfg):
    return build_catalog(cfg)


def value_columns(df):
    return [c for c in df.columns if c != "config_id" and not c.endswith("_level")]


def test_catalog_has_648_unique_configurations(cat):
    assert len(cat) == 648  # Section 2.3.1
    assert list(cat["config_id"]) == list(range(648))
    assert not cat.duplicated(subset=value_columns(cat)).any()


def test_catalog_columns_cover_every_line_and_fender(cat):
    for ln in LINES:
        for col in ("diameter_mm", "pretension_kN", "curve"):
            assert f"{ln}_{col}" in cat.columns
    for f in FENDERS:
        assert f"{f}_hysteresis_pct" in cat.columns
    assert {c for c in cat.columns if c.endswith("_z_offset_m")} == {"F01_z_offset_m", "F04_z_offset_m"}


def test_catalog_uses_exactly_the_values_of_table3(cat):
    d = set(np.unique(cat[[f"{ln}_diameter_mm" for ln in LINES]].to_numpy()))
    assert d == {64, 68, 72, 75}
    p = set(np.unique(cat[[f"{ln}_pretension_kN" for ln in LINES]].to_numpy()))
    assert p == {0, 20, 30, 50, 60, 70, 100, 120, 150, 180, 200}
    c = set(np.unique(cat[[f"{ln}_curve" for ln in LINES]].to_numpy()))
    assert c == {"high_new", "high_used", "low_new", "low_used"}
    h = set(np.unique(cat[[f"{f}_hysteresis_pct" for f in FENDERS]].to_numpy()))
    assert h == {0, 10, 20}
    z = set(np.unique(cat[["F01_z_offset_m", "F04_z_offset_m"]].to_numpy()))
    assert z == {-0.5, 0.0, 0.5}


def test_catalog_contains_table4_opt1_line_by_line(cfg, cat):
    cid = find_config(cat, cfg["catalog"]["reference"]["opt1"])
    assert cid == 310
    row = catalog_row(cat, cid)
    t4 = pd.read_csv(cfg["catalog"]["table4_table"]).set_index("item")
    for ln in LINES[:8]:  # Table 4 lists L1-L8
        assert row[f"{ln}_diameter_mm"] == t4.loc[ln, "diameter_opt1_mm"], ln
        assert row[f"{ln}_pretension_kN"] == t4.loc[ln, "pretension_opt1_kN"], ln
        assert row[f"{ln}_curve"].startswith(t4.loc[ln, "curve_opt1"]), ln  # "low" elasticity
    for f in FENDERS:
        assert row[f"{f}_hysteresis_pct"] == t4.loc[f, "hysteresis_opt1_pct"], f
    assert row["F01_z_offset_m"] == t4.loc["F01", "z_opt1_offset_m"] == 0.0
    assert row["F04_z_offset_m"] == t4.loc["F04", "z_opt1_offset_m"] == 0.5


def test_opt1_lies_within_table4_range115(cfg, cat):
    row = catalog_row(cat, find_config(cat, cfg["catalog"]["reference"]["opt1"]))
    t4 = pd.read_csv(cfg["catalog"]["table4_table"]).set_index("item")
    for ln in LINES[:8]:
        for col, rcol in (("diameter_mm", "diameter_range115_mm"), ("pretension_kN", "pretension_range115_kN")):
            lo, hi = (float(x) for x in t4.loc[ln, rcol].split("-"))
            assert lo <= row[f"{ln}_{col}"] <= hi, (ln, col)


def test_config_id_is_row_major_with_last_factor_fastest(cfg, cat):
    levels = [list(f["levels"]) for f in cfg["catalog"]["factors"]]
    names = [f["name"] for f in cfg["catalog"]["factors"]]
    r = catalog_row(cat, 1)
    assert [r[f"{n}_level"] for n in names] == [lv[0] for lv in levels[:-1]] + [levels[-1][1]]
    # id = sum(index_k * prod(sizes after k))
    sizes = [len(lv) for lv in levels]
    for cid in (0, 17, 310, 647):
        r = catalog_row(cat, cid)
        idx = [levels[k].index(r[f"{n}_level"]) for k, n in enumerate(names)]
        assert int(np.ravel_multi_index(idx, sizes)) == cid


def test_find_config_flat_spec_and_errors(cat):
    spec = {"L7_diameter_mm": 75, "L7_pretension_kN": 180, "L1_curve": "low_new", "F01_hysteresis_pct": 20,
            "F04_z_offset_m": 0.5, "L1_diameter_mm": 68}
    assert find_config(cat, spec) == 310
    with pytest.raises(LookupError, match="configurations match"):
        find_config(cat, {"L1": {"diameter_mm": 68}})  # ambiguous: 216 rows
    with pytest.raises(LookupError, match="no configuration"):
        find_config(cat, {"L7": {"pretension_kN": 175}})
    with pytest.raises(KeyError, match="L99_diameter_mm"):
        find_config(cat, {"L99": {"diameter_mm": 68}})


def test_level_mapping_missing_a_target_raises_naming_it(cfg):
    f = copy.deepcopy(cfg["catalog"]["factors"][0])
    del f["levels"]["thick"]["L4"]
    with pytest.raises(ValueError, match=r"'diameter' level 'thick'.*L4"):
        level_values(f, LINES)


def test_catalog_size_and_subset(cfg):
    assert catalog_size(cfg) == 3 * 6 * 4 * 3 * 3 == 648
    assert selected_config_ids(cfg) == list(range(648))
    q = load_config(REPO / "config" / "config.yaml", REPO / "config" / "quick.yaml", base_dir=REPO)
    assert selected_config_ids(q) == [0, 310, 647]
