"""Physical plausibility of a measured record and strict time stamps.

Every criterion here is derived from the physics of a moored ship or from the manifest,
not tuned to a data set (``docs/measurements.md``, "Plausibility checks"):

- **Line-break bound on horizontal excursions.**  Mooring lines are at most about 0.3 Lpp
  long and part at strains of 30 % at most (fibre ropes; wires far less), so a point of a
  ship still held by its lines cannot move more than ``EXCURSION_FRACTION_LPP`` = 0.1 Lpp
  from its mean position.  Surge and sway beyond it (peak excursion from the record mean)
  are ``displacement_scale`` warnings — typically a record logged in cm.  The same bound
  at the bow, ``ψ·Lpp/2 ≤ 0.1 Lpp``, limits yaw to ``YAW_MAX_DEG`` = 0.2 rad ≈ 11.5°; a yaw
  channel whose mean is beyond it, or that spans more than 180° (a 359°→0° wrap), is a
  compass heading, not a deviation: ``yaw_heading``, an error.
- **Heave bounded by the waves.**  A ship afloat in port heaves at most with the water
  surface: its excursion from the mean cannot exceed ``HEAVE_HM0_FACTOR`` = 2 times the
  hour's total significant wave height (the largest crest of an hour of about 1000 waves
  is about Hm0, Rayleigh) plus ``HEAVE_TIDE_ALLOWANCE_M`` = 0.5 m of sea-level change
  within the hour; beyond it: ``displacement_scale``.
- **Gravity.**  Over a record of duration T the mean of a kinematic acceleration is
  ``(v(T) − v(0))/T``, below 1e-3 m s-2 for a moored ship (v < 1 m/s, T ≈ 3600 s); the
  leakage of gravity through roll and pitch, ``g(cos φ cos θ − 1)``, is below 2e-3 m s-2
  at 1°.  An accelerometer channel whose mean is above ``GRAVITY_FRACTION`` = 0.5 g still
  holds gravity (or has its axes swapped): ``gravity_in_acc``, an error.  A mean between
  ``ACC_OFFSET_MS2`` = 0.1 m s-2 (10 mg, well above the bias of a marine IMU) and 0.5 g
  is an ``acc_offset`` warning (an uncorrected bias, gravity in units of g …).  For an IMU
  that is not gravity-compensated the offset is measured from the leakage of the record's
  mean roll and pitch, ``g (−sin θ, sin φ cos θ, cos φ cos θ − 1)`` (a static heel of 2°
  reads 0.34 m s-2 in acc_y); when the manifest does not say, from the nearer of zero and
  that leakage.
- **A dead channel** (every finite value the same, all-zero included) is an error
  (``dead_channel``): a moored ship always moves and an IMU always has noise.
- **Flat lines.**  A signal of a moored ship has no energy at periods above about 300 s
  (the slowest surge/sway modes); a run of exactly equal values lasting
  ``FLAT_RUN_S`` = 30 s is a stuck sensor or a filled gap (``flat_line``, warning).
- **Clipping.**  A channel that holds its extreme value in ``CLIP_MIN_RUNS`` = 3 or more
  separate runs of two or more samples, together at least 0.1 % of its samples, is
  saturated (``clipping``, warning): a continuous signal has no flat tops.
- **Held samples** (a 1 Hz record written at 10 Hz): rows where every channel repeats the
  previous row; a real record with accelerometer noise has almost none.  More than
  ``HELD_FRACTION`` = 25 % of such rows is ``held_samples`` (warning), naming the rate the
  data really have.

Time stamps (``start_time`` of ``forcing.csv``) must be ISO 8601 or follow a format the
manifest declares (``start_time_format``); a day-first or month-first date such as
``04/02/2020 17:00`` and a bare epoch number are refused by name.
"""

from __future__ import annotations

import datetime as _dt
import re

import numpy as np
import pandas as pd

