"""Build analysis records — DataArray (channel, time), SI — from runs and measurement files.

Channels are :data:`mooredsim.conventions.CHANNEL_NAMES` (surge, sway, heave in m; roll,
pitch, yaw in rad; acc_x, acc_y, acc_z in m s-2, body axes).  Nothing is subtracted
or filtered here: the analysis works about each record's mean, and a sensor model (if
any) is applied before.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import xarray as xr

from mooredsim.conventions import (CHANNEL_FILE_COLUMNS, CHANNEL_FILE_TO_SI, CHANNEL_NAMES,
                                   CHANNEL_UNITS, DOFS)


def make_record(values, time, name: str = "record") -> xr.DataArray:
    """A (channel, time) record from an array (9, n_time) in SI and times (s)."""
    values = np.asarray(values, dtype=float)
    if values.shape != (len(CHANNEL_NAMES), len(time)):
        raise ValueError(f"{name}: values of shape {values.shape}; expected ({len(CHANNEL_NAMES)}, {len(time)})")
    return xr.DataArray(
        values, dims=("channel", "time"), name=name,
        coords={"channel": list(CHANNEL_NAMES), "time": ("time", np.asarray(time, dtype=float), {"units": "s"}),
                "channel_units": ("channel", list(CHANNEL_UNITS))},
        attrs={"units": "channel unit (channel_units)"})


def record_from_run(ds: xr.Dataset) -> xr.DataArray:
    """Record of a model run: ``motion`` (time, dof) and ``acceleration_sensor`` (time, axis).

    ``motion`` holds the 6 DoF (``dof`` labels ``Surge … Yaw``; m and rad, SI as every
    stored dataset); ``acceleration_sensor`` the 3 body-axis specific forces at the
    sensor (m s-2), in axis order x, y, z.  Values are copied as they are (no mean
    removed, no filtering); only the layout and labels change.
    """
    for var in ("motion", "acceleration_sensor"):
        if var not in ds:
            raise KeyError(f"model run lacks variable {var!r} (has {sorted(ds.data_vars)})")
    motion, acc = ds["motion"], ds["acceleration_sensor"]
    if set(motion.dims) != {"time", "dof"}:
        raise ValueError(f"run variable 'motion' has dims {motion.dims}; expected (time, dof)")
    acc_dims = [d for d in acc.dims if d != "time"]
    if "time" not in acc.dims or len(acc_dims) != 1 or acc.sizes[acc_dims[0]] != 3:
        raise ValueError(f"run variable 'acceleration_sensor' has dims {dict(acc.sizes)}; expected (time, axis: 3)")
    for var in (motion, acc):
        if "deg" in str(var.attrs.get("units", "")):
            raise ValueError(f"run variable {var.name!r} has units {var.attrs['units']!r}; stored runs are SI (rad)")
    labels = [str(d) for d in motion["dof"].values] if "dof" in motion.coords else None
    if labels is not None and sorted(labels) != sorted(DOFS):
        raise ValueError(f"run 'motion' dof labels {labels}; expected {list(DOFS)}")
    m = motion.sel(dof=list(DOFS)) if labels is not None else motion
    values = np.concatenate([m.transpose("dof", "time").values, acc.transpose(acc_dims[0], "time").values])
    return make_record(values, ds["time"].values, name="model")


def record_from_table(df: pd.DataFrame, name: str = "measured") -> xr.DataArray:
    """Record from a measured table: ``time_s`` and the columns of
    :data:`~mooredsim.conventions.CHANNEL_FILE_COLUMNS` (degrees converted to rad once)."""
    needed = ["time_s", *CHANNEL_FILE_COLUMNS.values()]
    missing = [c for c in needed if c not in df.columns]
    if missing:
        raise KeyError(f"{name}: missing columns {missing} (expected {needed})")
    values = np.array([df[CHANNEL_FILE_COLUMNS[c]].to_numpy(float) * CHANNEL_FILE_TO_SI[c] for c in CHANNEL_NAMES])
    return make_record(values, df["time_s"].to_numpy(float), name=name)


def read_record(path: str | Path) -> xr.DataArray:
    """Read a record from ``.csv`` (measured columns) or ``.nc``.

    A netCDF file may hold a run (``motion`` and ``acceleration_sensor``), a Dataset with
    the measured columns as variables (a campaign motion file, time in its ``time_s``
    variable, or over a ``time`` coordinate in s), or a DataArray with dims (channel,
    time).  A file without a time axis is refused (a dimension without coordinate would
    number the samples).  No resampling and no sensor chain here: ``mooredsim compare``
    reads measurements with :func:`mooredsim.campaign.load.read_motion_file`.
    """
    path = Path(path)
    if not path.exists():
        raise FileNotFoundError(f"record file {path} does not exist")
    if path.suffix.lower() == ".csv":
        return record_from_table(pd.read_csv(path), name=path.name)
    if path.suffix.lower() not in (".nc", ".nc4", ".netcdf"):
        raise ValueError(f"record file {path}: unknown format {path.suffix!r} (use .csv or .nc)")
    with xr.open_dataset(path) as ds:
        ds = ds.load()
    cols = list(CHANNEL_FILE_COLUMNS.values())
    if all(c in ds for c in cols) and "time_s" in ds.variables:
        # a motion file of the campaign format: the time axis is its time_s variable
        df = pd.DataFrame({c: ds[c].values for c in cols})
        df["time_s"] = np.asarray(ds["time_s"].values, dtype=float)
        return record_from_table(df, name=path.name)
    if "time" not in ds.variables:
        # xarray would number the samples 0, 1, 2 … (an assumed 1-Hz rate)
        raise ValueError(f"record file {path}: no time axis (neither a 'time_s' variable nor a 'time' "
                         "coordinate in s)")
    if "motion" in ds and "acceleration_sensor" in ds:
        return record_from_run(ds)
    if all(c in ds for c in cols):
        df = pd.DataFrame({c: ds[c].values for c in cols})
        df["time_s"] = np.asarray(ds["time"].values, dtype=float)
        return record_from_table(df, name=path.name)
    arrays = [v for v in ds.data_vars.values() if set(v.dims) == {"channel", "time"}]
    if len(arrays) == 1:
        rec = arrays[0].transpose("channel", "time")
        return make_record(rec.sel(channel=list(CHANNEL_NAMES)).values, rec["time"].values, name=path.name)
    raise ValueError(f"record file {path}: found neither run variables (motion, acceleration_sensor), "
                     f"nor the measured columns {cols}, nor one (channel, time) variable")
