"""Load and validate a measurement-campaign folder (format: ``docs/measurements.md``).

:func:`scan_campaign` reads everything it can and records every problem found as a
:class:`~mooredsim.campaign.format.Problem`; it never raises for bad content.
:func:`load_campaign` calls it and raises :class:`~mooredsim.campaign.format.CampaignError`
listing every error when there is one, keeping warnings in ``Campaign.problems``.

Processing of a motion file, in order:

1. columns and units against the manifest (and the netCDF ``units`` attributes);
2. time stamps: finite, strictly increasing (duplicates and steps back are errors),
   sampling interval against the manifest ``sampling_rate_hz`` (1 % tolerance); stamps
   are snapped to the uniform grid ``t0 + k / fs`` (deviations above 10 % of a sample are
   reported, above :data:`MAX_SNAP_FRACTION` of a sample they are an error: the axis is
   not uniform) and missing stamps become gaps; a netCDF file with a ``time``
   coordinate that disagrees with ``time_s`` is an error;
3. gaps (NaN, empty cells or missing stamps), per channel: interior gaps of at most
   ``max_gap_s`` are interpolated linearly (warning); longer gaps split the record into
   segments (warning), gaps at either end are trimmed (warning); pieces shorter than
   :data:`MIN_SEGMENT_S` are dropped (warning);
4. a record whose gap-free duration is below ``min_duration_s`` is an error;
5. each segment is resampled to ``dt_s`` by :func:`~mooredsim.campaign.format.resample_uniform`
   (anti-aliasing FIR), its start snapped forward to the next sample of the model grid
   ``t0 + j·dt_s`` (dropping at most ``down − 1`` native samples, where
   ``up/down = fs_out/fs_in`` in lowest terms);
6. conversion to SI (degrees → radians) and the record layout of
   :func:`~mooredsim.campaign.format.make_record`.
"""

from __future__ import annotations

import dataclasses
import fnmatch
import math
import os
import zoneinfo
from pathlib import Path

import jsonschema
import numpy as np
import pandas as pd
import xarray as xr
import yaml

from mooredsim.campaign.format import (
    FILE_UNITS,
    FORCING_COLUMNS,
    FORCING_NAME,
    MANIFEST_NAME,
    MOTION_COLUMNS,
    MOTION_EXTENSIONS,
    MOTION_FILE_COLUMN,
    PLAUSIBLE_ABS,
    TIME_COLUMN,
    WARNING_CHECKS,
    Campaign,
    CampaignError,
    Problem,
    canonical_unit,
    file_table_to_record,
    load_schema,
    rational_ratio,
    resample_uniform,
    suggest,
)
from mooredsim.campaign.plausibility import (
    EPOCH_FORMAT,
    EPOCH_MIN_S,
    HELD_FRACTION,
    channel_findings,
    gravity_leakage_means,
    held_fraction,
    parse_start_time,
)
from mooredsim.conventions import CHANNEL_NAMES, CHANNELS

#: default: longest gap interpolated, s (a few IMU dropouts; far below wave periods)
DEFAULT_MAX_GAP_S = 2.0
#: default: a record must hold at least this much gap-free data, s ("much shorter than an hour")
DEFAULT_MIN_DURATION_S = 3000.0
#: gap-free pieces shorter than this are dropped (too short for zero-crossing statistics), s
MIN_SEGMENT_S = 30.0
#: a time stamp further than this fraction of a sample from the uniform grid is an
#: error (the axis is not uniform: a rate change or a wrong rate); closer ones are
#: clock jitter, snapped to the grid (a warning above 0.1 of a sample)
MAX_SNAP_FRACTION = 0.25
#: cells read as missing values in motion CSV files
_NA_CELLS = ["", "nan", "NaN", "NA"]
#: at most this many positions are listed in one message
_LIST_MAX = 5


class _Problems(list):
    def add(self, severity, file, row, column, message, check=None):
        self.append(Problem(severity, str(file), None if row is None else int(row), column, message, check))

    def has_error(self, file=None) -> bool:
        return any(p.severity == "error" and (file is None or p.file == file) for p in self)


def _rows(rows) -> str:
    rows = [int(r) for r in rows]
    s = ", ".join(str(r) for r in rows[:_LIST_MAX])
    return s + (f" … ({len(rows)} in all)" if len(rows) > _LIST_MAX else "")


