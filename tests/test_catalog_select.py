"""Sub-catalog, optimum, Table 4 ranges and truth recovery (mooredsim.catalog.select).

References: the paper's Section 3.1 protocol (per-hour 95th percentile of the joint BHA
on event E, union over hours; optimum over A, C, D, E) applied by hand to small skill
tables whose answer is known by construction.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
import xarray as xr

from mooredsim.catalog import scenarios
from mooredsim.catalog.select import (SelectionError, nearest_config, parameter_ranges,
                                      rank_configurations, subcatalog, truth_recovery)


def _skill(bha, nrmse, hours, events):
    bha = np.asarray(bha, float)
    return xr.Dataset(
        {"joint_bha": (("config", "hour"), bha), "joint_nrmse": (("config", "hour"), np.asarray(nrmse, float)),
         "joint_corr": (("config", "hour"), np.full(bha.shape, 0.5))},
        coords={"config": np.arange(bha.shape[0]), "hour": hours, "event": ("hour", events)})


def test_subcatalog_takes_scores_strictly_above_the_hourly_95th_percentile():
    # 100 configurations, 2 hours of E: hour 1 ranks configs by id, hour 2 in reverse;
    # numpy's 95th percentile of 0..99 is 94.05, so ids 95..99 (hour 1) and 0..4 (hour 2).
    n = 100
    bha = np.stack([np.arange(n) / n, (n - 1 - np.arange(n)) / n], axis=1)
    sk = _skill(bha, np.zeros_like(bha), ["E1", "E2"], ["E", "E"])
    members = subcatalog(sk, "E", 95.0)
    assert members["config_id"].tolist() == [0, 1, 2, 3, 4, 95, 96, 97, 98, 99]
    assert (members["n_hours_selected"] == 1).all()


def test_subcatalog_ignores_other_events_and_failed_runs():
    bha = np.array([[0.9, 0.1], [0.8, 0.99], [np.nan, 0.5], [0.1, 0.2]])
    sk = _skill(bha, np.zeros_like(bha), ["E1", "B1"], ["E", "B"])
    # on E1 the finite scores are 0.9, 0.8, 0.1: the 50th percentile is 0.8 → only config 0
    assert subcatalog(sk, "E", 50.0)["config_id"].tolist() == [0]
    with pytest.raises(SelectionError, match="events \\['Z'\\]"):
        subcatalog(sk, "Z")


def test_optimum_is_max_mean_bha_with_ties_broken_by_nrmse():
    bha = np.array([[0.7, 0.9, 0.0], [0.8, 0.8, 0.0], [0.8, 0.8, 1.0], [0.95, 0.2, 1.0]])
    nrmse = np.array([[0.3, 0.3, 9], [0.2, 0.4, 9], [0.1, 0.2, 9], [0.1, 0.1, 9]])
    sk = _skill(bha, nrmse, ["A1", "E1", "B1"], ["A", "E", "B"])
    r = rank_configurations(sk, ["A", "E"])
    # means over A1, E1: 0.8, 0.8, 0.8, 0.575 → configs 0,1,2 tie; nRMSE 0.3, 0.3, 0.15
    assert r["config_id"].tolist() == [2, 0, 1, 3]
    assert r["rank"].tolist() == [1, 2, 3, 4]
    assert r.loc[0, "mean_joint_bha"] == pytest.approx(0.8, abs=1e-12)
    # the validation hour B1 never enters; restricting the candidates works
    assert rank_configurations(sk, ["A", "E"], candidates=[3, 1])["config_id"].tolist() == [1, 3]


def test_optimum_excludes_configurations_with_an_unscored_hour():
    bha = np.array([[0.99, np.nan], [0.5, 0.5]])
    sk = _skill(bha, np.zeros_like(bha), ["A1", "E1"], ["A", "E"])
    assert rank_configurations(sk, ["A", "E"])["config_id"].tolist() == [1]


def test_parameter_ranges_in_table4_form():
    cat = pd.DataFrame({"config_id": [0, 1, 2, 3], "L7_pretension_kN": [50, 100, 180, 200],
                        "L7_curve": ["low_new", "high_new", "low_new", "low_used"]})
    t = parameter_ranges(cat, [1, 2], optimum_id=2).set_index("parameter")
    assert t.loc["L7_pretension_kN", "range_subcatalog"] == "100–180"
    assert t.loc["L7_pretension_kN", "range_catalog"] == "50–200"
    assert t.loc["L7_curve", "range_subcatalog"] == "high_new;low_new"
    assert t.loc["L7_pretension_kN", "optimum"] == 180
    with pytest.raises(SelectionError, match="\\[9\\]"):
        parameter_ranges(cat, [9])


def test_nearest_config_and_truth_recovery_rank():
    cat = pd.DataFrame({"config_id": [0, 1, 2], "L7_pretension_kN": [0.0, 100.0, 200.0],
                        "L7_curve": ["a", "b", "a"]})
    # 120 kN, curve "a": distances 0.6+0, 0.1+1, 0.4+0 → config 2
    cid, dist, ignored = nearest_config(cat, {"L7_pretension_kN": 120.0, "L7_curve": "a"})
    assert (cid, ignored) == (2, []) and dist == pytest.approx(0.4)
    with pytest.raises(SelectionError, match="L9_x"):
        nearest_config(cat, {"L9_x": 1})
    ranking = pd.DataFrame({"rank": [1, 2, 3], "config_id": [1, 2, 0]})
    res = truth_recovery({"L7": {"pretension_kN": 200.0, "curve": "a"}}, cat, ranking,
                         pd.DataFrame({"config_id": [1, 2]}), optimum_id=1)
    assert res["truth_nearest_config_id"] == 2 and res["truth_in_catalog"]
    assert res["truth_nearest_rank"] == 2 and res["truth_nearest_in_subcatalog"]
    assert set(res["optimum_parameters_differing_from_truth"]) == {"L7_pretension_kN", "L7_curve"}


def test_aggregated_parameters_of_two_partitions():
    # Hm0 = √(0.6² + 0.8²) = 1.0; Tp of the larger partition; energy-weighted mean
    # direction of 180° (m0 ∝ 0.64) and 90° (m0 ∝ 0.36): atan2(0.36, -0.64) = 150.64°
    hour = {"hour_id": "E1", "partitions": [
        {"hm0_m": 0.6, "tp_s": 5.0, "dm_deg": 90.0}, {"hm0_m": 0.8, "tp_s": 8.5, "dm_deg": 180.0}]}
    agg = scenarios.aggregated_parameters(hour)
    assert agg["hm0_m"] == pytest.approx(1.0, rel=1e-12)
    assert agg["tp_s"] == 8.5
    assert agg["dm_deg"] == pytest.approx(np.degrees(np.arctan2(0.36, -0.64)), abs=1e-9)
    j = scenarios.jonswap_hour(hour)
    assert j["partitions"] == [{"hm0_m": pytest.approx(1.0), "tp_s": 8.5, "dm_deg": pytest.approx(agg["dm_deg"]),
                                "spread_deg": 20.0, "gamma": 3.3, "shape": "jonswap"}]
    assert hour["partitions"][0]["hm0_m"] == 0.6  # input untouched


def test_elastic_row_zeroes_pretension_and_hysteresis_only():
    row = {"config_id": 7, "L1_pretension_kN": 50, "L1_diameter_mm": 68, "F01_hysteresis_pct": 20,
           "F04_z_offset_m": 0.5}
    e = scenarios.elastic_row(row)
    assert e == {"config_id": 7, "L1_pretension_kN": 0.0, "L1_diameter_mm": 68, "F01_hysteresis_pct": 0.0,
                 "F04_z_offset_m": 0.5}


def test_fig8_red_filled_hours_are_those_where_the_elastic_mooring_beats_the_jonswap_in_bha_and_corr():
    """Paper Fig. 8 caption and Section 3.1: "2 h of event B stand out (red filled
    symbols) … better than scenario 1 in BHA and CORR (not so in nRMSE)".  Scores built so
    that B2 and B4 qualify, B3 wins in BHA only, B1 in neither, E1 in both but is not the
    validation event, B5 has a failed elastic run (NaN)."""
    from matplotlib.colors import to_rgba

    from mooredsim.plots.catalog import fig8_figure

    hours = ["B1", "B2", "B3", "B4", "B5", "E1"]
    events = ["B", "B", "B", "B", "B", "E"]
    bha = [[0.7] * 6,
           [0.5, 0.4, 0.4, 0.45, 0.5, 0.4],
           [0.4, 0.5, 0.5, 0.50, np.nan, 0.5]]
    corr = [[0.7] * 6,
            [0.6, 0.5, 0.6, 0.50, 0.5, 0.5],
            [0.5, 0.6, 0.5, 0.55, np.nan, 0.6]]
    sc = xr.Dataset({"joint_bha": (("config", "hour"), np.asarray(bha)),
                     "joint_corr": (("config", "hour"), np.asarray(corr)),
                     "joint_nrmse": (("config", "hour"), np.full((3, 6), 0.3))},
                    coords={"config": [0, 1, 2], "hour": hours, "event": ("hour", events)})
    assert scenarios.outstanding_hours(sc, "B") == ["B2", "B4"]
    assert scenarios.outstanding_hours(sc.sel(config=[0, 1]), "B") == []
    fig = fig8_figure(sc, scenarios.SCENARIOS, highlight=["B2", "B4"])
    red = [c for ax in fig.axes for c in ax.collections
           if len(c.get_facecolors()) and np.allclose(c.get_facecolors()[0], to_rgba("red"))]
    assert len(red) == 3 * 3 and all(len(c.get_offsets()) == 2 for c in red)  # 3 panels × 3 scenarios
    summ = scenarios.validation_summary(pd.DataFrame(columns=["hour_id", "event", "source", *scenarios.METRICS]),
                                        sc, sc.sel(config=[0]), 99, "B")
    assert summ["fig8_outstanding_hours"]["hours"] == ["B2", "B4"]
