"""Broken configurations are refused by name, before any job: a table of cases.

Each case breaks one thing in a copy of ``config/`` under ``tmp_path`` — a cell of a CSV
table, a YAML value, a physically impossible position or time step — and asserts that
``validate_config`` raises :class:`ConfigError` (not a ``TypeError`` / ``ValueError``
from deep inside: ``pytest.raises(ConfigError)`` lets any other exception through, so a
traceback fails the case) with a problem that names the file or key, the row and the
column.  ``ACCEPTED`` lists edits that must stay accepted, each with its reason, so that
the checks cannot pass by refusing everything.
"""

from __future__ import annotations

import copy
import csv
import shutil

import pytest
import yaml

from mooredsim.config import ConfigError, validate_config
from mooredsim.config.cli import main as check_config_main

from conftest import REPO


# ------------------------------------------------------------------ editing helpers
def _load_raw():
    with open(REPO / "config" / "config.yaml", encoding="utf-8") as fh:
        return yaml.safe_load(fh)


def _set_cell(path, row, col, value):
    """Set one cell of a CSV file as text.  ``row`` is the value of the first column
    (an id) or ``(group, k)``: the k-th row whose first column is ``group``."""
    with open(path, newline="", encoding="utf-8") as fh:
        rows = list(csv.reader(fh))
    head, body = rows[0], rows[1:]
    j = head.index(col)
    if isinstance(row, tuple):
        group, k = row
        idx = [i for i, r in enumerate(body) if r[0] == group][k]
    else:
        (idx,) = [i for i, r in enumerate(body) if r[0] == row]
    body[idx][j] = value
    with open(path, "w", newline="", encoding="utf-8") as fh:
        csv.writer(fh, lineterminator="\n").writerows([head, *body])


def _swap_rows(path, group, k):
    """Swap rows k and k+1 of a curve (the k-th and next rows of ``group``)."""
    with open(path, newline="", encoding="utf-8") as fh:
        rows = list(csv.reader(fh))
    idx = [i for i, r in enumerate(rows) if i and r[0] == group]
    a, b = idx[k], idx[k + 1]
    rows[a], rows[b] = rows[b], rows[a]
    with open(path, "w", newline="", encoding="utf-8") as fh:
        csv.writer(fh, lineterminator="\n").writerows(rows)


def _dup_row(path, row):
    with open(path, newline="", encoding="utf-8") as fh:
        rows = list(csv.reader(fh))
    (r,) = [r for r in rows[1:] if r[0] == row]
    rows.append(list(r))
    with open(path, "w", newline="", encoding="utf-8") as fh:
        csv.writer(fh, lineterminator="\n").writerows(rows)


def cell(file, row, col, value):
    def edit(base, cfg):
        _set_cell(base / "config" / file, row, col, value)
    return edit


def cells(*edits):
    def edit(base, cfg):
        for e in edits:
            e(base, cfg)
    return edit


def swap(file, group, k):
    def edit(base, cfg):
        _swap_rows(base / "config" / file, group, k)
    return edit


def dup(file, row):
    def edit(base, cfg):
        _dup_row(base / "config" / file, row)
    return edit


def key(path, value):
    """Set a YAML key (path as a tuple of keys / indices)."""
    def edit(base, cfg):
        node = cfg
        for k in path[:-1]:
            node = node[k]
        node[path[-1]] = value
    return edit


def level(factor, lvl, target, value):
    return key(("catalog", "factors", factor, "levels", lvl, target), value)


# ------------------------------------------------------------------ the case table
NAN, INF = float("nan"), float("inf")