#: a point of a moored ship stays within this fraction of Lpp of its mean position
EXCURSION_FRACTION_LPP = 0.1
#: largest yaw deviation of a moored ship, deg (the bow within 0.1 Lpp: 0.2 rad)
YAW_MAX_DEG = float(np.degrees(2 * EXCURSION_FRACTION_LPP))
#: heave excursion bound: this factor times the hour's total Hm0 ...
HEAVE_HM0_FACTOR = 2.0
#: ... plus this sea-level change within the hour, m
HEAVE_TIDE_ALLOWANCE_M = 0.5
#: standard gravity, m s-2 (the thresholds below are far from any local value of g)
G_STANDARD = 9.80665
#: an accelerometer mean above this fraction of g still holds gravity
GRAVITY_FRACTION = 0.5
#: an accelerometer mean above this (m s-2) is an offset (warning)
ACC_OFFSET_MS2 = 0.1
#: a run of exactly equal values this long (s) is a flat line
FLAT_RUN_S = 30.0
#: clipping: the extreme value reached in at least this many separate runs ...
CLIP_MIN_RUNS = 3
#: ... holding at least this fraction of the samples
CLIP_MIN_FRACTION = 1e-3
#: more than this fraction of rows repeating the previous row in every channel: held samples
HELD_FRACTION = 0.25
#: time_s values above this (s, 1973-03-03 as a Unix time) are epoch time stamps
EPOCH_MIN_S = 1e8
#: the ``start_time_format`` that declares Unix time in seconds (UTC)
EPOCH_FORMAT = "unix_epoch_s"

_ISO = re.compile(r"^\d{4}-\d{2}-\d{2}[T ]\d{2}:\d{2}(:\d{2}(\.\d+)?)?(Z|[+-]\d{2}(:?\d{2})?)?$")
_DMY = re.compile(r"^(\d{1,2})[/.\-](\d{1,2})[/.\-](\d{2,4})(\s.*)?$")
_NUMBER = re.compile(r"^[+-]?\d+(\.\d*)?([eE][+-]?\d+)?$")


def parse_start_time(value: str, tz, fmt: str | None = None, *, declare_in: str | None = "manifest.yaml"):
    """``(timestamp, None)`` or ``(None, message)`` for one ``start_time`` cell.

    Without ``fmt`` only ISO 8601 with a time of day is accepted
    (``2020-02-04T17:00:00``, optional seconds, fraction, ``Z`` or ``±HH:MM``); a
    ``dd/mm/yyyy`` or ``mm/dd/yyyy`` date is refused as ambiguous and a bare number as an
    undeclared epoch time.  ``fmt`` is a :func:`datetime.datetime.strptime` format that
    every cell must match exactly, or ``"unix_epoch_s"`` (seconds since 1970-01-01 UTC).
    Times without an offset are in ``tz``; the result is converted to ``tz``.
    ``declare_in`` names the file where a format can be declared (None: nowhere).
    """
    v = str(value).strip()
    if fmt == EPOCH_FORMAT:
        if not _NUMBER.match(v):
            return None, f"{v!r} is not a Unix time in seconds (start_time_format: {EPOCH_FORMAT})"
        return pd.Timestamp(float(v), unit="s", tz="UTC").tz_convert(tz), None
    if fmt is not None:
        try:
            ts = pd.Timestamp(_dt.datetime.strptime(v, fmt))
        except ValueError:
            return None, f"{v!r} does not match the manifest start_time_format {fmt!r}"
        return (ts.tz_localize(tz) if ts.tzinfo is None else ts.tz_convert(tz)), None
    if _ISO.match(v):
        try:
            ts = pd.Timestamp(v)
        except ValueError as err:
            return None, f"{v!r} is not a valid ISO 8601 date-time: {err}"
        return (ts.tz_localize(tz) if ts.tzinfo is None else ts.tz_convert(tz)), None
    m = _DMY.match(v)
    if m:
        a, b = int(m.group(1)), int(m.group(2))
        if a <= 12 and b <= 12 and a != b:
            why = f"ambiguous: day {a} of month {b} or day {b} of month {a}"
        else:
            why = "day-first or month-first dates are not accepted"
        return None, (f"{v!r} is not ISO 8601 ({why}); write e.g. 2020-02-04T17:00:00"
                      + (f", or declare the format in {declare_in}, e.g. start_time_format: '%d/%m/%Y %H:%M'"
                         if declare_in else ""))
    if _NUMBER.match(v):
        x = float(v)
        when = ""
        for unit, scale in (("s", 1.0), ("ms", 1e3)):
            if EPOCH_MIN_S <= x / scale <= 4.1e9:
                when = f" (as Unix time in {unit}: {pd.Timestamp(x / scale, unit='s', tz='UTC').isoformat()})"
                break
        return None, (f"{v!r} is a bare number, not an ISO 8601 date-time{when}; write ISO 8601"
                      + (f" or declare start_time_format: {EPOCH_FORMAT} in {declare_in}" if declare_in else ""))
    return None, f"{v!r} is not an ISO 8601 date-time with a time of day (e.g. 2020-02-03T19:00:00)"


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    if not mask.any():
        return []
    d = np.diff(np.concatenate(([0], mask.astype(np.int8), [0])))
    return list(zip(np.flatnonzero(d == 1), np.flatnonzero(d == -1)))


