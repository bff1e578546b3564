"""The diagnosis gives the same numbers whatever the number of worker processes or BLAS threads.

``diagnose_run`` runs its model runs on ``threads`` worker processes (1 at ``--cores 1``,
2 at ``--cores 2``) and Snakemake starts it with ``OPENBLAS_NUM_THREADS = threads``.
These tests run the whole diagnosis (baseline, noise floor, signatures with their dose
ladders, detection and ranking, calibration, history, written outputs) on one tiny case
(1 hour × 3 seeds, 10-min records, the stiffness candidate and its signed dose ladder, a
hidden stiffness change in the truth), and the calibration of that candidate, serially with one BLAS thread, and on 2 worker processes with the process's BLAS
opened to 2 threads, and require every output identical bit for bit (the history's
wall-clock timestamps excepted).  Method: docs/diagnosis.md, "Determinism".
"""

from __future__ import annotations

import copy
import json
import warnings
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import xarray as xr
from threadpoolctl import threadpool_info, threadpool_limits

from mooredsim.diagnosis import run as DR
from mooredsim.diagnosis import signatures as SG

HOUR = "E3"
CANDIDATES = ["mooring_stiffness"]
TRUTH_SEED = 5001
TRUTH_STIFFNESS = 0.6  # hidden in the truth: lines 40 % softer than the model's


@pytest.fixture(scope="module")
def tiny(study_cfg, coarse_db):
    from mooredsim.config.hours import hour_record, read_hours

    cfg = copy.deepcopy(study_cfg)
    cfg["simulation"].update(ramp_s=60.0, effects={"first_order_waves": {}})
    hours = [hour_record(r) for _, r in read_hours(cfg["hours_table"]).iterrows() if r["hour_id"] == HOUR]
    row = DR.catalog_row_for(cfg)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        setup = DR.build_setup(cfg, coarse_db, hours, row, seeds=DR.seeds_for(cfg, 3),
                               sensor_cfg={"gravity_leakage": False}, duration_s=600.0, segment_s=150.0)
        truth = SG.LIBRARY["mooring_stiffness"]
        eff, sen = truth.apply(setup.effects, setup.sensor_cfg, TRUTH_STIFFNESS)
        ms = copy.copy(setup)
        ms.seeds = [TRUTH_SEED]
        measured = SG.simulate_features(ms, eff, sen).isel(seed=0, drop=True)
    return setup, measured


def _run(tiny, workers: int, outdir: Path):
    setup, measured = tiny
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        d = DR.diagnose(setup, measured, alpha=0.01, do_calibrate=True, max_evals=3, max_evals_shape=0,
                        candidate_names=CANDIDATES, hour_events=[h["event"] for h in setup.hours],
                        workers=workers)
    DR.write_diagnosis(d, outdir, figures=False)
    return d


def _no_timestamps(obj) -> str:
    """``obj`` as JSON text without its ``timestamp`` keys (NaN written as ``NaN``, so
    that a NaN equals itself and a dict comparison cannot pass or fail on it)."""
    def strip(o):
        if isinstance(o, dict):
            return {str(k): strip(v) for k, v in o.items() if k != "timestamp"}
        if isinstance(o, (list, tuple)):
            return [strip(v) for v in o]
        return o

    return json.dumps(strip(obj), sort_keys=True, default=str, indent=1)