#: id -> (edit, substrings one problem must contain)
REFUSED = {
    # --- table cells: blank / NaN / text / inf
    "fairlead x blank": (cell("fairleads.csv", "FB3", "x_m", ""),
                         ["ship.fairleads_table[FB3].x_m", "fairleads.csv", "line 4", "empty"]),
    "fairlead y text": (cell("fairleads.csv", "FS2", "y_m", "port"),
                        ["ship.fairleads_table[FS2].y_m", "fairleads.csv", "not a number", "'port'"]),
    "bollard z NaN": (cell("bollards.csv", "B03", "z_m", "NaN"),
                      ["berth.bollards_table[B03].z_m", "bollards.csv", "line 4", "NaN"]),
    "bollard swl text": (cell("bollards.csv", "B05", "swl_kN", "100 t"),
                         ["berth.bollards_table[B05].swl_kN", "bollards.csv", "not a number", "'100 t'"]),
    "bollard x inf": (cell("bollards.csv", "B01", "x_m", "inf"),
                      ["berth.bollards_table[B01].x_m", "bollards.csv", "not a finite number"]),
    "caisson x_end n/a": (cell("caissons.csv", "3", "x_end_m", "n/a"),
                          ["berth.pier.caissons_table[3].x_end_m", "caissons.csv", "line 4", "empty"]),
    "fender rated reaction blank": (cell("fenders.csv", "F02", "rated_reaction_kN", ""),
                                    ["berth.fenders_table[F02].rated_reaction_kN", "fenders.csv", "empty"]),
    "fender friction text": (cell("fenders.csv", "F04", "friction_mu", "high"),
                             ["berth.fenders_table[F04].friction_mu", "fenders.csv", "not a number"]),
    "fender curve reaction NaN": (cell("fender_curves.csv", ("spc", 3), "reaction_pct", "nan"),
                                  ["berth.fender_curves_table[spc].reaction_pct", "fender_curves.csv", "line 5",
                                   "empty"]),
    "fender curve deflection text": (cell("fender_curves.csv", ("cylindrical", 2), "deflection_pct", "10%"),
                                     ["berth.fender_curves_table[cylindrical].deflection_pct", "line 13",
                                      "not a number"]),
    "line curve strain blank": (cell("line_curves.csv", ("high_new", 2), "strain", ""),
                                ["mooring.curves_table[high_new].strain", "line_curves.csv", "line 4", "empty"]),
    "line curve tension text": (cell("line_curves.csv", ("low_used", 5), "tension_frac", "0.4x"),
                                ["mooring.curves_table[low_used].tension_frac", "line_curves.csv", "not a number"]),
    "MBL blank": (cell("line_mbl.csv", "72", "mbl_kN", ""),
                  ["mooring.mbl_table[72].mbl_kN", "line_mbl.csv", "line 4", "empty"]),
    "diameter text": (cell("line_mbl.csv", "68", "diameter_mm", "68mm"),
                      ["mooring.mbl_table[68mm].diameter_mm", "line_mbl.csv", "not a number"]),
    "hours hm0 text": (cell("hours.csv", "E2", "hm0_1_m", "0.5m"),
                       ["hours_table[E2].hm0_1_m", "hours.csv", "line 28", "not a number"]),
    "hours wind blank": (cell("hours.csv", "B1", "wind_speed_ms", ""),
                         ["hours_table[B1].wind_speed_ms", "hours.csv", "empty"]),
    "hours tp inf": (cell("hours.csv", "C2", "tp_1_s", "inf"),
                     ["hours_table[C2].tp_1_s", "hours.csv", "not a finite number"]),
    "hours index text": (cell("hours.csv", "A3", "hour_index", "two"),
                         ["hours_table[A3].hour_index", "hours.csv", "not a number"]),
    "spectral prob blank": (cell("spectral_types.csv", "ST2", "prob_occurrence_pct", ""),
                            ["operability.spectral_types_table[ST2].prob_occurrence_pct", "spectral_types.csv",
                             "empty"]),
    "spectral hm0 text": (cell("spectral_types.csv", "ST19", "hm0_2_m", "low"),
                          ["operability.spectral_types_table[ST19].hm0_2_m", "not a number"]),
    "table4 pretension text": (cell("table4.csv", "L3", "pretension_opt1_kN", "zero"),
                               ["catalog.table4_table[L3].pretension_opt1_kN", "table4.csv", "not a number"]),
    "line id blank": (cell("lines.csv", "L4", "line", ""),
                      ["mooring.lines_table", "lines.csv", "line 5", "empty id"]),
    # --- YAML NaN / inf
    "yaml depth .nan": (key(("berth", "depth_lwl_m"), NAN), ["berth.depth_lwl_m", "not a finite number"]),
    "yaml dt .nan": (key(("simulation", "dt_s"), NAN), ["simulation.dt_s", "not a finite number"]),
    "yaml midship .nan": (key(("ship", "midship_x_m"), NAN), ["ship.midship_x_m", "not a finite number"]),
    "yaml sensor .inf": (key(("ship", "sensor_ship_m", "x"), INF), ["ship.sensor_ship_m.x", "not a finite number"]),
    "yaml level .nan": (level(1, "low", "L3", NAN),
                        ["catalog.factors[1].levels.low.L3", "not a finite number"]),
    "yaml motion limit -.inf": (key(("operability", "motion_limits", "roll_deg"), -INF),
                                ["operability.motion_limits.roll_deg", "not a finite number"]),
    # --- physical plausibility: positions
    "fairlead 740 m from midship": (cell("fairleads.csv", "FB1", "x_m", "740.0"),
                                    ["ship.fairleads_table[FB1].x_m", "fairleads.csv", "outside the hull", "92.05"]),
    "fairlead outside the beam": (cell("fairleads.csv", "FS1", "y_m", "-14.0"),
                                  ["ship.fairleads_table[FS1].y_m", "outside the hull", "13.2"]),
    "fairlead under water": (cell("fairleads.csv", "FS3", "z_m", "3.0"),
                             ["ship.fairleads_table[FS3].z_m", "waterline"]),
    "sensor 500 m off the ship": (key(("ship", "sensor_ship_m", "y"), 500.0),
                                  ["ship.sensor_ship_m.y", "outside the hull"]),
    "sensor below the keel": (key(("ship", "sensor_ship_m", "z"), -2.0), ["ship.sensor_ship_m.z", "keel"]),
    "bollard below the sea bed": (cell("bollards.csv", "B04", "z_m", "-30.0"),
                                  ["berth.bollards_table[B04].z_m", "bollards.csv", "below the sea bed"]),
    "bollard below the deck": (cell("bollards.csv", "B04", "z_m", "2.0"),
                               ["berth.bollards_table[B04].z_m", "below the pier deck"]),
    "bollard off its caisson": (cell("bollards.csv", "B03", "x_m", "60.0"),
                                ["berth.bollards_table[B03].x_m", "not on its caisson 2"]),
    "fender below the sea bed": (cell("fenders.csv", "F03", "z_m", "-25.0"),
                                 ["berth.fenders_table[F03].z_m", "sea bed"]),
    "fender off its caisson": (cell("fenders.csv", "F02", "x_m", "100.0"),
                               ["berth.fenders_table[F02].x_m", "not on its caisson 2"]),
    "fender behind the wall": (cell("fenders.csv", "F05", "face_y_m", "-2.0"),
                               ["berth.fenders_table[F05].face_y_m", "in front of the berthing wall"]),
    "fender compressed beyond its standoff": (cell("fenders.csv", "F03", "height_m", "2.0"),
                                              ["berth.fenders_table[F03].height_m", "proud of the wall"]),
    "hanging fender on another caisson's bollard": (cell("fenders.csv", "F01", "hung_from", "B05"),
                                                    ["berth.fenders_table[F01].hung_from", "caisson 3"]),
    "caisson back in front of its face": (cell("caissons.csv", "2", "y_back_m", "0.0"),
                                          ["berth.pier.caissons_table[2].y_back_m", "behind the berthing face"]),
    "caisson beyond the pier": (cell("caissons.csv", "1", "x_end_m", "120.0"),
                                ["berth.pier.caissons_table[1].x_end_m", "outside the pier"]),
    "z offset puts a fender above the deck": (level(4, "lowered", "F04", 3.0),
                                              ["catalog.factors[4].levels.lowered.F04", "pier deck"]),
    # --- time step
    "dt 1.5 s": (key(("simulation", "dt_s"), 1.5), ["simulation.dt_s", "Nyquist", "1.047 s"]),
    "dt 0.9 s (stability only)": (key(("simulation", "dt_s"), 0.9), ["simulation.dt_s", "unstable", "ω_max"]),
    "dt 1e-6 s": (key(("simulation", "dt_s"), 1e-6), ["simulation.dt_s", "GiB"]),
    # --- curves
    "fender curve deflection not increasing": (swap("fender_curves.csv", "spc", 2),
                                               ["berth.fender_curves_table[spc].deflection_pct", "increase strictly"]),
    "line curve tension decreasing": (cell("line_curves.csv", ("high_used", 4), "tension_frac", "0.15"),
                                      ["mooring.curves_table[high_used].tension_frac", "line_curves.csv",
                                       "line 19", "increase strictly"]),
    "line curve not from 0": (cell("line_curves.csv", ("low_new", 0), "tension_frac", "0.01"),
                              ["mooring.curves_table[low_new]", "start at strain 0"]),
    "line curve short of MBL": (cells(cell("line_curves.csv", ("high_new", 11), "tension_frac", "0.93"),
                                      cell("line_curves.csv", ("high_new", 12), "tension_frac", "0.95")),
                                ["mooring.curves_table[high_new]", "reach the MBL"]),
    "fender curve not from 0": (cell("fender_curves.csv", ("cylindrical", 0), "reaction_pct", "5"),
                                ["berth.fender_curves_table[cylindrical]", "start at deflection 0"]),
    # --- line reach, MBL, pretension
    "line cannot reach its bollard (pretension above MBL)": (
        level(1, "very_high", "L7", 800),
        ["catalog.factors[1].levels.very_high.L7", "not below the MBL", "cannot reach its bollard"]),
    "negative MBL": (cell("line_mbl.csv", "64", "mbl_kN", "-560.0"), ["mooring.mbl_table[64].mbl_kN", "positive"]),
    "MBL falling with diameter": (cell("line_mbl.csv", "75", "mbl_kN", "700.0"),
                                  ["mooring.mbl_table[75].mbl_kN", "thinner"]),
    "negative pretension": (level(1, "low", "L5", -10), ["catalog.factors[1].levels.low.L5", "pretension"]),
    "diameter without MBL": (level(0, "thin", "L1", 66), ["catalog.factors[0].levels.thin.L1", "no MBL"]),
    # --- ids and cross references
    "duplicate bollard id": (dup("bollards.csv", "B02"), ["berth.bollards_table.bollard", "duplicate", "B02"]),
    "duplicate MBL diameter": (dup("line_mbl.csv", "68"), ["mooring.mbl_table.diameter_mm", "duplicate"]),
    "line on unknown bollard": (cell("lines.csv", "L3", "bollard", "B99"),
                                ["mooring.lines_table[L3].bollard", "lines.csv", "line 4", "B99"]),
    "line on unknown fairlead": (cell("lines.csv", "L8", "fairlead", "FX1"),
                                 ["mooring.lines_table[L8].fairlead", "FX1"]),
    "fender hung from unknown bollard": (cell("fenders.csv", "F04", "hung_from", "B42"),
                                         ["berth.fenders_table[F04].hung_from", "unknown bollard"]),
    "fender on unknown caisson": (cell("fenders.csv", "F05", "caisson", "9"),
                                  ["berth.fenders_table[F05].caisson", "unknown caisson"]),
    "plan names unknown line": (key(("mooring", "plans", "a"), ["L1", "L2", "L10"]),
                                ["mooring.plans.a", "L10"]),
    "plan names an unknown line while lines.csv has a bad id": (
        cells(cell("lines.csv", "L4", "line", ""), key(("mooring", "plans", "b"), ["L1", "L11"])),
        ["mooring.plans.b", "L11"]),
    # --- roles, decks, dates, frequencies
    "head line leading aft": (cell("lines.csv", "L1", "bollard", "B02"),
                              ["mooring.lines_table[L1].role", "lines.csv", "line 2", "leads forward", "B02"]),
    "aft spring leading aft": (cell("lines.csv", "L6", "bollard", "B11"),
                               ["mooring.lines_table[L6].role", "leads forward"]),
    "breast line running along the ship": (cell("lines.csv", "L7", "bollard", "B11"),
                                           ["mooring.lines_table[L7].role", "breast line", "9 m along"]),
    "unknown mooring deck": (cell("fairleads.csv", "FB2", "deck", "fore"),
                             ["ship.fairleads_table[FB2].deck", "unknown mooring deck"]),
    "bow-deck fairlead abaft midship": (cell("fairleads.csv", "FS4", "deck", "bow"),
                                        ["ship.fairleads_table[FS4].x_m", "bow deck", "abaft midship"]),
    "fender curve never at its rated reaction": (
        cells(cell("fender_curves.csv", ("cylindrical", 6), "reaction_pct", "90"),
              cell("fender_curves.csv", ("cylindrical", 7), "reaction_pct", "95")),
        ["berth.fender_curves_table[cylindrical].reaction_pct", "rated reaction"]),
    "event date not a calendar date": (key(("events", "A", "date"), "2020-02-30"),
                                       ["events.A.date", "calendar date"]),
    "hour starting off its event's clock": (cell("hours.csv", "E3", "start_time", "2020-02-18T21:00:00Z"),
                                            ["hours_table[E3].start_time", "hours.csv", "2020-02-18T19:00:00"]),
    "hour index not whole": (cell("hours.csv", "A2", "hour_index", "1.5"),
                             ["hours_table[A2].hour_index", "whole number"]),
    "spectra beyond the database": (key(("analysis", "f_max_hz"), 0.6),
                                    ["analysis.f_max_hz", "database's highest frequency", "0.4775 Hz"]),
    "every table broken at once": (
        cells(cell("fairleads.csv", "FB1", "z_m", ""), cell("bollards.csv", "B01", "z_m", "x"),
              cell("caissons.csv", "1", "y_face_m", ""), cell("fenders.csv", "F01", "z_m", "x"),
              cell("fender_curves.csv", ("spc", 1), "reaction_pct", ""), cell("lines.csv", "L1", "line", ""),
              cell("line_curves.csv", ("low_new", 1), "strain", "x"), cell("line_mbl.csv", "64", "mbl_kN", ""),
              cell("hours.csv", "A1", "sea_level_m", "x"), cell("spectral_types.csv", "ST1", "tp_1_s", "x"),
              cell("table4.csv", "L1", "diameter_opt1_mm", "x")),
        ["hours_table[A1].sea_level_m", "hours.csv", "line 2", "not a number"]),
    # --- probabilities
    "probabilities above 100 %": (cell("spectral_types.csv", "ST2", "prob_occurrence_pct", "99.5"),
                                  ["operability.spectral_types_table.prob_occurrence_pct", "sum to <= 100"]),
    "negative probability": (cell("spectral_types.csv", "ST4", "prob_occurrence_pct", "-0.06"),
                             ["operability.spectral_types_table.prob_occurrence_pct", ">= 0"]),
}


