"""IMU sensor model: what the ship's motion sensor reports for a given ship motion.

Both the synthetic "truth" and the model output pass through the same chain before
they are compared, as field IMUs / motion reference units filter what they report
(motion reference units high-pass heave and are rated to ~25 s).  The paper's
IMU (Section 2.1) measured roll, pitch, yaw and three accelerations at up to 100 Hz;
displacements were computed from them.

Two steps:

1. :func:`imu_channels` — the ideal measured channels from 6-DoF motions at the CoG in
   the berth frame (m, rad): surge, sway, heave, roll, pitch, yaw as given (the
   conventions' "Measured channels" are motions of G in E), and the accelerometer at the
   sensor point along body axes (x forward, y port, z up).
2. :func:`sensor_transfer` — the instrument: sampling at the IMU rate, a slow
   random-walk drift and white noise per channel, a high-pass on heave (and any other
   channel configured), optional quantisation, then resampling to the record's step with
   the anti-aliasing filter of the campaign loader
   (:func:`mooredsim.campaign.format.resample_uniform`).  Applied to a record from the
   model or from the synthetic truth alike.

Accelerometer
-------------
An accelerometer measures specific force ``f = a − g_vec`` (Titterton & Weston,
*Strapdown Inertial Navigation Technology*, 2nd ed., 2004, §3.2), with
``g_vec = (0, 0, −g)`` in E.  In body axes ``f_B = Rᵀ (a_E + g e_z)``, with
``R = Rz(ψ) Ry(θ) Rx(φ)`` (``mooredsim.conventions.rotation_matrix``).  The conventions
remove gravity at rest, so the reported channel is ``f_B − g e_z``:

- ``gravity_leakage = True`` (an IMU that is not gravity-compensated, with its static
  offset removed): ``acc_B = Rᵀ a_E + g (Rᵀ e_z − e_z)`` where
  ``Rᵀ e_z = (−sin θ, sin φ cos θ, cos φ cos θ)``.  With the conventions' signs (pitch
  positive bow down, roll positive starboard down, y to port) a static pitch θ reads
  ``acc_x = −g sin θ`` (bow down tilts x_B downwards, away from the upward specific
  force) and a static roll φ reads ``acc_y = +g sin φ cos θ`` (starboard down lifts the
  port-pointing y_B axis); ``acc_z = g (cos φ cos θ − 1)``.  The magnitudes are the
  classical g·sin θ and g·sin φ·cos θ leakage terms; texts that count pitch positive
  bow up, or that report gravitational acceleration instead of specific force, write
  them with the opposite signs.
- ``gravity_leakage = False`` (gravity-compensated output): ``acc_B = Rᵀ a_E``.

``a_E`` is the kinematic acceleration of the sensor point.  When it is not given,
:func:`rigid_body_sensor_acceleration` computes it by rigid-body kinematics: the
sensor's position ``r_S = r_G + R p_B`` is differentiated twice in time with a
fourth-order central difference (relative error ≈ (ω Δt)⁴ / 90: 2·10⁻⁵ for a 5-s wave
at Δt = 0.2 s), second-order at the two first and last samples.  This includes the
tangential (α × p) and centripetal (ω × (ω × p)) terms exactly, without small-angle
assumptions.

Noise, drift, high-pass, quantisation
-------------------------------------
- White noise of one-sided density ``n`` (channel units /√Hz): sampled at ``fs`` its
  standard deviation is ``n √(fs / 2)``, so the measured PSD below the anti-aliasing
  corner equals ``n²`` whatever the rate (IEEE Std 952-1997, angle/velocity random walk
  notation).
- Random-walk drift of diffusion ``q`` (channel units /√s): ``b(t)`` is a Wiener process,
  ``std[b(t + τ) − b(t)] = q √τ`` (IEEE Std 952-1997, rate random walk).
- High-pass: Butterworth of order 1 or 2, corner frequency ``1 / corner_period_s``,
  applied causally (``scipy.signal.sosfilt``), as a real-time instrument does, with the
  filter state started at steady state for the first sample.  A second-order filter at
  25 s passes a 10-s heave with gain 1/√(1 + (10/25)⁴) = 0.987 and a 200-s drift with
  gain 0.016.
- Mean removal: the displacement channels are "displacements from the mean position"
  (``docs/conventions.md``, measured channels), so ``demean`` channels (default surge,
  sway, heave) have their record mean removed, as the IMU's processing (integration of
  accelerations) cannot see a mean offset; rotations keep their mean (static heel/trim).
- Quantisation: rounding to a multiple of ``step`` at the IMU rate, last.

Random draws come from the ``numpy.random.Generator`` passed in (conventions: one stream
per process); noise and drift are drawn channel by channel in the order of
``CHANNEL_NAMES``, drift first, for reproducibility.
"""