def test_diagnosis_is_bit_identical_with_one_or_two_workers_and_blas_threads(tiny, tmp_path):
    """Catches: results gathered in completion order instead of submission order (the
    seeds' features, and so σ, the signatures, the calibration's evaluations, would be
    permuted), a worker whose model run depends on the process that runs it (state left
    by an earlier task, an unseeded stream, a numba kernel compiled differently), a
    reduction whose order follows the partitioning, and a BLAS/LAPACK call (the bands'
    eigenproblem, the solver's state-space realisation, the ranking's projections) whose
    last bits follow the process's thread count.  Compared: the in-memory features,
    residuals and signatures exactly, and every written output (JSON and CSV text byte
    for byte without the timestamps, netCDF with xarray ``identical``).  A gatherer in
    completion order was measured to fail it (the signatures differ)."""
    with threadpool_limits(limits=1, user_api="blas"):
        d1 = _run(tiny, 1, tmp_path / "w1")
    with threadpool_limits(limits=2, user_api="blas"):
        d2 = _run(tiny, 2, tmp_path / "w2")
    assert d1.signatures.sizes["candidate"] >= 3  # dose, stronger dose, opposite side
    for a, b in ((d1.baseline, d2.baseline), (d1.sigma, d2.sigma), (d1.z, d2.z), (d1.signatures, d2.signatures)):
        assert a.dims == b.dims
        assert np.array_equal(a.values, b.values, equal_nan=True)
    assert _no_timestamps(d1.summary) == _no_timestamps(d2.summary)
    s1 = json.loads((tmp_path / "w1" / "diagnosis.json").read_text())
    s2 = json.loads((tmp_path / "w2" / "diagnosis.json").read_text())
    assert _no_timestamps(s1) == _no_timestamps(s2)
    for name in ("residual_table.csv", "ranking.csv", "diagnosis.txt"):
        assert (tmp_path / "w1" / name).read_bytes() == (tmp_path / "w2" / name).read_bytes(), name
    h1, h2 = (pd.read_csv(tmp_path / w / "history.csv").drop(columns="timestamp") for w in ("w1", "w2"))
    pd.testing.assert_frame_equal(h1, h2, check_exact=True)
    for name in ("residual_map.nc", "signatures.nc"):
        with xr.open_dataset(tmp_path / "w1" / name) as a, xr.open_dataset(tmp_path / "w2" / name) as b:
            assert a.identical(b), name


def _blas_threads_in_worker():
    return [i["num_threads"] for i in threadpool_info() if i["user_api"] == "blas"]


def test_worker_processes_run_with_one_blas_thread(tiny):
    """Catches a worker of the diagnosis pool whose BLAS runs on the thread count the
    process was started with (a rule's ``threads``) rather than on one thread: the
    parent opens its BLAS to 2 threads and each worker must still report 1 for every
    BLAS library it has loaded."""
    setup, _ = tiny
    with threadpool_limits(limits=2, user_api="blas"):
        with SG.worker_pool(setup, 2) as ex:
            counts = [ex.submit(_blas_threads_in_worker).result() for _ in range(4)]
    assert all(c and set(c) == {1} for c in counts), counts


def test_diagnose_runs_with_one_blas_thread(tiny, monkeypatch):
    """Catches ``diagnose`` (the library entry point, not only the workflow's
    ``diagnose_campaign``) computing its ranking and calibration with the caller's BLAS
    thread count: inside it every loaded BLAS library is on one thread."""
    setup, measured = tiny
    seen = []

    def spy(*a, **k):
        seen.append(_blas_threads_in_worker())
        raise RuntimeError("stop")

    monkeypatch.setattr(DR, "_diagnose", spy)
    with threadpool_limits(limits=2, user_api="blas"):
        with pytest.raises(RuntimeError, match="stop"):
            DR.diagnose(setup, measured)
        assert set(_blas_threads_in_worker()) == {2}  # restored on exit
    assert seen and set(seen[0]) == {1}, seen


def test_calibration_is_bit_identical_with_one_or_two_workers_and_blas_threads(tiny):
    """Catches the same faults in the calibration (Brent search over the strength, each
    evaluation a set of model runs): the evaluations visited, their errors, the optimum
    and the calibrated residuals identical serially (1 BLAS thread) and on 2 workers
    (BLAS opened to 2 threads).  With 3 seeds the tiny case detects nothing, so the
    calibration is run directly, as the diagnosis runs it on a detection."""
    from mooredsim.diagnosis.calibrate import calibrate
    from mooredsim.diagnosis.residuals import noise_scale

    setup, measured = tiny
    cand = SG.LIBRARY["mooring_stiffness"]
    out = []
    for workers, blas in ((1, 1), (2, 2)):
        with threadpool_limits(limits=blas, user_api="blas"), warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            with SG.worker_pool(setup, workers):
                sigma = noise_scale(SG.simulate_features(setup))
                out.append(calibrate(setup, measured, sigma, cand, max_evals=2, max_evals_shape=0))
    c1, c2 = out
    assert len(c1["evaluations"]) >= 2
    r1, r2 = c1.pop("residual_z"), c2.pop("residual_z")
    assert np.array_equal(r1.values, r2.values, equal_nan=True)
    assert c1 == c2
