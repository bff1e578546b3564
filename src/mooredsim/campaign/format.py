"""The measurement-campaign format: names, units, problems, records and resampling.

A campaign is a folder (documented in ``docs/measurements.md``)::

    manifest.yaml     ship, berth, sensor position, sampling rate, channels, time zone,
                      provenance (schema: ``manifest.schema.yaml`` next to this module)
    forcing.csv       one row per berthing hour: the columns of
                      :data:`mooredsim.conventions.HOUR_COLUMNS` plus ``motion_file``
                      (schema: ``forcing.schema.yaml``)
    <motion files>    one per hour, CSV or netCDF, with :data:`MOTION_COLUMNS`

Inside mooredsim a measured (or modelled-and-sensed) record is an
``xarray.DataArray`` with dims ``("channel", "time")``, channel labels
:data:`mooredsim.conventions.CHANNEL_NAMES` in SI (rotations in rad), a ``time``
coordinate in s (seconds from the hour's ``start_time``) and a non-index coordinate
``units`` along ``channel`` (built by :func:`make_record`).

Resampling to the model step uses a polyphase FIR (``scipy.signal.resample_poly``) with
an explicit Kaiser-window low-pass anti-aliasing filter (:func:`antialias_fir`): pass
band up to 50 % of the output Nyquist frequency, stop band (≥ 80 dB attenuation) from
80 % of it.  At the model step of 0.2 s (Nyquist 2.5 Hz) the pass band reaches
1.25 Hz, well above the 0.33 Hz analysis limit of the paper (Section 2.3.2.2), and
anything at or above 2 Hz is removed before decimation (design: Oppenheim & Schafer,
*Discrete-Time Signal Processing*, 3rd ed., §7.6 Kaiser-window design; scipy
``kaiserord``/``firwin``).
"""

from __future__ import annotations

import difflib
from dataclasses import dataclass, field
from fractions import Fraction
from importlib import resources
from typing import Any

import numpy as np
import pandas as pd
import xarray as xr
import yaml

from mooredsim.conventions import (
    CHANNEL_FILE_COLUMNS,
    CHANNEL_FILE_TO_SI,
    CHANNEL_NAMES,
    CHANNEL_UNITS,
    CHANNELS,
    HOUR_COLUMNS,
)

FORMAT_VERSION = 1
MANIFEST_NAME = "manifest.yaml"
FORCING_NAME = "forcing.csv"
TIME_COLUMN = "time_s"
MOTION_FILE_COLUMN = "motion_file"
#: columns of a motion file (CSV) or variables of a motion file (netCDF)
MOTION_COLUMNS = (TIME_COLUMN, *CHANNELS)
#: columns of forcing.csv
FORCING_COLUMNS = (*HOUR_COLUMNS, MOTION_FILE_COLUMN)
#: canonical unit of each motion-file column
FILE_UNITS = {TIME_COLUMN: "s", **{c: ("deg" if c.endswith("_deg") else "m" if c.endswith("_m") else "m s-2")
                                  for c in CHANNELS}}
#: spellings accepted for each canonical unit (compared after lower-casing, spaces kept)
UNIT_ALIASES = {
    "s": {"s", "sec", "second", "seconds"},
    "m": {"m", "meter", "metre", "meters", "metres"},
    "deg": {"deg", "degree", "degrees", "°"},
    "m s-2": {"m s-2", "m/s2", "m/s^2", "m/s**2", "m s^-2", "m s**-2", "m.s-2", "ms-2", "m·s-2"},
}
#: plausibility bounds (absolute value, file units) beyond which a value is reported as
#: suspect (a warning, check ``implausible_magnitude``): mm instead of m, g instead of
#: m/s² show up here.  Surge, sway, heave and yaw have sharper, physics-based bounds in
#: :mod:`mooredsim.campaign.plausibility` (check ``displacement_scale``, ``yaw_heading``).
PLAUSIBLE_ABS = {"surge_m": 20.0, "sway_m": 20.0, "heave_m": 10.0, "roll_deg": 30.0,
                 "pitch_deg": 10.0, "yaw_deg": 30.0, "acc_x_ms2": 20.0, "acc_y_ms2": 20.0,
                 "acc_z_ms2": 20.0}