#: id -> (edit, reason it must be accepted)
ACCEPTED = {
    "default config": (cells(), "the study case"),
    "dt 0.5 s": (key(("simulation", "dt_s"), 0.5), "below the stability bound 0.78 s and the Nyquist bound 1.05 s"),
    "SPC curve with its buckling dip": (cells(), "fender_curves.csv's spc reaction falls 100 → 68 % between 35 "
                                                 "and 60 % deflection: buckling is real, only the deflection must "
                                                 "increase"),
    "empty third partition": (cells(), "hours.csv leaves partition 3 blank: an absent partition"),
    "probabilities summing below 100 %": (cells(), "Table 5 lists 5 of the spectral types (27.3 %)"),
    "table4 blank cells": (cells(), "a line has no hysteresis, a fender no diameter"),
    "IMU on the bridge": (key(("ship", "sensor_ship_m", "z"), 26.0), "below the windage-profile top 30.4 m"),
    "fairlead at the stern end": (cell("fairleads.csv", "FS2", "x_m", "-85.0"),
                                  "within the 12.55 m overhang beyond the aft perpendicular"),
    "stern line almost abeam": (cells(), "L9 runs 2.5 m aft over 11 m across: a stern line leads aft, nothing more"),
    "hour start times with an offset": (cell("hours.csv", "E1", "start_time", "2020-02-18T18:00:00+01:00"),
                                        "the same instant as 17:00 UTC"),
}


