"""Cost of checking a campaign: ``python benchmarks/campaign_check.py [N_HOURS] [RATE_HZ]`` prints name=value lines.

A campaign of N_HOURS (default 32, the paper's) one-hour records at RATE_HZ (default 10,
the synthetic campaign's) in CSV is written to a temporary folder, then checked with every
check (``check_campaign``) with and without the resampling to dt = 0.2 s.  The check
without resampling is what the configuration check runs (``mooredsim check-config`` and the
Snakefile before any job).  Figures in CPU time of this process (``time.process_time``,
single-threaded code), one call each; the machine's load is printed too.
"""

from __future__ import annotations

import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pandas as pd

from mooredsim.campaign import check_campaign, make_record, write_campaign
from mooredsim.conventions import HOUR_COLUMNS

_SIGNALS = [(0.2, 60.0), (0.3, 80.0), (0.1, 8.0), (0.01, 9.0), (0.003, 7.0), (0.005, 70.0),
            (0.05, 8.0), (0.06, 9.0), (0.04, 7.0)]


def campaign(folder: Path, n_hours: int, fs: float) -> None:
    t = np.arange(0.0, 3600.0, 1 / fs)
    rng = np.random.default_rng(0)
    recs, rows = {}, []
    for i in range(n_hours):
        hid = f"H{i + 1}"
        recs[hid] = make_record(np.vstack([a * np.sin(2 * np.pi * t / p + k) + 1e-3 * a * rng.standard_normal(t.size)
                                           for k, (a, p) in enumerate(_SIGNALS)]), t)
        r = {c: np.nan for c in HOUR_COLUMNS}
        r.update(hour_id=hid, event="E", hour_index=i, plan="a", hm0_1_m=0.3, tp_1_s=5.0, dm_1_deg=180.0,
                 spread_1_deg=20.0, gamma_1=3.3, shape_1="jonswap", wind_speed_ms=4.0, wind_dir_deg=90.0,
                 sea_level_m=1.5, start_time=(pd.Timestamp("2020-02-03T00:00:00") + pd.Timedelta(hours=i)).isoformat())
        rows.append(r)
    manifest = {"ship": {"name": "benchmark", "lpp_m": 159.0}, "berth": {"name": "B"},
                "sensor": {"position_ship_m": {"x": 0.0, "y": 0.0, "z": 10.0}}, "time_zone": "UTC",
                "provenance": "benchmark"}
    write_campaign(folder, manifest, pd.DataFrame(rows), recs)


def main() -> None:
    n_hours = int(sys.argv[1]) if len(sys.argv) > 1 else 32
    fs = float(sys.argv[2]) if len(sys.argv) > 2 else 10.0
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp) / "camp"
        campaign(folder, n_hours, fs)
        print(f"n_hours={n_hours}")
        print(f"rate_hz={fs:g}")
        for resample in (False, True):
            t0 = time.process_time()
            problems = check_campaign(folder, 0.2, resample=resample)
            dt = time.process_time() - t0
            assert not problems, problems
            print(f"check_{'with' if resample else 'without'}_resampling_s={dt:.2f}")
            print(f"check_{'with' if resample else 'without'}_resampling_per_hour_ms={1e3 * dt / n_hours:.0f}")
    print(f"load_average_1min={os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