from __future__ import annotations

import copy

import numpy as np
import xarray as xr

from mooredsim.campaign.format import check_record, make_record, resample_uniform
from mooredsim.conventions import CHANNEL_NAMES, DOFS, rotation_matrix
from mooredsim.versions import CAMPAIGN as CAMPAIGN_VERSION

#: default sensor configuration (SI: densities in channel units /√Hz and /√s, steps in
#: channel units; rotations in rad)
SENSOR_DEFAULTS = {
    "sample_rate_hz": None,    # IMU sampling rate; None: work at the record's own rate
    "gravity_leakage": True,   # accelerometer not gravity-compensated
    "noise_density": {},       # channel -> white-noise density
    "drift_density": {},       # channel -> random-walk diffusion
    "quantisation": {},        # channel -> step
    "highpass": {"channels": ["heave"], "order": 2, "corner_period_s": 25.0},
    "demean": ["surge", "sway", "heave"],  # channels reported about their record mean
    "g_m_s2": 9.81,
}
AXES = ("x", "y", "z")


def sensor_position_body(position_ship_m, cog_ship_m) -> np.ndarray:
    """Sensor position in the body frame B (m) from ship-frame coordinates.

    Both arguments are ``{x, y, z}`` mappings (or 3-sequences) in the ship-fixed frame:
    x from midship positive forward, y from the centreline positive to port, z from
    the baseline positive up (``docs/conventions.md``); B is parallel with origin at G.
    """
    def vec(v, what):
        if isinstance(v, dict):
            missing = [k for k in AXES if k not in v]
            if missing:
                raise ValueError(f"{what} lacks key(s) {missing}; expected x, y, z in m")
            v = [v[k] for k in AXES]
        v = np.asarray(v, dtype=float)
        if v.shape != (3,) or not np.all(np.isfinite(v)):
            raise ValueError(f"{what} must be three finite numbers (x, y, z) in m, got {v}")
        return v
    return vec(position_ship_m, "sensor position") - vec(cog_ship_m, "CoG position")


def _motions_array(motions) -> tuple[np.ndarray, np.ndarray]:
    """(time (n,), q (n, 6)) from a DataArray with dims time and dof (labels DOFS)."""
    if not isinstance(motions, xr.DataArray) or set(motions.dims) != {"time", "dof"}:
        raise ValueError("motions must be an xarray.DataArray with dims ('time', 'dof') "
                         f"(dof labels {list(DOFS)}; m and rad)")
    labels = [str(d) for d in motions["dof"].values]
    missing = [d for d in DOFS if d not in labels]
    if missing:
        raise ValueError(f"motions lack dof(s) {missing}; expected {list(DOFS)}")
    q = np.asarray(motions.sel(dof=list(DOFS)).transpose("time", "dof").values, dtype=float)
    t = np.asarray(motions["time"].values, dtype=float)
    if t.size < 5:
        raise ValueError(f"motions need at least 5 time samples, got {t.size}")
    dt = np.diff(t)
    if not np.allclose(dt, dt[0], rtol=1e-6, atol=1e-12) or dt[0] <= 0:
        raise ValueError("motions: time must be uniformly sampled and increasing")
    if not np.all(np.isfinite(q)):
        raise ValueError("motions contain non-finite values")
    return t, q


def _rotations(q: np.ndarray) -> np.ndarray:
    """Body → earth rotation matrices (n, 3, 3) of ``R = Rz Ry Rx`` for each sample."""
    # rotation_matrix is elementwise in its angles: arrays give (3, 3, n)
    return np.moveaxis(np.asarray(rotation_matrix(q[:, 3], q[:, 4], q[:, 5])), -1, 0)


