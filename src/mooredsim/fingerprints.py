"""Fingerprints of the model components: a tiny, fixed reference computation per
component of :mod:`mooredsim.versions`, its outputs rounded and hashed.

A fingerprint changes when the numbers of a component change; the one stored for the
component's current version (``fingerprints.json`` beside this module) is checked by
``tests/test_fingerprints.py``.  A mismatch means: bump the component's version in
:mod:`mooredsim.versions` and record the new fingerprint with
``python -m mooredsim.versions --record`` (docs/versions.md).

Every input is fixed here (no configuration file; the signals are sums of sines with
fixed incommensurate frequencies, and the one random draw, the forcing's wave field, uses
a fixed-seed PCG64 generator), so the fingerprint depends on the code alone.  Each computation takes well under a few seconds.

Rounding
--------
Each output array is quantised to :data:`SIG_DIGITS` significant digits *relative to
its largest magnitude* (``round(x / max|x| · 10**SIG_DIGITS)``), then hashed with its
shape and that magnitude (to SIG_DIGITS significant digits).  Eight digits: a change of the physics or numerics moves the outputs by far
more than 1e-8 of their scale, while the noise between platforms, BLAS/LAPACK builds
and SIMD paths stays orders of magnitude below the rounding step: a relative
perturbation of 1e-15 of the solver's excitation moves the outputs of its 60-s run by
6e-14 of their scale (measured).  Scaling by the
array's maximum rather than by each value keeps values that are zero up to rounding
(e.g. 1e-17 where exact arithmetic gives 0) from deciding the hash.  A value lying
within the noise of a rounding boundary can still flip (probability ~ noise / step
per value, < 1e-3 per fingerprint here); re-running on the reference machine decides.
"""

from __future__ import annotations

import hashlib
import json
import tempfile
from pathlib import Path

import numpy as np

SIG_DIGITS = 8


def quantise(a) -> list:
    """[shape, scale, integer codes] of ``a``: the codes are ``a`` rounded to SIG_DIGITS
    relative to ``scale = max |a|``, itself given to SIG_DIGITS significant digits (so a
    uniform rescaling of the array changes the fingerprint too).

    NaN → code ``"nan"``, ±inf → ``"inf"`` / ``"-inf"`` (kept distinct from numbers)."""
    a = np.asarray(a, dtype=float)
    flat = a.ravel()
    finite = np.isfinite(flat)
    scale = float(np.max(np.abs(flat[finite]))) if finite.any() else 0.0
    codes: list = []
    q = np.zeros(flat.shape, dtype=np.int64)
    if scale > 0:
        q[finite] = np.round(flat[finite] / scale * 10.0 ** SIG_DIGITS).astype(np.int64)
    for v, ok, qi in zip(flat, finite, q):
        codes.append(int(qi) if ok else ("nan" if np.isnan(v) else ("inf" if v > 0 else "-inf")))
    return [list(a.shape), f"{scale:.{SIG_DIGITS - 1}e}", codes]  # the scale to SIG_DIGITS digits too


def digest(outputs: dict) -> str:
    """sha256 (hex) of the quantised ``outputs`` {name: array or str}, names sorted."""
    payload = {}
    for k in sorted(outputs):
        v = outputs[k]
        payload[k] = v if isinstance(v, str) else quantise(v)
    return hashlib.sha256(json.dumps(payload, sort_keys=True, separators=(",", ":")).encode()).hexdigest()


# --- fixed inputs -----------------------------------------------------------------

_DT = 0.2


def _signal(t, freqs, amps, phases):
    return sum(a * np.sin(2 * np.pi * f * t + p) for f, a, p in zip(freqs, amps, phases))