# --------------------------------------------------------------------------- manifest
def _read_manifest(folder: Path, probs: _Problems) -> dict | None:
    path = folder / MANIFEST_NAME
    if not path.is_file():
        probs.add("error", MANIFEST_NAME, None, None, f"missing: every campaign folder needs a {MANIFEST_NAME}")
        return None
    try:
        manifest = yaml.safe_load(path.read_text(encoding="utf-8"))
    except yaml.YAMLError as err:
        probs.add("error", MANIFEST_NAME, None, None, f"not valid YAML: {err}")
        return None
    if not isinstance(manifest, dict):
        probs.add("error", MANIFEST_NAME, None, None, "must be a YAML mapping (key: value)")
        return None
    schema = load_schema("manifest")
    validator = jsonschema.Draft202012Validator(schema)
    for err in sorted(validator.iter_errors(manifest), key=lambda e: list(e.absolute_path)):
        key = ".".join(str(p) for p in err.absolute_path) or None
        msg = err.message
        if err.validator == "additionalProperties":
            allowed = list(err.schema.get("properties", {}))
            extra = [k for k in err.instance if k not in allowed]
            msg += "".join(suggest(k, allowed) for k in extra)
        probs.add("error", MANIFEST_NAME, None, key, msg)
    tz = manifest.get("time_zone")
    if isinstance(tz, str) and tz:
        try:
            zoneinfo.ZoneInfo(tz)
        except (zoneinfo.ZoneInfoNotFoundError, ValueError):
            probs.add("error", MANIFEST_NAME, None, "time_zone", f"unknown IANA time zone {tz!r} (e.g. 'UTC', 'Atlantic/Canary')")
    fmt = manifest.get("start_time_format")
    if isinstance(fmt, str) and fmt != EPOCH_FORMAT:
        lacking = [what for what, codes in (("year", ("%Y", "%y")), ("month", ("%m", "%b", "%B")),
                                            ("day", ("%d",)), ("hour", ("%H", "%I")))
                   if not any(c in fmt for c in codes)]
        if lacking:
            probs.add("error", MANIFEST_NAME, None, "start_time_format",
                      f"{fmt!r} gives no {', '.join(lacking)}: a strptime format with year, month, day and hour "
                      f"(e.g. '%d/%m/%Y %H:%M') or {EPOCH_FORMAT!r}")
    channels = manifest.get("channels")
    if isinstance(channels, list):
        seen = set()
        for i, ch in enumerate(channels):
            if not isinstance(ch, dict) or "column" not in ch:
                continue
            col, unit = str(ch["column"]), ch.get("units")
            key = f"channels[{i}]"
            if col in seen:
                probs.add("error", MANIFEST_NAME, None, key, f"channel {col!r} declared twice")
            seen.add(col)
            if col not in FILE_UNITS:
                probs.add("error", MANIFEST_NAME, None, key,
                          f"{col!r} is not a channel of the format{suggest(col, MOTION_COLUMNS)}; "
                          f"expected {list(MOTION_COLUMNS)}")
                continue
            cu = canonical_unit(unit)
            if cu != FILE_UNITS[col]:
                probs.add("error", MANIFEST_NAME, None, key,
                          f"channel {col!r} declared in {unit!r}; the format requires {FILE_UNITS[col]!r}"
                          + (" (columns ending in _deg are degrees: convert radians once, ×180/π)"
                             if col.endswith("_deg") and cu == "rad" else ""))
        for col in MOTION_COLUMNS:
            if col not in seen:
                probs.add("error", MANIFEST_NAME, None, "channels", f"channel {col!r} is not declared")
    return manifest


def _manifest_tz(manifest):
    try:
        return zoneinfo.ZoneInfo(str(manifest.get("time_zone", "UTC"))) if manifest else zoneinfo.ZoneInfo("UTC")
    except (zoneinfo.ZoneInfoNotFoundError, ValueError):
        return zoneinfo.ZoneInfo("UTC")