def _second_derivative(x: np.ndarray, dt: float) -> np.ndarray:
    """d²x/dt² along axis 0: 4th-order central differences, 2nd-order at the ends."""
    d2 = np.empty_like(x)
    d2[2:-2] = (-x[4:] + 16 * x[3:-1] - 30 * x[2:-2] + 16 * x[1:-3] - x[:-4]) / (12 * dt * dt)
    d2[1] = (x[2] - 2 * x[1] + x[0]) / dt**2
    d2[-2] = (x[-1] - 2 * x[-2] + x[-3]) / dt**2
    d2[0] = (2 * x[0] - 5 * x[1] + 4 * x[2] - x[3]) / dt**2
    d2[-1] = (2 * x[-1] - 5 * x[-2] + 4 * x[-3] - x[-4]) / dt**2
    return d2


def rigid_body_sensor_acceleration(motions: xr.DataArray, position_b) -> xr.DataArray:
    """Kinematic acceleration of the sensor point, along body axes (m s-2, no gravity).

    ``motions`` (time, dof) at G in E (m, rad); ``position_b`` the sensor in B (m).
    Returns a DataArray (time, axis) with axis ``x, y, z``.
    """
    t, q = _motions_array(motions)
    p = np.asarray(position_b, dtype=float).reshape(3)
    R = _rotations(q)
    r_s = q[:, :3] + R @ p
    a_e = _second_derivative(r_s, t[1] - t[0])
    a_b = np.einsum("nji,nj->ni", R, a_e)  # Rᵀ a_E
    da = xr.DataArray(a_b, dims=("time", "axis"), coords={"time": t, "axis": list(AXES)},
                      name="sensor_acceleration", attrs={"units": "m s-2", "frame": "body (x fwd, y port, z up)"})
    da["time"].attrs["units"] = "s"
    return da


def gravity_in_body(roll, pitch, g: float = 9.81) -> np.ndarray:
    """Gravity leakage ``g (Rᵀ e_z − e_z)`` (n, 3), m s-2, for roll φ and pitch θ in rad.

    ``= g (−sin θ, sin φ cos θ, cos φ cos θ − 1)``; independent of yaw.
    """
    roll = np.asarray(roll, dtype=float)
    pitch = np.asarray(pitch, dtype=float)
    return g * np.stack([-np.sin(pitch), np.sin(roll) * np.cos(pitch),
                         np.cos(roll) * np.cos(pitch) - 1.0], axis=-1)


def imu_channels(motions: xr.DataArray, position_b, *, acc_body: xr.DataArray | None = None,
                 gravity_leakage: bool = True, g: float = 9.81) -> xr.DataArray:
    """Ideal measured channels (no noise, no filter): a record (channel, time) in SI.

    Parameters
    ----------
    motions : DataArray (time, dof), motion of G in E (m, rad), dof labels ``DOFS``.
    position_b : sensor position in B, m (see :func:`sensor_position_body`).
    acc_body : optional DataArray (time, axis) — kinematic acceleration of the sensor point
        along body axes (m s-2, gravity excluded), on the time of ``motions``; computed by
        :func:`rigid_body_sensor_acceleration` when None.
    gravity_leakage : add ``g (Rᵀ e_z − e_z)`` (module docstring for signs).
    g : gravity, m s-2.
    """
    t, q = _motions_array(motions)
    if acc_body is None:
        acc = rigid_body_sensor_acceleration(motions, position_b).values
    else:
        if not isinstance(acc_body, xr.DataArray) or set(acc_body.dims) != {"time", "axis"}:
            raise ValueError("acc_body must be a DataArray with dims ('time', 'axis'), axis labels x, y, z (m s-2)")
        acc = np.asarray(acc_body.sel(axis=list(AXES)).transpose("time", "axis").values, dtype=float)
        if acc.shape[0] != t.size or not np.allclose(acc_body["time"].values, t):
            raise ValueError("acc_body must be on the same time samples as motions")
    if gravity_leakage:
        acc = acc + gravity_in_body(q[:, 3], q[:, 4], g)
    data = np.vstack([q.T, acc.T])
    return make_record(data, t, attrs={"sensor_position_b_m": np.asarray(position_b, dtype=float),
                                       "gravity_leakage": int(bool(gravity_leakage))})