@pytest.fixture
def base(tmp_path):
    shutil.copytree(REPO / "config", tmp_path / "config")
    return tmp_path


def _refusal(base, edit):
    cfg = _load_raw()
    edit(base, cfg)
    with pytest.raises(ConfigError) as info:  # a TypeError / ValueError escapes and fails
        validate_config(cfg, base_dir=base)
    return info.value.problems


@pytest.mark.parametrize("case", list(REFUSED), ids=list(REFUSED))
def test_broken_config_is_refused_by_name(base, case):
    edit, expect = REFUSED[case]
    probs = _refusal(base, edit)
    assert any(all(e in p for e in expect) for p in probs), (expect, probs)


@pytest.mark.parametrize("case", list(ACCEPTED), ids=list(ACCEPTED))
def test_plausible_config_is_accepted(base, case):
    edit, _reason = ACCEPTED[case]
    cfg = _load_raw()
    edit(base, cfg)
    out = validate_config(cfg, base_dir=base)
    assert out["simulation"]["dt_s"] == cfg["simulation"]["dt_s"]


def test_quick_config_is_accepted(base):
    cfg = _load_raw()
    with open(REPO / "config" / "quick.yaml", encoding="utf-8") as fh:
        quick = yaml.safe_load(fh)
    from mooredsim.config import merge

    out = validate_config(merge(cfg, quick), base_dir=base)
    assert out["simulation"]["duration_s"] == 600.0