# --------------------------------------------------------------------------- forcing
def _read_forcing(folder: Path, name: str, tz, probs: _Problems, time_format: str | None = None) -> pd.DataFrame | None:
    path = folder / name
    if not path.is_file():
        probs.add("error", name, None, None, "missing: the hourly forcing table is required")
        return None
    try:
        raw = pd.read_csv(path, dtype=str, keep_default_na=False, skipinitialspace=True)
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as err:
        probs.add("error", name, None, None, f"cannot be read as CSV: {err}")
        return None
    raw.columns = [str(c).strip() for c in raw.columns]
    cols = list(raw.columns)
    extra = [c for c in cols if c not in FORCING_COLUMNS]
    for c in FORCING_COLUMNS:
        if c not in cols:
            probs.add("error", name, None, c, f"column {c!r} is missing{suggest(c, extra)}")
    for c in extra:
        probs.add("note", name, None, c, f"column {c!r} is not part of the format, kept as text"
                  f"{suggest(c, [x for x in FORCING_COLUMNS if x not in cols])}", "extra_column")
    if len(set(cols)) != len(cols):
        probs.add("error", name, None, None, f"duplicated column names: {sorted({c for c in cols if cols.count(c) > 1})}")
        return None
    schema = load_schema("forcing")["columns"]
    out = pd.DataFrame(index=raw.index)
    for c in cols:
        spec = schema.get(c)
        vals = raw[c].astype(str).str.strip()
        if spec is None:
            out[c] = vals
            continue
        kind = spec["type"]
        empty = vals == ""
        if kind in ("number", "integer"):
            num = pd.to_numeric(vals.where(~empty, None), errors="coerce")
            bad = (~empty) & num.isna()
            for r in np.flatnonzero(bad.to_numpy()):
                probs.add("error", name, r + 1, c, f"{vals.iloc[r]!r} is not a number")
            if kind == "integer":
                nonint = (~num.isna()) & (num != np.round(num))
                for r in np.flatnonzero(nonint.to_numpy()):
                    probs.add("error", name, r + 1, c, f"{vals.iloc[r]!r} is not an integer")
            for bound, op, word in (("minimum", np.less, "below"), ("maximum", np.greater, "above"),
                                    ("exclusive_minimum", np.less_equal, "not above")):
                if bound in spec:
                    viol = (~num.isna()) & op(num, spec[bound])
                    for r in np.flatnonzero(viol.to_numpy()):
                        probs.add("error", name, r + 1, c, f"{num.iloc[r]} is {word} the allowed {bound.replace('_', ' ')} {spec[bound]}"
                                  + (f" {spec['units']}" if "units" in spec else ""))
            out[c] = num.astype(float)
        elif kind == "datetime":
            stamps = []
            for r, v in enumerate(vals):
                if v == "":
                    stamps.append(pd.NaT)
                    continue
                ts, why = parse_start_time(v, tz, time_format)
                if ts is None:
                    probs.add("error", name, r + 1, c, why, "time_format")
                stamps.append(pd.NaT if ts is None else ts)
            out[c] = pd.Series(pd.to_datetime(stamps, utc=True), index=raw.index).dt.tz_convert(tz)
            st = out[c]
            dup = st.duplicated(keep=False) & st.notna()
            for v in sorted(set(st[dup])):
                rows = np.flatnonzero((st == v).to_numpy()) + 1
                probs.add("error", name, int(rows[1]), c, f"start time {v.isoformat()} appears in rows {_rows(rows)}: "
                          f"one ship cannot record two hours at once", "duplicate_start_time")
        else:
            out[c] = vals
        if spec.get("required"):
            for r in np.flatnonzero(empty.to_numpy()):
                probs.add("error", name, r + 1, c, "empty cell: this column is required")
        if spec.get("unique"):
            dup = vals.duplicated(keep=False) & ~empty
            for v in sorted(set(vals[dup])):
                rows = np.flatnonzero((vals == v).to_numpy()) + 1
                probs.add("error", name, int(rows[1]), c, f"value {v!r} appears in rows {_rows(rows)}; it must be unique")
    # partitions: tp and dm needed when hm0 > 0
    for p in (1, 2, 3):
        h = f"hm0_{p}_m"
        if h not in out:
            continue
        present = out[h].fillna(0.0) > 0
        for c, spec in schema.items():
            if spec.get("partition") == p and spec.get("required_with_partition") and c in out:
                missing = present & (raw[c].astype(str).str.strip() == "")
                for r in np.flatnonzero(missing.to_numpy()):
                    probs.add("error", name, r + 1, c, f"empty cell: partition {p} is present ({h} > 0) and needs {c}")
    if "hour_index" in out:
        out["hour_index"] = out["hour_index"].astype("Int64") if out["hour_index"].isna().any() else out["hour_index"].astype(int)
    return out