def _equal_runs(x: np.ndarray) -> list[tuple[int, int]]:
    """(start, stop) of runs of ≥ 2 consecutive, exactly equal finite values."""
    if x.size == 0:
        return []
    change = np.concatenate(([True], x[1:] != x[:-1]))  # NaN != NaN: NaN runs have length 1
    starts = np.flatnonzero(change)
    stops = np.concatenate((starts[1:], [x.size]))
    keep = (stops - starts >= 2) & np.isfinite(x[starts])
    return list(zip(starts[keep].tolist(), stops[keep].tolist()))


def _excursion_beyond(out, xv, good, mean, bound, why, where=""):
    """Warn (``displacement_scale``, at the row of the peak) when a displacement's largest
    excursion from its mean exceeds ``bound`` (m); ``why`` names the bound."""
    dev = np.abs(xv - mean)
    if dev.max() > bound:
        i = int(np.flatnonzero(good)[np.argmax(dev)])
        out.append(("warning", "displacement_scale", i + 1,
                    f"peak excursion {dev.max():.4g} m from the mean is beyond {bound:.3g} m "
                    f"({why}){', ' + where if where else ''}: logged in cm or mm?"))


def channel_findings(column: str, x: np.ndarray, fs: float, *, lpp_m: float | None = None,
                     hm0_m: float | None = None, gravity_compensated: bool | None = None,
                     expected_mean: float | tuple = 0.0) -> list[tuple]:
    """Plausibility findings of one channel ``column`` (file units, e.g. ``yaw_deg``).

    ``x`` holds the file's values in file order (NaN for missing cells), ``fs`` the
    sampling rate (Hz).  Returns ``(severity, check, row, message)`` tuples; ``row`` is
    1-based (None for the channel as a whole).  ``lpp_m`` (ship) and ``hm0_m`` (the hour's
    total significant wave height) sharpen the displacement bounds when given.
    ``expected_mean`` (m s-2, accelerometer channels) is the mean that gravity leaks in
    through the record's mean roll and pitch when the IMU is not gravity-compensated
    (:func:`gravity_leakage_means`); the offset check measures from it, or from the
    nearest of several candidates (a tuple: the manifest does not say whether the IMU is
    gravity-compensated).
    """
    out: list[tuple] = []
    good = np.isfinite(x)
    if not good.any():
        return out  # "channel holds no value" is reported by the loader
    xv = x[good]
    if np.ptp(xv) == 0.0:
        out.append(("error", "dead_channel", None,
                    f"every value is {xv[0] + 0.0:g}: a dead or disconnected channel (a moored ship always moves "
                    f"and a sensor always has noise)"))
        return out
    mean = float(np.mean(xv))
    if column.startswith("acc_"):
        g = G_STANDARD
        if abs(mean) > GRAVITY_FRACTION * g:
            said = {True: "the manifest says gravity_compensated: true; ",
                    False: "", None: ""}[gravity_compensated]
            out.append(("error", "gravity_in_acc", None,
                        f"mean {mean:.4g} m s-2 is {abs(mean) / g:.2f} g: gravity is still in this acceleration "
                        f"({said}the format requires the specific force with gravity removed at rest, whose mean "
                        f"over a record is below 1e-3 m s-2)"))
        elif min(abs(mean - e) for e in np.atleast_1d(expected_mean)) > ACC_OFFSET_MS2:
            either = np.size(expected_mean) > 1
            expected_mean = max(np.atleast_1d(expected_mean), key=abs)
            leak = (f" ({'from zero and ' if either else ''}from the {expected_mean:.3g} m s-2 that gravity leaks in through the mean roll and pitch "
                    f"of an IMU that is not gravity-compensated)" if expected_mean else "")
            out.append(("warning", "acc_offset", None,
                        f"mean {mean:.4g} m s-2 is off by more than {ACC_OFFSET_MS2:g} m s-2 (10 mg){leak}: an "
                        f"uncorrected bias, or gravity in units of g? A kinematic acceleration averages below "
                        f"1e-3 m s-2"))
    if column == "yaw_deg":
        if abs(mean) > YAW_MAX_DEG or np.ptp(xv) > 180.0:
            out.append(("error", "yaw_heading", None,
                        f"mean {mean:.4g}°, range {xv.min():.4g}° to {xv.max():.4g}°: a compass heading, not the "
                        f"yaw deviation of a moored ship (|yaw| ≤ {YAW_MAX_DEG:.1f}° keeps the bow within "
                        f"{EXCURSION_FRACTION_LPP:g} Lpp); subtract the mean heading and unwrap 0/360"))
        elif np.abs(xv - mean).max() > YAW_MAX_DEG:
            i = int(np.flatnonzero(good)[np.argmax(np.abs(xv - mean))])
            out.append(("warning", "displacement_scale", i + 1,
                        f"yaw deviates {abs(x[i] - mean):.3g}° from its mean, beyond the {YAW_MAX_DEG:.1f}° a moored "
                        f"ship can reach before its lines part"))
    if column in ("surge_m", "sway_m"):
        bound = EXCURSION_FRACTION_LPP * lpp_m if lpp_m else None
        if bound is not None:
            _excursion_beyond(out, xv, good, mean, bound, f"{EXCURSION_FRACTION_LPP:g} Lpp, Lpp = {lpp_m:g} m",
                              "where a moored ship's lines part")
    if column == "heave_m" and hm0_m is not None and np.isfinite(hm0_m):
        bound = HEAVE_HM0_FACTOR * hm0_m + HEAVE_TIDE_ALLOWANCE_M
        _excursion_beyond(out, xv, good, mean, bound, f"{HEAVE_HM0_FACTOR:g} Hm0 of the hour, Hm0 = {hm0_m:g} m, "
                          f"+ {HEAVE_TIDE_ALLOWANCE_M:g} m sea-level change")
    # flat lines (skipped for a dead channel above)
    n_flat = int(np.ceil(FLAT_RUN_S * fs))
    flats = [(a, b) for a, b in _equal_runs(x) if b - a >= n_flat]
    if flats:
        a, b = max(flats, key=lambda r: r[1] - r[0])
        out.append(("warning", "flat_line", int(a) + 1,
                    f"{len(flats)} run(s) of identical values of {FLAT_RUN_S:g} s or more, the longest "
                    f"{(b - a) / fs:g} s ({x[a]:g}) from row {a + 1}: a stuck sensor or a filled gap"))
    # clipping
    for ext, word in ((xv.max(), "maximum"), (xv.min(), "minimum")):
        at = x == ext
        runs = [(a, b) for a, b in _runs(at) if b - a >= 2]  # flat tops, not single samples on a peak
        n_at = sum(b - a for a, b in runs)
        if len(runs) >= CLIP_MIN_RUNS and n_at >= max(5, CLIP_MIN_FRACTION * xv.size):
            out.append(("warning", "clipping", int(runs[0][0]) + 1,
                        f"the {word} {ext:g} is held in {len(runs)} separate flat-topped runs ({n_at} samples): "
                        f"the sensor or its logger saturates"))
    return out