def test_quick_config_with_a_tiny_step_is_refused_by_its_memory(base):
    """600 + 60 s at 1e-6 s: 6.6e8 steps, ≈ 190 GiB of arrays for one run."""
    from mooredsim.config import merge

    with open(REPO / "config" / "quick.yaml", encoding="utf-8") as fh:
        quick = yaml.safe_load(fh)
    cfg = merge(_load_raw(), quick)
    cfg["simulation"]["dt_s"] = 1e-6
    with pytest.raises(ConfigError) as info:
        validate_config(cfg, base_dir=base)
    assert any(p.startswith("simulation.dt_s") and "6.6e+08 steps" in p for p in info.value.problems)


def test_the_time_step_bound_follows_the_fenders(base):
    """The stability bound is derived, not a constant: stiffer fenders (rated reaction
    ×4 → ω ×≈2) refuse a step the study case accepts."""
    cfg = _load_raw()
    cfg["simulation"]["dt_s"] = 0.5
    validate_config(copy.deepcopy(cfg), base_dir=base)
    for fid in ("F01", "F02", "F03", "F04", "F05"):
        _set_cell(base / "config" / "fenders.csv", fid, "rated_reaction_kN", "4000.0")
    with pytest.raises(ConfigError) as info:
        validate_config(cfg, base_dir=base)
    assert any(p.startswith("simulation.dt_s") and "unstable" in p for p in info.value.problems)