# --------------------------------------------------------------------------- motion files
def _read_motion_table(path: Path, rel: str, manifest_units: dict, probs: _Problems):
    """Columns → float arrays (file units), the channels present; None when unusable.

    Every problem is recorded; a missing channel is an error but the other channels
    are still returned, so that their problems are reported too."""
    kind = MOTION_EXTENSIONS.get(path.suffix.lower())
    table: dict[str, np.ndarray] = {}
    if kind == "csv":
        try:
            raw = pd.read_csv(path, skipinitialspace=True, keep_default_na=False, na_values=_NA_CELLS)
        except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as err:
            probs.add("error", rel, None, None, f"cannot be read as CSV: {err}")
            return None
        raw.columns = [str(c).strip() for c in raw.columns]
        names = list(raw.columns)
        for c in names:
            if c not in MOTION_COLUMNS:
                continue
            if pd.api.types.is_numeric_dtype(raw[c]):  # fast path: every cell a number or empty
                table[c] = raw[c].to_numpy(dtype=float)
                continue
            vals = raw[c].astype(str).str.strip()
            empty = vals.isin(_NA_CELLS) | raw[c].isna().to_numpy()
            num = pd.to_numeric(vals.where(~empty, None), errors="coerce")
            bad = np.flatnonzero(((~empty) & num.isna()).to_numpy())
            if bad.size:
                probs.add("error", rel, bad[0] + 1, c, f"{vals.iloc[bad[0]]!r} is not a number "
                          f"(non-numeric cells in rows {_rows(bad + 1)})")
            table[c] = num.to_numpy(dtype=float)
        units = dict(manifest_units)
    elif kind == "netcdf":
        try:
            ds = xr.open_dataset(path, decode_times=False, decode_timedelta=False)
        except (OSError, ValueError) as err:
            probs.add("error", rel, None, None, f"cannot be read as netCDF: {err}")
            return None
        with ds:
            names = list(ds.variables)
            units = {}
            for c in names:
                if c not in MOTION_COLUMNS:
                    continue
                var = ds[c]
                if var.ndim != 1:
                    probs.add("error", rel, None, c, f"variable must be 1-D along time, has dims {var.dims}")
                    continue
                table[c] = np.asarray(var.values, dtype=float)
                unit = var.attrs.get("units")
                if unit is None:
                    probs.add("error", rel, None, c, f"variable has no 'units' attribute (expected {FILE_UNITS[c]!r})")
                    continue
                units[c] = unit
                mu = manifest_units.get(c)
                if mu is not None and canonical_unit(mu) != canonical_unit(unit):
                    probs.add("error", rel, None, c, f"units attribute {unit!r} disagrees with the manifest ({mu!r})")
            other = ds.variables.get("time")
            if TIME_COLUMN in table and other is not None and other.ndim == 1 and other.size == table[TIME_COLUMN].size:
                try:
                    t_other = np.asarray(other.values, dtype=float)
                except (TypeError, ValueError):
                    t_other = None
                if t_other is None or not np.allclose(t_other, table[TIME_COLUMN], rtol=0, atol=1e-6):
                    probs.add("error", rel, None, TIME_COLUMN,
                              f"the file has two time axes that disagree: {TIME_COLUMN!r} and 'time' "
                              f"(units {other.attrs.get('units')!r}); keep only {TIME_COLUMN!r} (s from the hour's start)")
                    return None
            names = [c for c in names if c != "time" or other is None or other.ndim != 1]
    else:
        probs.add("error", rel, None, None, f"unknown motion-file type {path.suffix!r}: use .csv or .nc")
        return None
    extra = [c for c in names if c not in MOTION_COLUMNS]
    for c in MOTION_COLUMNS:
        if c not in names:
            probs.add("error", rel, None, c, f"channel {c!r} is missing{suggest(c, extra)}")
    for c in extra:
        close = suggest(c, [x for x in MOTION_COLUMNS if x not in names])
        probs.add("note", rel, None, c,
                  f"column {c!r} is not a channel of the format and is ignored{close}", "extra_column")
    for c, u in units.items():
        if c in table and canonical_unit(u) != FILE_UNITS[c] and kind == "netcdf":
            probs.add("error", rel, None, c, f"given in {u!r}; the format requires {FILE_UNITS[c]!r}"
                      + (" (variables ending in _deg are degrees)" if c.endswith("_deg") else ""))
    if TIME_COLUMN not in table:
        return None
    n = {c: table[c].size for c in table}
    if len(set(n.values())) != 1:
        probs.add("error", rel, None, None, f"variables have different lengths: {n}")
        return None
    return table


def _nan_runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """(start, stop) index pairs (stop exclusive) of the True runs of ``mask``."""
    if not mask.any():
        return []
    d = np.diff(np.concatenate(([0], mask.astype(np.int8), [0])))
    return list(zip(np.flatnonzero(d == 1), np.flatnonzero(d == -1)))


