"""Hourly forcing records: the table format shared by ``config/hours.csv`` and a
measurement campaign's ``forcing.csv``.

Columns are exactly :data:`mooredsim.conventions.HOUR_COLUMNS` (plus the optional
``current_speed_ms``, ``current_dir_deg``): ``hour_id`` (e.g. ``"E1"``), ``event``,
``hour_index`` (0..n-1 over the whole campaign), ``start_time`` (ISO 8601),
``plan``, and per wave partition p = 1..3 ``hm0_p_m`` (m), ``tp_p_s`` (s),
``dm_p_deg`` (nautical, coming from, clockwise from N), ``spread_p_deg`` (deg),
``gamma_p`` (JONSWAP peak enhancement, -), ``shape_p`` (``jonswap`` | ``pm`` | ``tma``),
then ``wind_speed_ms`` (m/s at 10 m), ``wind_dir_deg`` (coming from), ``sea_level_m``
(above LWL).  A partition whose ``hm0`` is empty or 0 is absent.  Units and
directions: ``docs/conventions.md``.
"""

from __future__ import annotations

from typing import Mapping

import pandas as pd

from mooredsim.config.errors import ConfigError
from mooredsim.conventions import HOUR_COLUMNS

OPTIONAL_COLUMNS = ("current_speed_ms", "current_dir_deg")
PARTITION_KEYS = (("hm0_m", "hm0_{p}_m"), ("tp_s", "tp_{p}_s"), ("dm_deg", "dm_{p}_deg"),
                  ("spread_deg", "spread_{p}_deg"), ("gamma", "gamma_{p}"), ("shape", "shape_{p}"))
_STR_COLS = ("hour_id", "event", "start_time", "plan", "shape_1", "shape_2", "shape_3")


def read_hours(path) -> pd.DataFrame:
    """Read and check an hourly forcing table.

    Returns a DataFrame with the columns of ``HOUR_COLUMNS`` (and the optional current
    columns when present), ``hour_index`` as int, strings stripped, empty partition
    cells as NaN / "".  Raises :class:`ConfigError` naming the file, row and column
    for a missing or unknown column or a bad value (Hm0 < 0, direction outside
    [0, 360), unknown shape …).
    """
    from mooredsim.config.tables import BLANK_OK
    from mooredsim.config.validate import cell_problems, hour_problems

    head = pd.read_csv(path, nrows=0)
    missing = [c for c in HOUR_COLUMNS if c not in head.columns]
    extra = [c for c in head.columns if c not in HOUR_COLUMNS and c not in OPTIONAL_COLUMNS]
    problems = []
    if missing:
        problems.append(f"{path}: missing column(s) {missing}")
    if extra:
        problems.append(f"{path}: unknown column(s) {extra}")
    if problems:
        raise ConfigError(problems)
    df = pd.read_csv(path, dtype={c: str for c in _STR_COLS})
    for c in _STR_COLS:
        df[c] = df[c].fillna("").str.strip()
    numeric = [c for c in (*HOUR_COLUMNS, *OPTIONAL_COLUMNS) if c in df.columns and c not in _STR_COLS]
    bad = cell_problems(df, numeric, BLANK_OK[("hours_table",)],
                        lambda i, c: f"{path}[{df['hour_id'].iloc[i]}].{c} (line {i + 2})")
    if bad:
        raise ConfigError([f"{w}: {what} (value {v!r})" for w, what, v in bad])
    if df["hour_index"].isna().any():
        raise ConfigError(f"{path}.hour_index: empty value")
    df["hour_index"] = df["hour_index"].astype(int)
    dup = df["hour_id"][df["hour_id"].duplicated()].tolist()
    if dup:
        problems.append(f"{path}.hour_id: duplicate id(s) (value {dup!r})")
    hour_problems(df, str(path), lambda w, what, v=None, **_: problems.append(f"{w}: {what} (value {v!r})"))
    if problems:
        raise ConfigError(problems)
    cols = [*HOUR_COLUMNS, *[c for c in OPTIONAL_COLUMNS if c in df.columns]]
    return df[cols]


def row_partitions(row: Mapping, what: str = "row") -> list[dict]:
    """The wave partitions p = 1..3 of a table row (``hm0_p_m``, ``tp_p_s``, …): a partition
    whose Hm0 is empty or 0 is absent; a present one with an empty field raises, naming
    ``what`` and the column."""
    parts = []
    for p in (1, 2, 3):
        hm0 = row.get(f"hm0_{p}_m")
        if hm0 is None or pd.isna(hm0) or float(hm0) == 0.0:
            continue
        rec = {}
        for key, col in PARTITION_KEYS:
            v = row.get(col.format(p=p))
            if v is None or (not isinstance(v, str) and pd.isna(v)):
                raise ValueError(f"{what}: partition {p} has hm0 but no {col.format(p=p)}")
            rec[key] = str(v) if key == "shape" else float(v)
        parts.append(rec)
    return parts


def hour_record(row: Mapping) -> dict:
    """One table row → the hourly forcing dict the forcing effects read
    (:class:`mooredsim.effects.base.EffectContext.hour`).

    ``{"hour_id", "event", "hour_index", "plan", "start_time", "partitions": [{"hm0_m",
    "tp_s", "dm_deg", "spread_deg", "gamma", "shape"}, ...], "wind_speed_ms",
    "wind_dir_deg", "sea_level_m"}`` plus ``current_speed_ms`` / ``current_dir_deg``
    when present.  Units as in the column names (directions in degrees, nautical
    coming-from; the forcing converts them with ``mooredsim.conventions``).
    """
    parts = row_partitions(row, f"hour {row.get('hour_id')}")
    out = {
        "hour_id": str(row["hour_id"]),
        "event": str(row["event"]),
        "hour_index": int(row["hour_index"]),
        "plan": str(row["plan"]),
        "start_time": str(row["start_time"]),
        "partitions": parts,
        "wind_speed_ms": float(row["wind_speed_ms"]),
        "wind_dir_deg": float(row["wind_dir_deg"]),
        "sea_level_m": float(row["sea_level_m"]),
    }
    for c in OPTIONAL_COLUMNS:
        v = row.get(c)
        if v is not None and not pd.isna(v):
            out[c] = float(v)
    return out


def selected_hours(cfg: Mapping) -> pd.DataFrame:
    """The hours of a validated configuration to run: all rows of ``hours_table``, or
    those listed in ``hours_subset`` (by ``hour_id``, in table order)."""
    df = read_hours(cfg["hours_table"])
    subset = cfg.get("hours_subset")
    if subset:
        df = df[df["hour_id"].isin(list(subset))]
    return df.reset_index(drop=True)