def test_rk4_has_the_wider_stability_limit(base):
    """1.0 s is unstable for velocity Verlet (ω h < 2) but not for RK4 (ω h < 2√2), and
    still samples the database's 3 rad/s (π / 3 = 1.047 s)."""
    cfg = _load_raw()
    cfg["simulation"]["dt_s"] = 1.0
    with pytest.raises(ConfigError, match=r"simulation\.dt_s: unstable.*verlet"):
        validate_config(copy.deepcopy(cfg), base_dir=base)
    cfg["simulation"]["integrator"] = "rk4"
    assert validate_config(cfg, base_dir=base)["simulation"]["integrator"] == "rk4"


def test_negative_current_speed_is_refused(base):
    path = base / "config" / "hours.csv"
    with open(path, newline="", encoding="utf-8") as fh:
        rows = list(csv.reader(fh))
    rows[0] += ["current_speed_ms", "current_dir_deg"]
    for r in rows[1:]:
        r += ["0.1", "45.0"]
    rows[3][-2] = "-0.2"  # A3
    with open(path, "w", newline="", encoding="utf-8") as fh:
        csv.writer(fh, lineterminator="\n").writerows(rows)
    probs = _refusal(base, cells())
    assert any("hours_table[A3].current_speed_ms" in p and "hours.csv" in p for p in probs), probs


def test_check_config_cli_names_a_yaml_nan(tmp_path, capsys):
    """``mooredsim check-config`` on an overlay with ``.nan``: exit 1, the key named."""
    over = tmp_path / "nan.yaml"
    over.write_text("simulation:\n  duration_s: .nan\n", encoding="utf-8")
    rc = check_config_main([str(REPO / "config" / "config.yaml"), str(over), "--base-dir", str(REPO)])
    out = capsys.readouterr().out
    assert rc == 1
    assert "simulation.duration_s: not a finite number" in out


def test_check_config_cli_names_a_broken_cell(base, capsys):
    _set_cell(base / "config" / "bollards.csv", "B07", "y_m", "west")
    rc = check_config_main([str(base / "config" / "config.yaml"), "--base-dir", str(base)])
    out = capsys.readouterr().out
    assert rc == 1
    assert "berth.bollards_table[B07].y_m (config/bollards.csv, line 8): not a number (value 'west')" in out


def test_snakefile_refuses_a_broken_table_at_dag_time(base, tmp_path):
    """The workflow stops while parsing (``--list``), naming the file and the row."""
    from conftest import run_snakemake

    _set_cell(base / "config" / "fairleads.csv", "FB3", "x_m", "740.0")
    over = tmp_path / "over.yaml"
    over.write_text(yaml.safe_dump({"ship": {"fairleads_table": str(base / "config" / "fairleads.csv")}}))
    proc = run_snakemake(["--list"], tmp_path / "wd", check=False,
                         configfiles=[REPO / "config" / "config.yaml", over])
    out = proc.stdout + proc.stderr
    assert proc.returncode != 0
    assert "ship.fairleads_table[FB3].x_m" in out and "fairleads.csv, line 4" in out and "outside the hull" in out
    assert "Traceback" not in out