def _resolve(sensor_cfg: dict | None) -> dict:
    cfg = copy.deepcopy(SENSOR_DEFAULTS)
    for key, val in (sensor_cfg or {}).items():
        if key not in cfg:
            raise ValueError(f"sensor configuration: unknown key {key!r}; known keys {sorted(cfg)}")
        cfg[key] = val
    for key in ("noise_density", "drift_density", "quantisation"):
        table = cfg[key] or {}
        if not isinstance(table, dict):
            raise ValueError(f"sensor configuration: {key} must map channel names to values")
        for ch, v in table.items():
            if ch not in CHANNEL_NAMES:
                raise ValueError(f"sensor configuration: {key}.{ch}: unknown channel; expected one of {list(CHANNEL_NAMES)}")
            if not (np.isfinite(v) and v >= 0):
                raise ValueError(f"sensor configuration: {key}.{ch} must be ≥ 0, got {v}")
        cfg[key] = table
    hp = cfg["highpass"]
    if hp:
        unknown = set(hp) - {"channels", "order", "corner_period_s"}
        if unknown:
            raise ValueError(f"sensor configuration: highpass has unknown key(s) {sorted(unknown)}")
        if hp.get("order", 2) not in (1, 2):
            raise ValueError(f"sensor configuration: highpass.order must be 1 or 2, got {hp.get('order')}")
        if not hp.get("corner_period_s", 25.0) > 0:
            raise ValueError("sensor configuration: highpass.corner_period_s must be > 0")
        bad = [c for c in hp.get("channels", []) if c not in CHANNEL_NAMES]
        if bad:
            raise ValueError(f"sensor configuration: highpass.channels {bad} unknown; expected {list(CHANNEL_NAMES)}")
    demean = cfg["demean"] or []
    bad = [c for c in demean if c not in CHANNEL_NAMES]
    if bad:
        raise ValueError(f"sensor configuration: demean channels {bad} unknown; expected {list(CHANNEL_NAMES)}")
    cfg["demean"] = list(demean)
    rate = cfg["sample_rate_hz"]
    if rate is not None and not rate > 0:
        raise ValueError(f"sensor configuration: sample_rate_hz must be > 0 or null, got {rate}")
    return cfg


def highpass_sos(order: int, corner_period_s: float, fs: float) -> np.ndarray:
    """Second-order sections of a Butterworth high-pass (corner 1/corner_period_s Hz) at fs Hz.

    The numbers of ``scipy.signal.butter(order, fc, btype="highpass", fs=fs,
    output="sos")``, computed by :func:`mooredsim.analysis.highpass.butter_highpass_sos`
    (scipy's design transcribed bit for bit, without the ≈ 0.8 s CPU import of
    ``scipy.signal``), the one design shared by the campaign and the catalog's sensor chain.
    """
    fc = 1.0 / corner_period_s
    if fc >= 0.5 * fs:
        raise ValueError(f"high-pass corner {fc:g} Hz is not below the Nyquist frequency {0.5 * fs:g} Hz")
    from mooredsim.analysis.highpass import butter_highpass_sos

    return butter_highpass_sos(order, fc, fs)


