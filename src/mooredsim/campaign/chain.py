"""The model's output as the instrument reports it.

Model and measurement must pass through the same sensor chain before they are compared
(field IMUs high-pass heave and report displacements about their mean;
motion-reference-unit practice), and an instrument adds its own noise: where the ship
barely moves (the accelerations in the low-frequency bands) the measured energy *is*
the IMU's white noise, and a model compared without it looks "too quiet" there.

Every model run is therefore passed through ``campaign.sensor`` as the instrument:

- the deterministic part — gravity leakage into the accelerometers, high-pass filters,
  demeaning;
- the instrument's stochastic terms (:mod:`mooredsim.campaign.instrument`: white-noise
  density and random-walk drift per channel, IEEE Std 952 / 1293 terms), drawn from
  :func:`mooredsim.campaign.instrument.noise_rng` of the run's (seed, hour index): the
  same seed gives the same numbers, whatever the job partitioning, and every
  configuration and effect of one (hour, seed) gets the same draws (common random
  numbers, like the waves).

Quantisation and the IMU's own sampling rate belong to the field and are applied only
when a synthetic truth is measured (``FIELD_KEYS``); the estimator settings
(``noise_estimate``) are read by :func:`mooredsim.campaign.instrument.instrument_noise`,
not by the chain.
"""

from __future__ import annotations

import numpy as np
import xarray as xr

from .instrument import NOISE_KEYS, noise_rng
from .sensor import imu_measure

#: sensor keys that describe the sampling of the real instrument, never applied to
#: model output
FIELD_KEYS = ("quantisation", "sample_rate_hz")
#: sensor keys of the configuration that are settings, not parts of the chain
SETTING_KEYS = ("noise_estimate",)


def model_sensor(sensor_cfg: dict | None) -> dict:
    """The part of a sensor configuration that is applied to model output (the
    deterministic chain and the noise terms)."""
    return {k: v for k, v in (sensor_cfg or {}).items() if k not in FIELD_KEYS + SETTING_KEYS}


def deterministic_sensor(sensor_cfg: dict | None) -> dict:
    """The deterministic part of the model's sensor chain (no noise terms)."""
    return {k: v for k, v in model_sensor(sensor_cfg).items() if k not in NOISE_KEYS}


def has_noise(sensor_cfg: dict | None) -> bool:
    """Whether the chain of ``sensor_cfg`` adds any noise or drift."""
    cfg = sensor_cfg or {}
    return any(float(v) > 0 for key in NOISE_KEYS for v in (cfg.get(key) or {}).values())


def run_rng(run: xr.Dataset) -> np.random.Generator:
    """:func:`~mooredsim.campaign.instrument.noise_rng` of a solver run (its ``seed`` and
    ``hour_index`` attributes, set by :func:`mooredsim.solver.run.run_case`)."""
    try:
        return noise_rng(int(run.attrs["seed"]), int(run.attrs["hour_index"]))
    except KeyError as err:
        raise KeyError(f"model run lacks the attribute {err.args[0]!r}, needed to seed the instrument noise") from None


def model_record(run: xr.Dataset, sensor_cfg: dict | None, *, rng: np.random.Generator | None = None) -> xr.DataArray:
    """A solver run (``motion`` (time, dof), ``acceleration_sensor`` (time, axis)) as a
    record (channel, time) in SI, through the model's sensor chain of ``sensor_cfg``.

    The noise terms (if any) are drawn from ``rng``, by default :func:`run_rng` of the run.
    """
    for var in ("motion", "acceleration_sensor"):
        if var not in run:
            raise KeyError(f"model run lacks variable {var!r} (has {sorted(run.data_vars)})")
    cfg = model_sensor(sensor_cfg)
    if has_noise(cfg) and rng is None:
        rng = run_rng(run)
    return imu_measure(run["motion"], (0.0, 0.0, 0.0), cfg, rng=rng, acc_body=run["acceleration_sensor"])