#: file extensions recognised as motion files
MOTION_EXTENSIONS = {".csv": "csv", ".nc": "netcdf", ".nc4": "netcdf", ".cdf": "netcdf"}

#: ``error``: refused, never accepted; ``warning``: suspect data, makes ``check-campaign``
#: (and the workflow's configuration check) fail unless accepted (manifest ``accept``
#: with a reason, ``--accept-warnings``, config ``campaign.accept_warnings``); ``note``:
#: a documented processing step the configuration asks for (a gap interpolated within
#: ``max_gap_s``, an extra column ignored), printed, never blocking.
SEVERITIES = ("error", "warning", "note")
#: the checks whose findings are warnings, i.e. what a manifest ``accept`` entry may name
WARNING_CHECKS = ("implausible_magnitude", "displacement_scale", "acc_offset", "flat_line", "clipping",
                  "held_samples", "time_range", "time_jitter")


@dataclass(frozen=True)
class Problem:
    """One finding of the campaign checker.

    ``file`` is relative to the campaign folder; ``row`` is the 1-based data row of a
    CSV file (the first line after the header is row 1) or the 1-based sample index of a
    netCDF variable; ``column`` is the column / variable / manifest key at fault.
    ``check`` names the check that found it (for a warning one of
    :data:`WARNING_CHECKS`, the name a manifest ``accept`` entry uses); ``accepted`` is
    the reason of the acceptance of a warning, None when not accepted.
    """

    severity: str
    file: str
    row: int | None
    column: str | None
    message: str
    check: str | None = None
    accepted: str | None = None

    def __post_init__(self):
        if self.severity not in SEVERITIES:
            raise ValueError(f"Problem severity must be one of {SEVERITIES}, got {self.severity!r}")
        if self.accepted is not None and self.severity != "warning":
            raise ValueError(f"only a warning can be accepted, not a {self.severity}")

    @property
    def blocking(self) -> bool:
        """True for an error and for a warning that has not been accepted."""
        return self.severity == "error" or (self.severity == "warning" and self.accepted is None)

    def __str__(self) -> str:
        where = self.file
        if self.row is not None:
            where += f", row {self.row}"
        if self.column is not None:
            where += f", column {self.column}"
        sev = self.severity if self.check is None else f"{self.severity} [{self.check}]"
        if self.accepted is not None:
            sev += f" (accepted: {self.accepted})"
        return f"{sev}: {where}: {self.message}"


class CampaignError(Exception):
    """Raised by :func:`mooredsim.campaign.load.load_campaign` when errors exist.

    ``problems`` holds every problem found (errors and warnings); the message lists all
    errors, one per line.
    """

    def __init__(self, problems: list[Problem]):
        self.problems = list(problems)
        errors = [p for p in self.problems if p.severity == "error"]
        lines = [f"{len(errors)} error(s) in the measurement campaign:"] + [f"  {p}" for p in errors]
        super().__init__("\n".join(lines))


@dataclass
class Campaign:
    """A loaded campaign.

    Attributes
    ----------
    folder : str
        The campaign folder.
    manifest : dict
        ``manifest.yaml`` as read (validated against the schema).
    forcing : pandas.DataFrame
        ``forcing.csv``, indexed 0..n−1 in file order, with :data:`FORCING_COLUMNS`;
        ``start_time`` as time-zone-aware timestamps (manifest ``time_zone``), numeric
        columns as float, absent partitions as NaN.
    records : dict[str, xarray.DataArray]
        hour_id → record on the model grid (``dt_s``), dims (channel, time), SI; samples
        inside gaps longer than ``max_gap_s`` are NaN and carry ``segment`` = −1.
    segments : dict[str, list[xarray.DataArray]]
        hour_id → the gap-free pieces of the record (one piece when the record has no
        long gap), each a record of its own.
    problems : list[Problem]
        Warnings (and, from :func:`check_campaign`, errors) found while loading.
    """

    folder: str
    manifest: dict
    forcing: pd.DataFrame
    records: dict[str, xr.DataArray]
    segments: dict[str, list[xr.DataArray]] = field(default_factory=dict)
    problems: list[Problem] = field(default_factory=list)


