"""The CSV tables of a configuration: their keys, required columns and reader.

Each table is named in the configuration by a key ending in ``_table`` whose value is
a path (resolved against the workflow directory by :func:`mooredsim.config.validate_config`).
Every column is documented in ``config/README.md``.  Units are in the column names
(``_m``, ``_kN``, ``_deg``, ``_pct``); values stay in those I/O units here and are
converted to SI by the consumers (e.g. :func:`mooredsim.mooring.layout.build_system`).
"""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path

import pandas as pd

from mooredsim.conventions import HOUR_COLUMNS

#: the per-partition columns of an hourly forcing record (p = 1..3)
PARTITION_COLUMNS = tuple(c for c in HOUR_COLUMNS
                          if c.split("_")[0] in {"hm0", "tp", "dm", "spread", "gamma", "shape"})

#: table key path -> (id column or None, required columns)
TABLES: dict[tuple[str, ...], tuple[str | None, tuple[str, ...]]] = {
    ("berth", "pier", "caissons_table"): ("caisson", ("caisson", "x_start_m", "x_end_m", "y_face_m", "y_back_m")),
    ("berth", "bollards_table"): ("bollard", ("bollard", "caisson", "x_m", "y_m", "z_m", "swl_kN")),
    ("berth", "fenders_table"): ("fender", ("fender", "caisson", "type", "x_m", "face_y_m", "z_m", "height_m",
                                            "rated_reaction_kN", "friction_mu", "hung_from")),
    ("berth", "fender_curves_table"): (None, ("type", "deflection_pct", "reaction_pct")),
    ("ship", "fairleads_table"): ("fairlead", ("fairlead", "deck", "x_m", "y_m", "z_m")),
    ("mooring", "lines_table"): ("line", ("line", "role", "fairlead", "bollard")),
    ("mooring", "curves_table"): (None, ("curve", "strain", "tension_frac")),
    ("mooring", "mbl_table"): ("diameter_mm", ("diameter_mm", "mbl_kN")),
    ("hours_table",): ("hour_id", HOUR_COLUMNS),
    ("operability", "spectral_types_table"): ("st", ("st", "prob_occurrence_pct",
                                                     *PARTITION_COLUMNS,
                                                     "wind_speed_ms", "wind_dir_deg", "sea_level_m")),
    ("catalog", "table4_table"): ("item", ("item", "diameter_range115_mm", "diameter_opt1_mm",
                                           "pretension_range115_kN", "pretension_opt1_kN", "curve_range115",
                                           "curve_opt1", "hysteresis_range115_pct", "hysteresis_opt1_pct",
                                           "z_range115", "z_opt1_offset_m")),
}

#: string-valued columns (read as str, empty cells as "")
STRING_COLUMNS = {
    "caisson", "bollard", "fender", "type", "hung_from", "fairlead", "deck", "line", "role", "curve",
    "hour_id", "event", "start_time", "plan", "shape_1", "shape_2", "shape_3", "st", "description",
    "item", "diameter_range115_mm", "pretension_range115_kN", "curve_range115", "curve_opt1",
    "hysteresis_range115_pct", "z_range115",
}


#: table key path -> numeric columns that may be left empty (a partition that is absent,
#: an optional current, a Table 4 entry that does not apply to the row); every other
#: numeric cell must hold a finite number
BLANK_OK: dict[tuple[str, ...], frozenset[str]] = {
    ("hours_table",): frozenset({*PARTITION_COLUMNS, "current_speed_ms", "current_dir_deg"}),
    ("operability", "spectral_types_table"): frozenset(PARTITION_COLUMNS),
    ("catalog", "table4_table"): frozenset({"diameter_opt1_mm", "pretension_opt1_kN", "hysteresis_opt1_pct",
                                            "z_opt1_offset_m"}),
}

#: table key path -> column whose value groups the rows of one curve (tables without an id)
GROUP_COLUMN: dict[tuple[str, ...], str] = {
    ("berth", "fender_curves_table"): "type",
    ("mooring", "curves_table"): "curve",
}


def key_name(key: tuple[str, ...]) -> str:
    return ".".join(key)


def get_key(cfg: dict, key: tuple[str, ...]):
    node = cfg
    for k in key:
        if not isinstance(node, dict) or k not in node:
            return None
        node = node[k]
    return node


@lru_cache(maxsize=64)
def _read_csv_cached(path: str, mtime_ns: int) -> pd.DataFrame:
    head = pd.read_csv(path, nrows=0)
    dtype = {c: str for c in head.columns if c in STRING_COLUMNS}
    df = pd.read_csv(path, dtype=dtype, keep_default_na=True)
    for c in dtype:
        df[c] = df[c].fillna("").str.strip()
    return df


def read_csv(path) -> pd.DataFrame:
    """Read one configuration table (a copy: callers may modify it)."""
    p = Path(path)
    return _read_csv_cached(str(p), p.stat().st_mtime_ns).copy()


def table(cfg: dict, *key: str) -> pd.DataFrame:
    """The table named by ``key`` (e.g. ``table(cfg, "mooring", "lines_table")``) of a
    validated configuration, as a DataFrame."""
    path = get_key(cfg, tuple(key))
    if path is None:
        raise KeyError(f"configuration has no table key {'.'.join(key)}")
    return read_csv(path)