def _motions(n=3000, dt=_DT, scale=1.0):
    """(time, 6) motions: sums of sines (m, rad), 600 s at 0.2 s by default."""
    t = np.arange(n) * dt
    cols = []
    for k in range(6):
        f = np.array([0.009, 0.031, 0.083, 0.121, 0.171]) * (1.0 + 0.07 * k)
        a = np.array([0.30, 0.12, 0.05, 0.03, 0.01]) * (1.0 if k < 3 else 0.01) * scale
        cols.append(_signal(t, f, a, 0.7 * k + np.arange(5)))
    return t, np.stack(cols, axis=1)


def _record9(n=3000, dt=_DT):
    """(channel, time) analysis record: 6 motions and 3 accelerations."""
    t, q = _motions(n, dt)
    acc = np.stack([_signal(t, [0.083 + 0.01 * i, 0.131], [0.02, 0.01], [i, 2 * i]) for i in range(3)], axis=1)
    return t, np.concatenate([q, acc], axis=1).T


_ANALYSIS = {"bin_width_motion": 0.05, "bin_width_acc_ms2": 0.025, "bin_width_tzz_motion_s": 2.5,
             "bin_width_tzz_acc_s": 1.5, "f_max_hz": 0.33, "segment_s": 200.0}


# --- the components ---------------------------------------------------------------

def hydro() -> dict:
    """A coarse hull mesh of the study hull form (8 × 4 panels per half hull and lid),
    and the retardation function and frequency-domain state-space fit of a closed-form
    radiation curve."""
    from mooredsim.hydro import hull, retardation, vectorfit
    from mooredsim.solver.radiation import closed_form_database

    form = hull.solve_hull_form({"block_coefficient": 0.60, "midship_coefficient": 0.97, "bilge_radius_m": 2.0,
                                 "entrance_length_fraction": 0.35, "run_length_fraction": 0.30,
                                 "transom_width_fraction": 0.70}, 159.0, 26.4, 6.4)
    verts, faces = hull.half_hull_arrays(form, 8, 4, "graded")
    lv, lf = hull.half_lid_arrays(form, 8, 4, 0.7)[:2]
    db = closed_form_database(coupling=0.3)
    om = db.omega.values
    B = db.radiation_damping.values[:, 2, 2]
    t, K = retardation.retardation_kernel(om, B, memory_s=40.0, dt_s=_DT, omega_cut=float(om[-1]))
    # the frequency-domain radiation fit of the heave coupling: B + iω(A − A∞)
    A = db.added_mass.values[:, 2, 2] - db.added_mass_inf.values[2, 2]
    s_ = 1j * om
    H = B + s_ * A
    poles = vectorfit.vector_fit(s_, H, np.ones(om.size), 3)
    coef = vectorfit.residues(s_, H, np.ones(om.size), poles)
    Am, _, _ = vectorfit.to_state_space(poles, coef)
    Bk = retardation.damping_from_kernel(t, K, om)
    return {"hull_vertices": verts, "hull_faces": np.asarray(faces, float), "lid_vertices": lv,
            "lid_faces": np.asarray(lf, float), "kernel": K, "damping_from_kernel": Bk,
            "ss_poles": np.sort_complex(np.linalg.eigvals(Am)).view(float),
            "ss_fit": vectorfit.evaluate(s_, poles, coef).view(float)}


def forcing() -> dict:
    """Spectra (JONSWAP, TMA), dispersion, and a 200-s directional wave field drawn from
    a fixed-seed generator (numpy's PCG64 stream is fixed for a given seed)."""
    from mooredsim.forcing import spectra, synthesis

    f = np.linspace(0.02, 0.4, 60)
    parts = [spectra.partition_from_dict({"hm0_m": 0.8, "tp_s": 9.0, "dm_deg": 200.0, "spread_deg": 20.0}, 0.0, 21.4),
             spectra.partition_from_dict({"hm0_m": 0.3, "tp_s": 16.0, "dm_deg": 240.0, "shape": "tma"}, 0.0, 21.4)]
    wf = synthesis.build_wave_field(parts, np.arange(1001) * _DT, np.random.Generator(np.random.PCG64(7)),
                                    f_max_hz=0.5, depth=21.4)
    out = {"jonswap": spectra.jonswap(f, 1.2, 10.0), "tma": spectra.tma(f, 1.2, 10.0, 21.4),
           "wavenumber": spectra.wavenumber(2 * np.pi * f, 21.4),
           "group_velocity": spectra.group_velocity(2 * np.pi * f, 21.4)}
    for name in ("omega", "amplitude", "phase", "beta"):
        if hasattr(wf, name):
            out[f"field_{name}"] = np.asarray(getattr(wf, name), float)
    return out