def canonical_unit(unit: Any) -> str | None:
    """Canonical spelling (``s``, ``m``, ``deg``, ``m s-2``, ``rad``…) of a unit string.

    Returns the input stripped and lower-cased when it is not a known alias (so that it
    can be reported), None for a missing unit.
    """
    if unit is None:
        return None
    u = str(unit).strip().lower()
    for canon, aliases in UNIT_ALIASES.items():
        if u in aliases:
            return canon
    if u in {"rad", "radian", "radians"}:
        return "rad"
    return u


def suggest(name: str, candidates) -> str:
    """``" (did you mean 'x'?)"`` for the closest candidate, or an empty string."""
    close = difflib.get_close_matches(str(name), list(candidates), n=1, cutoff=0.6)
    if not close:
        close = [c for c in candidates if str(c).lower() == str(name).lower().strip()]
    return f" (did you mean {close[0]!r}?)" if close else ""


def load_schema(name: str) -> dict:
    """The packaged schema ``manifest`` or ``forcing`` (YAML → dict)."""
    if name not in ("manifest", "forcing"):
        raise ValueError(f"unknown schema {name!r}: expected 'manifest' or 'forcing'")
    text = resources.files("mooredsim.campaign").joinpath(f"{name}.schema.yaml").read_text(encoding="utf-8")
    return yaml.safe_load(text)


def make_record(data, time, *, attrs: dict | None = None) -> xr.DataArray:
    """Build a record: ``data`` (9, n_time) in SI in the order of ``CHANNEL_NAMES``.

    ``time`` in s.  The result has dims (channel, time), a ``units`` coordinate along
    ``channel`` and ``time.attrs["units"] = "s"``.
    """
    data = np.asarray(data, dtype=float)
    time = np.asarray(time, dtype=float)
    if data.shape != (len(CHANNEL_NAMES), time.size):
        raise ValueError(f"record data must have shape ({len(CHANNEL_NAMES)}, {time.size}) "
                         f"(channel, time), got {data.shape}")
    da = xr.DataArray(
        data, dims=("channel", "time"),
        coords={"channel": list(CHANNEL_NAMES), "time": time,
                "units": ("channel", list(CHANNEL_UNITS))},
        name="record",
        attrs={"units": "SI, per channel in coordinate 'units' (m, rad, m s-2)",
               "description": "measured channels: motions of G in the berth frame, "
                              "accelerations at the sensor along body axes"},
    )
    da["time"].attrs["units"] = "s"
    if attrs:
        da.attrs.update(attrs)
    return da


def file_table_to_record(table: dict[str, np.ndarray], time, *, attrs: dict | None = None) -> xr.DataArray:
    """Motion-file columns (file units, e.g. ``roll_deg``) → record in SI."""
    data = np.vstack([np.asarray(table[CHANNEL_FILE_COLUMNS[c]], dtype=float) * CHANNEL_FILE_TO_SI[c]
                      for c in CHANNEL_NAMES])
    return make_record(data, time, attrs=attrs)


def record_to_file_table(record: xr.DataArray) -> pd.DataFrame:
    """Record in SI → DataFrame with :data:`MOTION_COLUMNS` in file units (deg for angles)."""
    check_record(record, "record")
    rec = record.transpose("channel", "time")
    cols = {TIME_COLUMN: np.asarray(rec["time"].values, dtype=float)}
    for c in CHANNEL_NAMES:
        cols[CHANNEL_FILE_COLUMNS[c]] = np.asarray(rec.sel(channel=c).values, dtype=float) / CHANNEL_FILE_TO_SI[c]
    return pd.DataFrame(cols, columns=list(MOTION_COLUMNS))


