"""Campaign format: resampling filter, schemas, problems and the record layout."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import signal

from mooredsim.campaign.format import (
    FORCING_COLUMNS,
    Problem,
    antialias_fir,
    load_schema,
    make_record,
    rational_ratio,
    record_to_file_table,
    resample_uniform,
)
from mooredsim.conventions import CHANNEL_NAMES, CHANNELS, HOUR_COLUMNS


def _amplitude(t, y, f):
    """Least-squares amplitude of the f-Hz sinusoid in y(t)."""
    A = np.column_stack([np.sin(2 * np.pi * f * t), np.cos(2 * np.pi * f * t), np.ones_like(t)])
    c, *_ = np.linalg.lstsq(A, y, rcond=None)
    return float(np.hypot(c[0], c[1]))


def test_resample_100hz_keeps_0p1hz_sine_and_removes_2hz_component():
    """100 Hz → 5 Hz (model step 0.2 s): a 0.1 Hz sine keeps its amplitude and phase
    within 1e-4 (interior, 10 s from each end to skip the filter's edge transient); a
    2 Hz component (80 % of the new Nyquist) is attenuated below 1e-3 of its amplitude
    (the filter is designed for 80 dB)."""
    fs = 100.0
    t = np.arange(0.0, 200.0, 1 / fs)
    x = np.sin(2 * np.pi * 0.1 * t) + 0.5 * np.sin(2 * np.pi * 2.0 * t)
    y = resample_uniform(x, fs, 5.0)
    tt = np.arange(y.size) / 5.0
    assert y.size == 1000
    inner = (tt > 10) & (tt < 190)
    np.testing.assert_allclose(y[inner], np.sin(2 * np.pi * 0.1 * tt[inner]), atol=1e-4)
    assert _amplitude(tt[inner], y[inner], 2.0) < 0.5e-3


def test_resample_non_integer_ratio_8hz_to_5hz():
    """8 Hz → 5 Hz (up 5, down 8): a 0.2 Hz sine survives within 1e-4 in the interior."""
    assert rational_ratio(8.0, 5.0) == (5, 8)
    t = np.arange(0.0, 300.0, 1 / 8.0)
    y = resample_uniform(np.sin(2 * np.pi * 0.2 * t), 8.0, 5.0)
    tt = np.arange(y.size) / 5.0
    inner = (tt > 20) & (tt < 280)
    np.testing.assert_allclose(y[inner], np.sin(2 * np.pi * 0.2 * tt[inner]), atol=1e-4)


def test_antialias_filter_passband_flat_and_stopband_80db():
    """Designed response at 100 Hz → 5 Hz: |H| within 1e-3 of 1 up to 1.25 Hz (50 % of the
    output Nyquist) and below −75 dB from 2 Hz (80 %) to 50 Hz."""
    h = antialias_fir(1, 20, 100.0)
    f, H = signal.freqz(h, worN=8192, fs=100.0)
    mag = np.abs(H)
    assert np.max(np.abs(mag[f <= 1.25] - 1.0)) < 1e-3
    assert 20 * np.log10(mag[f >= 2.0].max()) < -75.0


def test_rational_ratio_rejects_bad_rates():
    """Non-positive rates are refused with both rates named."""
    with pytest.raises(ValueError, match="positive"):
        rational_ratio(0.0, 5.0)


def test_resample_refuses_nan():
    """NaN samples are refused (gaps are handled by the loader before resampling)."""
    x = np.ones(100)
    x[10] = np.nan
    with pytest.raises(ValueError, match="finite"):
        resample_uniform(x, 10.0, 5.0)


def test_forcing_schema_columns_are_hour_columns_plus_motion_file():
    """forcing.schema.yaml lists exactly HOUR_COLUMNS + motion_file, in order."""
    assert list(load_schema("forcing")["columns"]) == [*HOUR_COLUMNS, "motion_file"]
    assert FORCING_COLUMNS == (*HOUR_COLUMNS, "motion_file")


def test_manifest_schema_requires_the_documented_keys():
    """The manifest schema requires ship, berth, sensor, channels, time zone, provenance."""
    req = set(load_schema("manifest")["required"])
    assert {"ship", "berth", "sensor", "channels", "time_zone", "provenance"} <= req


def test_problem_str_names_file_row_and_column():
    """str(Problem) carries severity, file, row and column; a bad severity is refused."""
    p = Problem("error", "motions/A1.csv", 12, "roll_deg", "bad")
    assert str(p) == "error: motions/A1.csv, row 12, column roll_deg: bad"
    with pytest.raises(ValueError, match="severity"):
        Problem("fatal", "x", None, None, "m")


def test_record_layout_and_file_table_degrees():
    """make_record: dims (channel, time), SI units coordinate; the file table converts
    rad → deg (roll 0.01 rad → 0.5729578 deg) and keeps the other channels."""
    t = np.arange(5) * 0.2
    data = np.zeros((9, 5))
    data[3] = 0.01
    data[0] = 1.5
    rec = make_record(data, t)
    assert rec.dims == ("channel", "time")
    assert list(rec["channel"].values) == list(CHANNEL_NAMES)
    assert rec["units"].sel(channel="roll").item() == "rad"
    table = record_to_file_table(rec)
    assert list(table.columns) == ["time_s", *CHANNELS]
    np.testing.assert_allclose(table["roll_deg"], np.rad2deg(0.01), rtol=1e-15)
    np.testing.assert_allclose(table["surge_m"], 1.5)
    with pytest.raises(ValueError, match="shape"):
        make_record(np.zeros((8, 5)), t)


def test_importing_the_campaign_package_loads_neither_scipy_signal_nor_stats():
    """scipy.signal (with the scipy.stats it imports, ~0.9 s CPU per process) is imported
    where a filter is designed or applied, not when the campaign package or the catalog
    job's modules load (a catalog job without a high-pass never needs it).  Checked in a
    fresh interpreter (sys.modules), no tolerance."""
    import subprocess
    import sys

    code = ("import sys, mooredsim.campaign, mooredsim.campaign.chain, mooredsim.catalog.jobs, "
            "mooredsim.catalog.forcing, mooredsim.analysis.skill, mooredsim.mooring.layout; "
            "print(sorted(m for m in ('scipy.signal', 'scipy.stats') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]", out.stdout