def _tiny_system():
    """4 lines and 2 fenders of ship-like geometry (round numbers)."""
    from mooredsim.mooring.system import MooringSystem

    hb = 13.2
    cog = np.array([0.0, hb + 0.05, 4.0])
    fx, bx = np.array([70.0, 30.0, -30.0, -70.0]), np.array([100.0, 5.0, -5.0, -100.0])
    fair = np.stack([fx, np.full(4, -hb + 0.5), np.full(4, 5.5)], axis=1)
    boll = np.stack([bx, np.full(4, -3.0), np.full(4, 2.5)], axis=1)
    fpos = np.array([[-40.0, cog[1] - hb - 0.05, 2.0], [40.0, cog[1] - hb - 0.05, 2.0]])
    defl = np.array([0.0, 0.10, 0.20, 0.35, 0.50, 0.60, 0.70]) * 1.6
    reac = np.array([0.0, 0.48, 0.79, 1.00, 0.84, 0.68, 1.00]) * 1.2e6
    mbl = 6.0e5
    return MooringSystem(
        cog_rest_E=cog, half_beam=hb, line_names=["L1", "L2", "L3", "L4"],
        line_fairlead_B=fair, line_bollard_E=boll,
        line_strain=np.tile([0.0, 0.05, 0.10, 0.15, 0.20], (4, 1)),
        line_tension=np.tile(np.array([0.0, 0.12, 0.32, 0.62, 1.0]) * mbl, (4, 1)),
        line_mbl=np.full(4, mbl), line_pretension=np.full(4, 4.0e4), line_diameter=np.full(4, 0.064),
        fender_names=["F01", "F02"], fender_type=["spc"] * 2, fender_pos_E=fpos,
        fender_deflection=np.tile(defl, (2, 1)), fender_reaction=np.tile(reac, (2, 1)),
        fender_hysteresis=np.full(2, 0.1), fender_mu=np.full(2, 0.2))


def solver() -> dict:
    """A 60-s run (20-s ramp) of the tiny moored system on the closed-form database
    under a fixed sum-of-sines excitation: motions, line tensions, fender reactions."""
    from mooredsim.solver.radiation import closed_form_database
    from mooredsim.solver.run import make_forcing, prepare_model, run_system

    db = closed_form_database(coupling=0.3)
    model = prepare_model(db, _DT, "state_space", integrator="verlet")
    ramp, dur = 20.0, 60.0
    n = int(round((ramp + dur) / _DT))
    t = np.arange(2 * n + 1) * 0.5 * _DT
    amp = np.array([2.0e5, 8.0e5, 3.0e5, 2.0e6, 1.0e7, 5.0e6])
    force = np.stack([amp[k] * (np.sin(2 * np.pi * 0.08 * t + k) + 0.5 * np.sin(2 * np.pi * 0.013 * t + 2 * k))
                      for k in range(6)], axis=1)
    force[:, 1] += 1.0e5  # a mean push onto the fenders
    ds = run_system(make_forcing(model, force, ramp_s=ramp, duration_s=dur), _tiny_system(),
                    sensor_B=(10.0, 0.0, 14.0))
    return {"motion": ds.motion.values, "line_tension": ds.line_tension.values,
            "fender_reaction": ds.fender_reaction.values, "acceleration_sensor": ds.acceleration_sensor.values,
            "equilibrium": ds.equilibrium.values, "failed": str(bool(ds.attrs["failed"]))}