def check_record(record, what: str = "record") -> None:
    """Raise ValueError naming ``what`` when ``record`` is not a (channel, time) record."""
    if not isinstance(record, xr.DataArray):
        raise ValueError(f"{what} must be an xarray.DataArray, got {type(record).__name__}")
    if set(record.dims) != {"channel", "time"}:
        raise ValueError(f"{what} must have dims ('channel', 'time'), got {record.dims}")
    labels = [str(c) for c in record["channel"].values] if "channel" in record.coords else []
    missing = [c for c in CHANNEL_NAMES if c not in labels]
    if missing:
        raise ValueError(f"{what} lacks channel(s) {missing}; expected labels {list(CHANNEL_NAMES)}")
    t = np.asarray(record["time"].values, dtype=float)
    if t.size < 2 or not np.all(np.diff(t) > 0):
        raise ValueError(f"{what}: time coordinate must be strictly increasing with ≥ 2 samples")


def rational_ratio(fs_in: float, fs_out: float, *, max_denominator: int = 1000) -> tuple[int, int]:
    """``(up, down)`` with ``fs_in·up/down = fs_out`` (rates in Hz), exact to 1e-9 relative.

    Raises ValueError naming both rates when no ratio with denominator ≤
    ``max_denominator`` reproduces the output rate.
    """
    if not (fs_in > 0 and fs_out > 0):
        raise ValueError(f"sampling rates must be positive, got input {fs_in} Hz, output {fs_out} Hz")
    frac = Fraction(fs_out / fs_in).limit_denominator(max_denominator)
    if abs(fs_in * frac.numerator / frac.denominator - fs_out) > 1e-9 * fs_out:
        raise ValueError(f"cannot resample {fs_in} Hz to {fs_out} Hz with a rational factor of "
                         f"denominator ≤ {max_denominator}")
    return frac.numerator, frac.denominator


def antialias_fir(up: int, down: int, fs_in: float, *, attenuation_db: float = 80.0) -> np.ndarray:
    """Kaiser-window low-pass FIR (odd length, linear phase) for ``resample_poly``.

    Designed at the intermediate rate ``up·fs_in``: pass-band edge at 0.5, stop-band edge
    at 0.8 of the smaller of the input and output Nyquist frequencies (Hz), stop-band
    attenuation ``attenuation_db``.  Unit DC gain (``resample_poly`` multiplies by up).
    """
    fs_mid = up * fs_in
    nyq_small = 0.5 * min(fs_in, fs_in * up / down)
    f_pass, f_stop = 0.5 * nyq_small, 0.8 * nyq_small
    width = (f_stop - f_pass) / (0.5 * fs_mid)  # relative to the Nyquist of fs_mid
    from scipy import signal  # lazy: ~0.9 s CPU with scipy.stats, not needed to read a record

    numtaps, beta = signal.kaiserord(attenuation_db, width)
    numtaps |= 1  # odd: zero group delay once resample_poly centres it
    h = signal.firwin(numtaps, 0.5 * (f_pass + f_stop), window=("kaiser", beta), fs=fs_mid)
    return h / h.sum()


def resample_uniform(x: np.ndarray, fs_in: float, fs_out: float, *, axis: int = -1) -> np.ndarray:
    """Resample a uniformly sampled, gap-free signal from ``fs_in`` to ``fs_out`` (Hz).

    Output sample ``j`` is at the time of input sample 0 plus ``j/fs_out``.  Uses
    ``scipy.signal.resample_poly`` with :func:`antialias_fir` and a linear-trend pad at
    the ends (``padtype="line"``), so that a trend or an offset does not ring at the
    edges.  Equal rates return a copy.
    """
    up, down = rational_ratio(fs_in, fs_out)
    x = np.asarray(x, dtype=float)
    if up == down == 1:
        return x.copy()
    if not np.all(np.isfinite(x)):
        raise ValueError("resample_uniform needs finite samples: interpolate or split gaps first")
    h = antialias_fir(up, down, fs_in)
    from scipy import signal

    return signal.resample_poly(x, up, down, axis=axis, window=h, padtype="line")


def forcing_dtypes() -> dict[str, str]:
    """Column → kind (``string``, ``integer``, ``number``, ``datetime``) from the schema."""
    schema = load_schema("forcing")
    return {name: spec["type"] for name, spec in schema["columns"].items()}
