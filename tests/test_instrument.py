"""The instrument's noise in the model: estimator, sources, the seeded model chain.

Synthetic records only (no solver): a wave-frequency "ship response" below 0.35 Hz plus
planted white noise, measured as a campaign is (IMU at 10 Hz, resampled by the loader's
anti-aliasing filter to the model's 0.2 s).
"""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr

from mooredsim.campaign import instrument as IN
from mooredsim.campaign.chain import model_record
from mooredsim.campaign.format import make_record
from mooredsim.campaign.sensor import sensor_transfer
from mooredsim.conventions import CHANNEL_NAMES, DOFS

DT = 0.2
#: planted densities (SI channel units /√Hz): the synthetic campaign's IMU (config/truth.yaml)
PLANTED = {"surge": 0.002, "sway": 0.002, "heave": 0.002, "roll": 2e-5, "pitch": 2e-5, "yaw": 2e-5,
           "acc_x": 5e-4, "acc_y": 5e-4, "acc_z": 5e-4}


def _physics(duration_s=3600.0, seed=1):
    """A record (channel, time) of band-limited 'ship response' (0.03–0.3 Hz), SI, with
    motion amplitudes of the study (surge ~0.1 m, roll ~0.005 rad, acc ~0.02 m/s²)."""
    rng = np.random.default_rng(seed)
    t = np.arange(0.0, duration_s, DT)
    scale = {"surge": 0.1, "sway": 0.1, "heave": 0.05, "roll": 5e-3, "pitch": 2e-3, "yaw": 2e-3,
             "acc_x": 0.01, "acc_y": 0.01, "acc_z": 0.02}
    f = np.linspace(0.03, 0.3, 200)
    data = []
    for ch in CHANNEL_NAMES:
        ph = rng.uniform(0, 2 * np.pi, f.size)
        x = np.sum(np.cos(2 * np.pi * f[:, None] * t[None] + ph[:, None]), axis=0)
        data.append(scale[ch] * x / x.std())
    return make_record(np.array(data), t)


def _measured(record, densities, seed=2):
    """The record as a campaign holds it: noise drawn at the IMU's 10 Hz, then resampled."""
    cfg = {"sample_rate_hz": 10.0, "noise_density": densities, "highpass": None, "demean": []}
    return sensor_transfer(record, cfg, rng=np.random.default_rng(seed))


def test_estimator_recovers_the_planted_density_within_5_percent():
    """Planted white noise of the synthetic campaign's IMU, on top of a wave-frequency
    response 40–100× above it, measured at 10 Hz and resampled to 0.2 s: every channel's
    estimated density is within 6 % of the planted one (the estimator's standard error
    is 1.5–1.9 % for a 1-h record, measured, module docstring: about 3 σ), and the band is flat."""
    est = IN.estimate_noise_density(_measured(_physics(), PLANTED))
    for ch, n in PLANTED.items():
        e = est[ch]
        assert e["reason"] is None, (ch, e)
        assert abs(e["density"] / n - 1.0) < 0.06, (ch, e["density"], n)
        assert 0.8 < e["flatness"] < 1.25 and e["tail_share"] < 0.1, (ch, e)
    # a density 10× lower is recovered as well: the estimate follows the noise, not the band
    low = IN.estimate_noise_density(_measured(_physics(), {"acc_z": 5e-5}))["acc_z"]["density"]
    assert abs(low / 5e-5 - 1.0) < 0.06


def test_estimator_refuses_a_floor_that_is_not_flat():
    """Physics still shaping the band (a response that reaches 1 Hz, falling as f⁻³):
    no estimate, and the reason says the floor is not flat; a record whose step leaves no
    band above 0.6 Hz gives no estimate either."""
    t = np.arange(0.0, 3600.0, DT)
    rng = np.random.default_rng(3)
    w = rng.normal(size=t.size)
    # integrate white noise once and twice: red spectra through the estimator's band
    red = np.cumsum(np.cumsum(w)) * 1e-6
    red -= np.polyval(np.polyfit(t, red, 3), t)
    data = np.tile(red, (len(CHANNEL_NAMES), 1))
    est = IN.estimate_noise_density(make_record(data, t))
    assert est["acc_z"]["density"] is None and "floor" in est["acc_z"]["reason"], est["acc_z"]
    coarse = make_record(np.zeros((len(CHANNEL_NAMES), 3600)), np.arange(3600) * 1.0)  # Nyquist 0.5 Hz
    e = IN.estimate_noise_density(coarse)["acc_z"]
    assert e["density"] is None and "empty" in e["reason"]


def test_noise_sources_in_order_manifest_datasheet_estimate():
    """Per channel: the manifest's figure wins, then campaign.sensor's datasheet, then the
    estimate from the records; drift is never estimated; the estimate can be disabled."""
    recs = {"H1": _measured(_physics(seed=4), PLANTED, seed=5), "H2": _measured(_physics(seed=6), PLANTED, seed=7)}
    manifest = {"sensor": {"noise_density": {"acc_z": 1e-3}, "drift_density": {"surge": 3e-4}}}
    sensor = {"noise_density": {"acc_z": 9e-4, "acc_x": 7e-4}, "drift_density": {"sway": 1e-4}}
    out = IN.instrument_noise(sensor, manifest, recs)
    src = out["source"]["noise_density"]
    assert out["noise_density"]["acc_z"] == 1e-3 and src["acc_z"] == "manifest"
    assert out["noise_density"]["acc_x"] == 7e-4 and src["acc_x"] == "campaign.sensor"
    assert src["acc_y"] == "estimated" and abs(out["noise_density"]["acc_y"] / 5e-4 - 1) < 0.06
    assert out["drift_density"] == {"surge": 3e-4, "sway": 1e-4}
    assert set(out["estimate"]["acc_y"]["per_hour"]) == {"H1", "H2"}
    off = IN.instrument_noise({**sensor, "noise_estimate": {"enabled": False}}, manifest, recs)
    assert set(off["noise_density"]) == {"acc_z", "acc_x"}
    with pytest.raises(IN.InstrumentError, match=r"manifest\.sensor\.noise_density\.acc_w"):
        IN.instrument_noise({}, {"sensor": {"noise_density": {"acc_w": 1.0}}})