def analysis() -> dict:
    """The summaries (PDFs, Welch spectra, PIANC parameters) of a fixed 600-s record and
    the score of a second, perturbed record against it."""
    from mooredsim.analysis.skill import score_arrays, summary_arrays

    _, x = _record9()
    a = summary_arrays(x, _DT, _ANALYSIS)
    b = summary_arrays(1.1 * x + 0.02 * np.roll(x, 7, axis=1), _DT, _ANALYSIS)
    df = float(a["f"][1] - a["f"][0])
    sc = score_arrays(np.stack([b["pdf"], b["pdf"]]), np.stack([b["n_values"], b["n_values"]]),
                      np.stack([b["spectrum"], 0.9 * b["spectrum"]]), a["pdf"], a["n_values"], a["spectrum"], df)
    out = {f"summary_{k}": v for k, v in a.items()}
    out.update({f"score_{k}": np.asarray(v, float) for k, v in sc.items()})
    return out


def campaign() -> dict:
    """The IMU chain (sensor-point acceleration, high-pass, demeaning) on fixed motions."""
    import xarray as xr

    from mooredsim.campaign.sensor import imu_measure
    from mooredsim.conventions import DOFS

    t, q = _motions(1500, 0.2)
    mo = xr.DataArray(q, dims=("time", "dof"), coords={"time": t, "dof": list(DOFS)})
    rec = imu_measure(mo, np.array([10.0, 0.0, 14.0]),
                      {"gravity_leakage": True, "highpass": {"channels": ["heave"], "order": 2,
                                                             "corner_period_s": 25.0},
                       "demean": ["surge", "sway", "heave"]})
    return {"record": rec.values}


def diagnosis() -> dict:
    """Residuals in noise units, the null residuals and the detection and ranking of
    three candidate signatures on a fixed tiny case (3 seeds × 4 hours × 6 features)."""
    import xarray as xr

    from mooredsim.diagnosis import rank, residuals

    s, h, f = 3, 4, 6
    grid = np.arange(s * h * f, dtype=float).reshape(s, h, f)
    model = xr.DataArray(1.0 + 0.1 * np.sin(1.3 * grid) + 0.02 * np.cos(0.7 * grid), dims=("seed", "hour", "feature"),
                         coords={"seed": [1, 2, 3], "hour": [f"E{i}" for i in range(h)],
                                 "feature": [f"f{i}" for i in range(f)]})
    sig = xr.DataArray(np.stack([np.sin(0.9 * np.arange(h * f) + c).reshape(h, f) for c in range(3)]),
                       dims=("candidate", "hour", "feature"),
                       coords={"candidate": ["a", "b", "c"], "hour": model.hour, "feature": model.feature})
    measured = model.mean("seed") + 3.0 * sig.sel(candidate="b", drop=True) * residuals.noise_scale(model)
    z = residuals.residual_z(measured, model)
    null = residuals.null_residuals(model)
    rk = rank.detect_and_rank(z, sig, null, signed=("c",))
    tab = rk.table
    return {"z": z.values, "null": null.values, "noise_scale": residuals.noise_scale(model).values,
            "joint_error": np.array([residuals.joint_error(z)]),
            "ranking": tab.select_dtypes("number").to_numpy(float), "order": ",".join(map(str, tab["candidate"])),
            "verdict": str(rk.verdict), "global": np.array([rk.residual_norm2, rk.global_statistic,
                                                              rk.global_threshold, rk.z_threshold])}