def _process_motion(table, rel, hour_id, fs_nominal, dt_s, max_gap_s, min_duration_s, probs: _Problems,
                    *, start_epoch_s=None, time_reference="hour_start", lpp_m=None, hm0_m=None,
                    gravity_compensated=None, resample=True):
    """Validate time, gaps and plausibility, interpolate / split, resample; (record, segments) or None.

    ``start_epoch_s``: the hour's start_time as Unix time (s), used when the manifest
    declares ``time_s_reference: unix_epoch``.  With ``resample=False`` every check runs
    but no record is built (returns None)."""
    t = table[TIME_COLUMN]
    n = t.size
    if n < 2:
        probs.add("error", rel, None, TIME_COLUMN, f"record has {n} sample(s)")
        return None
    bad_t = np.flatnonzero(~np.isfinite(t))
    if bad_t.size:
        probs.add("error", rel, bad_t[0] + 1, TIME_COLUMN, f"missing or non-finite time stamps in rows {_rows(bad_t + 1)}")
        return None
    if time_reference == "unix_epoch":
        if start_epoch_s is None:
            probs.add("error", rel, None, TIME_COLUMN, "time_s_reference: unix_epoch needs the hour's start_time, "
                      "which is missing or invalid", "epoch_time")
            return None
        t = t - float(start_epoch_s)
    elif t[0] >= EPOCH_MIN_S:
        when = pd.Timestamp(float(t[0]) / (1e3 if t[0] > 4.1e9 else 1.0), unit="s", tz="UTC").isoformat()
        probs.add("error", rel, 1, TIME_COLUMN,
                  f"time_s starts at {t[0]:.10g}: Unix epoch time stamps ({when})? time_s counts seconds from the "
                  f"hour's start_time; subtract it, or declare time_s_reference: unix_epoch in manifest.yaml",
                  "epoch_time")
        return None
    dtv = np.diff(t)
    back = np.flatnonzero(dtv < 0)
    dup = np.flatnonzero(dtv == 0)
    if back.size:
        probs.add("error", rel, back[0] + 2, TIME_COLUMN,
                  f"time stamps go backwards (non-monotonic) at rows {_rows(back + 2)}")
    if dup.size:
        probs.add("error", rel, dup[0] + 2, TIME_COLUMN, f"duplicated time stamps at rows {_rows(dup + 2)}")
    if back.size or dup.size:
        return None
    dt_file = float(np.median(dtv))
    fs_file = 1.0 / dt_file
    fs = fs_file
    if fs_nominal is not None:
        if abs(fs_file - fs_nominal) > 0.01 * fs_nominal:
            probs.add("error", rel, None, TIME_COLUMN,
                      f"median sampling interval {dt_file:.6g} s ({fs_file:.6g} Hz) disagrees with the stated "
                      f"sampling_rate_hz = {fs_nominal:g} (manifest sensor.sampling_rate_hz)")
            return None
        fs = float(fs_nominal)
    try:
        up, down = rational_ratio(fs, 1.0 / dt_s)
    except ValueError as err:
        probs.add("error", rel, None, TIME_COLUMN, str(err))
        return None
    t0 = float(t[0])
    if t0 < -1.0 or t[-1] > 3600.0 + 120.0:
        probs.add("warning", rel, None, TIME_COLUMN,
                  f"time_s runs from {t0:g} to {t[-1]:g} s; it should count seconds from the hour's start_time",
                  "time_range")
    k = np.rint((t - t0) * fs).astype(np.int64)
    jitter = np.abs(t - t0 - k / fs)
    if np.any(np.diff(k) == 0):
        r = int(np.flatnonzero(np.diff(k) == 0)[0]) + 2
        probs.add("error", rel, r, TIME_COLUMN, f"two time stamps fall on the same {1 / fs:g}-s sample (irregular sampling)")
        return None
    if jitter.max() > MAX_SNAP_FRACTION / fs:
        r = int(np.argmax(jitter)) + 1
        probs.add("error", rel, r, TIME_COLUMN,
                  f"time stamps are not on a uniform {fs:g}-Hz grid: row {r} is {jitter.max():.3g} s "
                  f"({jitter.max() * fs:.2f} of a sample) off it (a rate change, or a wrong sampling rate)")
        return None
    if jitter.max() > 0.1 / fs:
        r = int(np.argmax(jitter)) + 1
        probs.add("warning", rel, r, TIME_COLUMN,
                  f"time stamps deviate from the uniform {fs:g}-Hz grid by up to {jitter.max():.3g} s; snapped to the grid",
                  "time_jitter")
    n_grid = int(k[-1]) + 1
    row_of = np.full(n_grid, -1, dtype=np.int64)
    row_of[k] = np.arange(n)
    missing_t = row_of < 0
    for a, b in _nan_runs(missing_t):
        how = ("interpolated linearly" if (b - a) / fs <= max_gap_s + 1e-9
               else f"longer than max_gap_s = {max_gap_s:g} s: record split into segments")
        probs.add("note", rel, int(row_of[a - 1]) + 2, TIME_COLUMN,
                  f"time stamps missing from t = {t0 + a / fs:g} s for {(b - a) / fs:g} s ({b - a} samples), "
                  f"a gap in every channel: {how}", "gap")
    held = held_fraction(table, CHANNELS)
    if held > HELD_FRACTION:
        probs.add("warning", rel, None, None,
                  f"in {held:.0%} of the rows every channel repeats the previous row: the data hold about "
                  f"{fs * (1 - held):.2g} Hz of information written at {fs:g} Hz (manifest sampling_rate_hz)",
                  "held_samples")
    long_mask = np.zeros(n_grid, dtype=bool)
    data = {}
    leakage = gravity_leakage_means(table, gravity_compensated)
    for c in CHANNELS:
        if c not in table:  # reported by _read_motion_table; check the other channels
            continue
        x = np.full(n_grid, np.nan)
        x[k] = table[c]
        lim = PLAUSIBLE_ABS[c]
        findings = channel_findings(c, table[c], fs, lpp_m=lpp_m, hm0_m=hm0_m,
                                    gravity_compensated=gravity_compensated,
                                    expected_mean=(leakage.get(c, 0.0) if gravity_compensated is False
                                                   else (0.0, leakage.get(c, 0.0))))
        for severity, check, row, msg in findings:
            probs.add(severity, rel, row, c, msg, check)
        sharper = {f[1] for f in findings} & {"displacement_scale", "yaw_heading", "gravity_in_acc", "dead_channel"}
        big = np.flatnonzero(np.abs(table[c]) > lim)
        if big.size and not sharper:
            probs.add("warning", rel, big[0] + 1, c, f"|value| above the plausible {lim:g} {FILE_UNITS[c]} in rows "
                      f"{_rows(big + 1)}: check the units", "implausible_magnitude")
        nanmask = ~np.isfinite(x)
        if nanmask.all():
            probs.add("error", rel, None, c, "channel holds no value", "empty_channel")
            continue
        good = np.flatnonzero(~nanmask)
        for a, b in _nan_runs(nanmask):
            length_s = (b - a) / fs
            row = int(row_of[a]) + 1 if row_of[a] >= 0 else int(row_of[a - 1]) + 2
            where = f"gap of {b - a} sample(s) ({length_s:g} s) from t = {t0 + a / fs:g} s"
            # a gap made only of missing time stamps is reported once, on time_s
            add = ((lambda msg: None) if missing_t[a:b].all()
                   else (lambda msg: probs.add("note", rel, row, c, msg, "gap")))
            if a == 0 or b == n_grid:
                add(f"{where} at the {'start' if a == 0 else 'end'} of the record: trimmed")
                long_mask[a:b] = True
            elif length_s <= max_gap_s + 1e-9:
                add(f"{where} interpolated linearly (≤ max_gap_s = {max_gap_s:g} s)")
                idx = np.arange(a, b)
                x[a:b] = np.interp(idx, good, x[good])
            else:
                add(f"{where} longer than max_gap_s = {max_gap_s:g} s: record split into segments")
                long_mask[a:b] = True
        data[c] = x
    if len(data) < len(CHANNELS) or probs.has_error(rel):
        return None
    # segments on the native grid, starts snapped to the model grid
    n_out = int(k[-1] * up // down) + 1
    out = np.full((len(CHANNEL_NAMES), n_out), np.nan)
    seg_id = np.full(n_out, -1, dtype=np.int64)
    pieces = []
    for a, b in _nan_runs(~long_mask):
        a2 = int(math.ceil(a / down) * down)
        if (b - a2) / fs < MIN_SEGMENT_S:
            probs.add("note", rel, int(row_of[a]) + 1 if row_of[a] >= 0 else None, None,
                      f"gap-free piece from t = {t0 + a / fs:g} s of {(b - a) / fs:g} s is shorter than "
                      f"{MIN_SEGMENT_S:g} s and is dropped", "gap")
            continue
        j0 = a2 * up // down
        m = min((b - 1 - a2) * up // down + 1, n_out - j0)
        if resample:
            stack = np.vstack([data[c][a2:b] for c in CHANNELS])
            y = resample_uniform(stack, fs, 1.0 / dt_s, axis=1)
            m = min(y.shape[1], m)
            out[:, j0:j0 + m] = y[:, :m]
        seg_id[j0:j0 + m] = len(pieces)
        pieces.append((j0, j0 + m))
    valid_s = sum(b - a for a, b in pieces) * dt_s
    if valid_s < min_duration_s:
        probs.add("error", rel, None, None, f"record holds {valid_s:g} s of gap-free data, less than "
                  f"min_duration_s = {min_duration_s:g} s", "short_record")
        return None
    if not resample:
        return None
    time = t0 + np.arange(n_out) * dt_s
    table_out = {CHANNELS[i]: out[i] for i in range(len(CHANNELS))}
    attrs = {"hour_id": hour_id, "source_file": rel, "source_sampling_rate_hz": fs, "dt_s": dt_s,
             "max_gap_s": max_gap_s, "n_segments": len(pieces)}
    record = file_table_to_record(table_out, time, attrs=attrs)
    record = record.assign_coords(segment=("time", seg_id))
    segments = [record.isel(time=slice(a, b)) for a, b in pieces]
    return record, segments


def read_motion_file(path, dt_s: float, *, sampling_rate_hz: float | None = None,
                     max_gap_s: float = DEFAULT_MAX_GAP_S, min_duration_s: float = DEFAULT_MIN_DURATION_S):
    """One motion file (CSV or netCDF, the columns of the format) read and processed
    exactly as :func:`scan_campaign` processes a campaign's (steps 1–6 of the module
    docstring, the same functions): ``(record, segments, problems)``.

    The time axis is the file's ``time_s`` column / variable — never an assumed rate:
    the sampling rate is the median interval of the stamps, checked against
    ``sampling_rate_hz`` when given (a campaign's manifest ``sensor.sampling_rate_hz``,
    1 % tolerance) and against a netCDF ``time`` coordinate when the file has one.  A
    missing, non-finite, non-monotonic or non-uniform time axis is an error.  Units
    are those of the format (a netCDF variable's ``units`` attribute is checked).
    Raises :class:`CampaignError` listing every error, each naming the file; warnings
    are returned in ``problems``.
    """
    if not (dt_s > 0):
        raise ValueError(f"dt_s must be positive, got {dt_s}")
    path = Path(path)
    rel = str(path)
    probs = _Problems()
    if not path.is_file():
        probs.add("error", rel, None, None, "motion file does not exist")
        raise CampaignError(list(probs))
    fs = None if sampling_rate_hz is None else float(sampling_rate_hz)
    if fs is not None and not (fs > 0 and math.isfinite(fs)):
        raise ValueError(f"sampling_rate_hz must be positive, got {sampling_rate_hz}")
    table = _read_motion_table(path, rel, {}, probs)
    res = None
    if table is not None and not probs.has_error():  # e.g. time_s in ms: no rate to process with
        res = _process_motion(table, rel, path.stem, fs, float(dt_s), float(max_gap_s), float(min_duration_s), probs)
    elif not probs.has_error():
        probs.add("error", rel, None, TIME_COLUMN, f"no time axis: the file has no {TIME_COLUMN!r} column / variable")
    if res is None or probs.has_error():
        raise CampaignError(list(probs))
    record, segments = res
    return record, segments, list(probs)


# --------------------------------------------------------------------------- campaign
def _motion_files_on_disk(folder: Path, forcing_name: str) -> set[str]:
    found = set()
    for root, dirs, files in os.walk(folder):
        dirs[:] = [d for d in dirs if not d.startswith(".")]
        for f in files:
            if f.startswith(".") or Path(f).suffix.lower() not in MOTION_EXTENSIONS:
                continue
            rel = Path(root, f).relative_to(folder).as_posix()
            if rel != forcing_name:
                found.add(rel)
    return found


def scan_campaign(folder, dt_s: float, *, max_gap_s: float = DEFAULT_MAX_GAP_S,
                  min_duration_s: float = DEFAULT_MIN_DURATION_S, lpp_m: float | None = None,
                  resample: bool = True) -> Campaign:
    """Read and check a campaign folder; every problem (errors included) in ``problems``.

    Parameters
    ----------
    folder : path of the campaign folder.
    dt_s : model time step, s (config ``simulation.dt_s``); records are resampled to it.
    max_gap_s : interior gaps up to this length (s) are interpolated, longer ones split.
    min_duration_s : a record with less gap-free data (s) is an error.
    lpp_m : ship length between perpendiculars, m (config ``ship.lpp_m``), for the
        line-break bound on surge and sway; the manifest's ``ship.lpp_m`` takes precedence.
    resample : False to run every check without building the records (``records`` and
        ``segments`` empty): the configuration check at workflow start.

    Warnings matched by an entry of the manifest ``accept`` list carry its reason in
    ``Problem.accepted``.  Records of files with errors are left out.  Never raises for
    bad content; raises ValueError for bad arguments.
    """
    if not (dt_s > 0):
        raise ValueError(f"dt_s must be positive, got {dt_s}")
    if not (max_gap_s >= 0):
        raise ValueError(f"max_gap_s must be ≥ 0, got {max_gap_s}")
    if not (min_duration_s >= 0):
        raise ValueError(f"min_duration_s must be ≥ 0, got {min_duration_s}")
    folder = Path(folder)
    probs = _Problems()
    if not folder.is_dir():
        probs.add("error", str(folder), None, None, "campaign folder does not exist")
        return Campaign(str(folder), {}, pd.DataFrame(columns=list(FORCING_COLUMNS)), {}, {}, list(probs))
    manifest = _read_manifest(folder, probs)
    tz = _manifest_tz(manifest)
    forcing_name = str((manifest or {}).get("forcing_file", FORCING_NAME))
    time_format = (manifest or {}).get("start_time_format")
    forcing = _read_forcing(folder, forcing_name, tz, probs, time_format if isinstance(time_format, str) else None)
    manifest_units = {}
    fs_nominal = None
    ship = (manifest or {}).get("ship") or {}
    if isinstance(ship, dict) and isinstance(ship.get("lpp_m"), (int, float)) and ship["lpp_m"] > 0:
        lpp_m = float(ship["lpp_m"])
    sensor = (manifest or {}).get("sensor") or {}
    gravity_compensated = sensor.get("gravity_compensated") if isinstance(sensor, dict) else None
    time_reference = (manifest or {}).get("time_s_reference", "hour_start")
    if manifest:
        for ch in manifest.get("channels") or []:
            if isinstance(ch, dict) and "column" in ch:
                manifest_units[str(ch["column"])] = ch.get("units")
        rate = (manifest.get("sensor") or {}).get("sampling_rate_hz")
        if isinstance(rate, (int, float)) and rate > 0:
            fs_nominal = float(rate)
    records, segments = {}, {}
    on_disk = _motion_files_on_disk(folder, forcing_name)
    referenced = set()
    if forcing is not None and MOTION_FILE_COLUMN in forcing and "hour_id" in forcing:
        for r, (hid, mf) in enumerate(zip(forcing["hour_id"], forcing[MOTION_FILE_COLUMN])):
            frow = forcing.iloc[r]
            if mf == "":
                probs.add("error", forcing_name, r + 1, MOTION_FILE_COLUMN, f"hour {hid!r} has no motion file")
                continue
            rel = Path(mf).as_posix()
            referenced.add(rel)
            path = folder / rel
            if not path.is_file():
                probs.add("error", forcing_name, r + 1, MOTION_FILE_COLUMN,
                          f"motion file {rel!r} of hour {hid!r} does not exist{suggest(rel, sorted(on_disk))}")
                continue
            table = _read_motion_table(path, rel, manifest_units, probs)
            if table is None or any(p.severity == "error" and p.file == rel and p.column == TIME_COLUMN
                                    for p in probs):
                continue  # no time axis to process with (e.g. time_s in ms)
            res = _process_motion(table, rel, hid, fs_nominal, dt_s, max_gap_s, min_duration_s, probs,
                                  start_epoch_s=_epoch_s(frow.get("start_time")), time_reference=time_reference,
                                  lpp_m=lpp_m, hm0_m=_total_hm0(frow), gravity_compensated=gravity_compensated,
                                  resample=resample)
            if res is not None:
                records[hid], segments[hid] = res
    for rel in sorted(on_disk - referenced):
        probs.add("error", rel, None, None, f"motion file without a forcing row: no row of {forcing_name} names it in "
                  f"{MOTION_FILE_COLUMN}")
    if forcing is None:
        forcing = pd.DataFrame(columns=list(FORCING_COLUMNS))
    problems = _apply_acceptances(list(probs), (manifest or {}).get("accept"))
    return Campaign(str(folder), manifest or {}, forcing, records, segments, problems)


def _epoch_s(ts) -> float | None:
    if ts is None or pd.isna(ts):
        return None
    return float(pd.Timestamp(ts).timestamp())


def _total_hm0(row) -> float | None:
    """Total significant wave height of a forcing row, m (root sum of squares of the partitions)."""
    vals = [row.get(f"hm0_{p}_m") for p in (1, 2, 3)]
    vals = [float(v) for v in vals if v is not None and np.isfinite(v)]
    if not vals:
        return None
    return float(np.sqrt(np.sum(np.square(vals))))


def _apply_acceptances(problems: list[Problem], entries) -> list[Problem]:
    """Mark the warnings matched by the manifest ``accept`` entries as accepted (with the
    entry's reason); an entry that matches no warning is a note (a stale acceptance)."""
    if not isinstance(entries, list) or not entries:
        return problems
    used = [False] * len(entries)
    out = []
    for p in problems:
        if p.severity == "warning":
            for i, e in enumerate(entries):
                if not isinstance(e, dict) or e.get("check") != p.check or not e.get("reason"):
                    continue
                if "file" in e and not fnmatch.fnmatchcase(p.file, str(e["file"])):
                    continue
                if "column" in e and p.column != str(e["column"]):
                    continue
                p = dataclasses.replace(p, accepted=str(e["reason"]))
                used[i] = True
                break
        out.append(p)
    for i, e in enumerate(entries):
        if not used[i] and isinstance(e, dict) and e.get("check") in WARNING_CHECKS:
            out.append(Problem("note", MANIFEST_NAME, None, f"accept[{i}]",
                               f"accepts {e.get('check')!r} but no such warning was found: remove the entry",
                               "stale_acceptance"))
    return out


def load_campaign(folder, dt_s: float, *, max_gap_s: float = DEFAULT_MAX_GAP_S,
                  min_duration_s: float = DEFAULT_MIN_DURATION_S, lpp_m: float | None = None) -> Campaign:
    """Load a campaign folder; raise :class:`CampaignError` listing every error if any.

    Returns a :class:`~mooredsim.campaign.format.Campaign` whose ``records`` map each
    ``hour_id`` of ``forcing.csv`` to an ``xarray.DataArray`` (channel, time) in SI
    (rotations in rad, accelerations in m s-2), on the grid ``t0 + j·dt_s`` (s from the
    hour's ``start_time``), and whose ``problems`` hold the warnings.  Arguments as in
    :func:`scan_campaign`.
    """
    camp = scan_campaign(folder, dt_s, max_gap_s=max_gap_s, min_duration_s=min_duration_s, lpp_m=lpp_m)
    if any(p.severity == "error" for p in camp.problems):
        raise CampaignError(camp.problems)
    return camp