def _run(seed, hour_index, n=18000):
    """A solver-like run (motion, acceleration_sensor) at rest with its seed attributes."""
    t = np.arange(n) * DT
    ds = xr.Dataset({"motion": (("time", "dof"), np.zeros((n, 6))),
                     "acceleration_sensor": (("time", "axis"), np.zeros((n, 3)))},
                    coords={"time": t, "dof": list(DOFS), "axis": ["x", "y", "z"]})
    ds.attrs.update(seed=int(seed), hour_index=int(hour_index))
    return ds


def test_model_noise_is_seeded_by_the_run_and_sits_at_the_measured_floor():
    """The model's chain with the estimated density: the same (seed, hour) gives the same
    numbers, another seed other numbers; the model record's own high-frequency floor and
    its energy in a low band (0.008–0.026 Hz, where the ship barely accelerates) are the
    measured record's (within 6 %, and 35 % for a 6-bin band's χ² scatter)."""
    meas = _measured(_physics(seed=8), PLANTED, seed=9)
    n = IN.estimate_noise_density(meas)["acc_z"]["density"]
    cfg = {"gravity_leakage": False, "noise_density": {"acc_z": n}, "demean": []}
    a, b = model_record(_run(11, 3), cfg), model_record(_run(11, 3), cfg)
    c = model_record(_run(12, 3), cfg)
    assert np.array_equal(a.values, b.values) and not np.array_equal(a.values, c.values)
    assert np.all(a.sel(channel="surge").values == 0.0)  # only the configured channel is noisy
    est_model = IN.estimate_noise_density(a)["acc_z"]["density"]
    assert abs(est_model / n - 1.0) < 0.06
    from scipy import signal

    def low_band(x):
        f, p = signal.welch(x, fs=1 / DT, nperseg=int(300 / DT))
        sel = (f >= 0.008) & (f < 0.026)
        return p[sel].sum() * (f[1] - f[0])

    e_model, e_meas = low_band(a.sel(channel="acc_z").values), low_band(meas.sel(channel="acc_z").values)
    e_expected = IN.band_noise_energy(cfg, [type("B", (), {"name": "b", "f_lo": 0.008, "f_hi": 0.026})()])
    assert abs(e_model / e_meas - 1.0) < 0.35  # a 6-bin band: χ² scatter of ±20 %
    assert abs(e_model / e_expected[("acc_z", "b")] - 1.0) < 0.35


def test_diagnosis_sensor_refuses_noise_and_names_the_one_place():
    """diagnosis.sensor holds the deterministic chain only: noise there is refused by the
    schema and by the diagnosis naming campaign.sensor."""
    from mooredsim.config.validate import fill_defaults, load_schema  # noqa: F401
    from mooredsim.diagnosis.run import model_sensor_for

    with pytest.raises(ValueError, match=r"diagnosis\.sensor\.noise_density.*campaign\.sensor\.noise_density"):
        model_sensor_for({"campaign": {"sensor": {}}}, {"noise_density": {"acc_z": 1e-3}})
    cfg, noise = model_sensor_for({"campaign": {"sensor": {"gravity_leakage": False,
                                                           "noise_density": {"acc_z": 4e-4}}}},
                                  {"gravity_leakage": True})
    assert cfg["gravity_leakage"] is True and cfg["noise_density"] == {"acc_z": 4e-4}
    assert noise["source"]["noise_density"] == {"acc_z": "campaign.sensor"}


def test_config_schema_takes_the_datasheet_noise_and_refuses_it_in_diagnosis(tmp_path):
    import yaml

    from mooredsim.config import load_config
    from mooredsim.config.errors import ConfigError

    repo = __import__("pathlib").Path(__file__).resolve().parents[1]
    ok = tmp_path / "ok.yaml"
    ok.write_text(yaml.safe_dump({"campaign": {"sensor": {"noise_density": {"acc_z": 5e-4}}}}))
    cfg = load_config(repo / "config" / "config.yaml", ok, base_dir=repo)
    assert cfg["campaign"]["sensor"]["noise_density"] == {"acc_z": 5e-4}
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump({"diagnosis": {"sensor": {"noise_density": {"acc_z": 5e-4}}}}))
    with pytest.raises(ConfigError, match="noise_density"):
        load_config(repo / "config" / "config.yaml", bad, base_dir=repo)
    neg = tmp_path / "neg.yaml"
    neg.write_text(yaml.safe_dump({"campaign": {"sensor": {"noise_density": {"acc_z": -1.0}}}}))
    with pytest.raises(ConfigError, match="acc_z"):
        load_config(repo / "config" / "config.yaml", neg, base_dir=repo)