def sensor_transfer(record: xr.DataArray, sensor_cfg: dict | None = None, *,
                    rng: np.random.Generator | None = None, keep_sensor_rate: bool = False) -> xr.DataArray:
    """Pass a record (channel, time) in SI through the instrument chain; same grid out.

    With ``keep_sensor_rate=True`` the output stays at the IMU rate (what the instrument
    logs, e.g. 100 Hz, to write a synthetic campaign file); loading that file resamples it
    with the same filter, giving the default output.

    ``sensor_cfg`` keys (SI; defaults :data:`SENSOR_DEFAULTS`): ``sample_rate_hz`` (IMU
    rate, Hz, or None for the record's rate), ``gravity_leakage`` (used by
    :func:`imu_measure` only), ``noise_density`` {channel: units/√Hz},
    ``drift_density`` {channel: units/√s}, ``quantisation`` {channel: step},
    ``highpass`` {channels, order (1|2), corner_period_s} or None, ``demean`` [channels]
    (record mean removed; default surge, sway, heave), ``g_m_s2``.
    ``rng`` is required when noise or drift is configured.

    The record must be uniformly sampled and finite (split gappy records into segments
    first).  Returns a new record with the same channels and time.
    """
    check_record(record, "record")
    cfg = _resolve(sensor_cfg)
    rec = record.sel(channel=list(CHANNEL_NAMES)).transpose("channel", "time")
    x = np.asarray(rec.values, dtype=float)
    if not np.all(np.isfinite(x)):
        raise ValueError("sensor_transfer needs a finite record: split it into gap-free segments first")
    t = np.asarray(rec["time"].values, dtype=float)
    dt = np.diff(t)
    if not np.allclose(dt, dt[0], rtol=1e-6, atol=1e-12):
        raise ValueError("sensor_transfer: record time must be uniformly sampled")
    fs_rec = 1.0 / float(dt[0])
    fs = float(cfg["sample_rate_hz"] or fs_rec)
    n_rec = t.size
    hi = resample_uniform(x, fs_rec, fs, axis=1) if fs != fs_rec else x.copy()
    n = hi.shape[1]
    needs_rng = any(v > 0 for v in cfg["noise_density"].values()) or any(v > 0 for v in cfg["drift_density"].values())
    if needs_rng and not isinstance(rng, np.random.Generator):
        raise ValueError("sensor_transfer: noise or drift is configured, pass rng=numpy.random.Generator")
    for i, ch in enumerate(CHANNEL_NAMES):
        q = cfg["drift_density"].get(ch, 0.0)
        if q > 0:
            hi[i] += np.cumsum(rng.normal(0.0, q * np.sqrt(1.0 / fs), n))
        s = cfg["noise_density"].get(ch, 0.0)
        if s > 0:
            hi[i] += rng.normal(0.0, s * np.sqrt(0.5 * fs), n)
    hp = cfg["highpass"]
    if hp and hp.get("channels"):
        from scipy import signal

        sos = highpass_sos(int(hp.get("order", 2)), float(hp.get("corner_period_s", 25.0)), fs)
        zi0 = signal.sosfilt_zi(sos)
        for ch in hp["channels"]:
            i = CHANNEL_NAMES.index(ch)
            hi[i], _ = signal.sosfilt(sos, hi[i], zi=zi0 * hi[i, 0])
    for ch in cfg["demean"]:
        i = CHANNEL_NAMES.index(ch)
        hi[i] -= hi[i].mean()
    for ch, step in cfg["quantisation"].items():
        if step > 0:
            i = CHANNEL_NAMES.index(ch)
            hi[i] = np.round(hi[i] / step) * step
    attrs = dict(record.attrs)
    attrs.update({"sensor_sample_rate_hz": fs, "sensor_chain": "mooredsim.campaign.sensor.sensor_transfer",
                  "campaign_version": CAMPAIGN_VERSION})
    if keep_sensor_rate:
        return make_record(hi, t[0] + np.arange(n) / fs, attrs=attrs)
    out = resample_uniform(hi, fs, fs_rec, axis=1)[:, :n_rec] if fs != fs_rec else hi
    if out.shape[1] != n_rec:
        raise RuntimeError(f"resampling returned {out.shape[1]} samples for {n_rec}")
    return make_record(out, t, attrs=attrs)


def imu_measure(motions: xr.DataArray, position_b, sensor_cfg: dict | None = None, *,
                rng: np.random.Generator | None = None, acc_body: xr.DataArray | None = None,
                keep_sensor_rate: bool = False) -> xr.DataArray:
    """:func:`imu_channels` then :func:`sensor_transfer`: the measured record of a motion.

    ``gravity_leakage`` and ``g_m_s2`` are read from ``sensor_cfg``.
    """
    cfg = _resolve(sensor_cfg)
    ideal = imu_channels(motions, position_b, acc_body=acc_body,
                         gravity_leakage=bool(cfg["gravity_leakage"]), g=float(cfg["g_m_s2"]))
    return sensor_transfer(ideal, cfg, rng=rng, keep_sensor_rate=keep_sensor_rate)