def gravity_leakage_means(table: dict[str, np.ndarray], gravity_compensated: bool | None) -> dict[str, float]:
    """Mean accelerometer readings (m s-2) that gravity leaks in through roll φ and pitch θ
    of an IMU that is not gravity-compensated: ``g (−sin θ, sin φ cos θ, cos φ cos θ − 1)``
    averaged over the record (``docs/measurements.md``, the sensor model); zero when the
    manifest says ``gravity_compensated: true`` or the angles are unusable.  The caller
    accepts either zero or this leakage when the manifest does not say."""
    zero = {"acc_x_ms2": 0.0, "acc_y_ms2": 0.0, "acc_z_ms2": 0.0}
    if gravity_compensated is True or "roll_deg" not in table or "pitch_deg" not in table:
        return zero
    phi = np.radians(np.asarray(table["roll_deg"], dtype=float))
    th = np.radians(np.asarray(table["pitch_deg"], dtype=float))
    ok = np.isfinite(phi) & np.isfinite(th) & (np.abs(phi) < np.pi / 2) & (np.abs(th) < np.pi / 2)
    if not ok.any():
        return zero
    phi, th = phi[ok], th[ok]
    g = G_STANDARD
    return {"acc_x_ms2": float(-g * np.mean(np.sin(th))),
            "acc_y_ms2": float(g * np.mean(np.sin(phi) * np.cos(th))),
            "acc_z_ms2": float(g * np.mean(np.cos(phi) * np.cos(th) - 1.0))}


def held_fraction(table: dict[str, np.ndarray], columns) -> float:
    """Fraction of rows (after the first) where every channel in ``columns`` repeats the previous row."""
    cols = [np.asarray(table[c], dtype=float) for c in columns if c in table]
    if not cols or cols[0].size < 2:
        return 0.0
    same = np.ones(cols[0].size - 1, dtype=bool)
    for x in cols:
        same &= x[1:] == x[:-1]
    return float(same.mean())