def operability() -> dict:
    """PIANC statistics, joint A_ZP–T_ZZ mass and line loads (one line broken) of a
    fixed 600-s run record."""
    import xarray as xr

    from mooredsim.conventions import DOFS
    from mooredsim.operability import assess

    t, q = _motions()
    tension = 2.0e5 + 1.0e5 * np.abs(np.sin(2 * np.pi * np.outer(t, [0.01, 0.02, 0.03])))
    acc = _record9(t.size)[1][6:].T
    run = xr.Dataset({"motion": (("time", "dof"), q), "acceleration_sensor": (("time", "axis"), acc),
                      "line_tension": (("time", "line"), tension),
                      "line_broken_time": (("line",), np.array([np.nan, 250.0, np.nan]))},
                     coords={"time": t, "dof": list(DOFS), "axis": ["x", "y", "z"], "line": ["L1", "L2", "L3"]},
                     attrs={"dt_s": _DT})
    st = assess.run_statistics(run, np.full(3, 6.0e5), _ANALYSIS)
    return {k: np.asarray(v.values, float) for k, v in st.data_vars.items()}


def calibration() -> dict:
    """The sub-catalog (above the hourly 90th percentile), ranking and optimum of a fixed
    synthetic skill table (63 configurations × 6 hours of 4 events)."""
    import pandas as pd
    import xarray as xr

    from mooredsim.catalog import select

    # 63 configurations: the 90th percentile falls between two scores (0.9 × 62 = 55.8),
    # so the interpolation decides; one failed run (NaN) in an hour of E
    n, hours, events = 63, ["E1", "E2", "A1", "A2", "C1", "D1"], ["E", "E", "A", "A", "C", "D"]
    i, j = np.meshgrid(np.arange(n), np.arange(len(hours)), indexing="ij")
    bha = 0.5 + 0.4 * np.sin(0.37 * i * (j + 1) + j)
    bha[5, 1] = np.nan
    sk = xr.Dataset({"joint_bha": (("config", "hour"), bha), "joint_nrmse": (("config", "hour"), 1.0 - 0.5 * bha),
                     "joint_corr": (("config", "hour"), 0.3 + 0.2 * np.cos(i + j))},
                    coords={"config": np.arange(n), "hour": hours, "event": ("hour", events)})
    members = select.subcatalog(sk, "E", 90.0)
    ranking = select.rank_configurations(sk, ("A", "C", "D", "E"), candidates=members["config_id"].tolist())
    catalog = pd.DataFrame({"config_id": np.arange(n), "stiffness_factor": 0.5 + 0.1 * np.arange(n),
                            "pretension_kN": 20.0 + 5.0 * (np.arange(n) % 4)})
    ranges = select.parameter_ranges(catalog, members["config_id"].tolist(), int(ranking["config_id"].iloc[0]))
    return {"members": members.select_dtypes("number").to_numpy(float),
            "ranking": ranking.select_dtypes("number").to_numpy(float),
            "ranges": ranges.to_csv(index=False)}


def report() -> dict:
    """The digest (JSON and Markdown) of two fixed stage summaries."""
    from mooredsim.io.digest import write_digest

    with tempfile.TemporaryDirectory() as d:
        d = Path(d)
        (d / "hydro.json").write_text(json.dumps({"n_omega": 75, "heave_period_s": 9.87654321,
                                                  "checks": {"passed": True}}))
        (d / "select.json").write_text(json.dumps({"optimum": {"config_id": 17, "joint_bha": 0.91234},
                                                   "ranges": [[1, 2], [3, 4]]}))
        write_digest([d / "hydro.json", d / "select.json"], d / "report.json", d / "digest.md")
        return {"json": (d / "report.json").read_text(), "markdown": (d / "digest.md").read_text()}


COMPUTATIONS = {"hydro": hydro, "forcing": forcing, "solver": solver, "analysis": analysis,
                "campaign": campaign, "diagnosis": diagnosis, "operability": operability,
                "calibration": calibration, "report": report}


def fingerprint(component: str) -> str:
    """The fingerprint (sha256 hex) of ``component``'s reference computation."""
    if component not in COMPUTATIONS:
        raise KeyError(f"no fingerprint computation for component {component!r}; known: {sorted(COMPUTATIONS)}")
    return digest(COMPUTATIONS[component]())
