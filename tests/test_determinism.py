"""The same numbers whatever ``--cores``, job partitioning or thread count, on one machine.

Fast (default suite):
- the infinite-frequency added mass is identical between two solves in one process and a
  third in a new process started with 2 BLAS and 2 OpenMP threads (the environment
  Snakemake gives ``hydro_sweep`` at ``--cores 2``); Capytaine's own Prony decomposition
  at ω = ∞ is drawn at random and moved heave A∞ by up to 7 % between identical runs;
- the panel solve is bit-identical with 1 and 2 BLAS threads (a threaded LU differed by
  up to 9e-14 relative in A(ω) and 2e-9 in the diffraction force);
- the deterministic decomposition is converged (100× below the error of Capytaine's
  random 3-term fit, which left heave A∞ 5–11 % below the converged value);
- no numba kernel of the package is compiled with ``parallel=True``.
Slow (``-m slow``): the quick case's hydro database and catalog stores, shrunk to one hour
and two configurations, are bit-identical at ``--cores 1`` (one catalog job) and
``--cores 2`` (one catalog job per configuration).
"""

from __future__ import annotations

import importlib
import json
import os
import pkgutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
import yaml

from conftest import run_snakemake

REPO = Path(__file__).resolve().parents[1]

_AINF_SCRIPT = """
import json, sys
import numpy as np
from mooredsim.config import load_config
from mooredsim.hydro import coarse_config
from mooredsim.hydro.hull import build_ship_body
from mooredsim.hydro.sweep import solve_infinite_frequency
cfg = coarse_config(load_config(sys.argv[1]))
sb = build_ship_body(cfg["ship"], cfg["hydro"], cfg["constants"])
a = solve_infinite_frequency(sb.body_no_lid, water_depth=float(sys.argv[2]), rho=float(sys.argv[3]), g=float(sys.argv[4]))
print(json.dumps([v.hex() for v in np.asarray(a.values, float).ravel()]))
"""


@pytest.fixture(scope="module")
def coarse(study_cfg):
    from mooredsim.hydro import coarse_config
    from mooredsim.hydro.hull import build_ship_body

    cfg = coarse_config(study_cfg)
    depth = float(cfg["berth"]["depth_lwl_m"]) + float(cfg["hydro"]["sea_level_m"])
    const = cfg["constants"]
    return build_ship_body(cfg["ship"], cfg["hydro"], const), depth, float(const["rho_kg_m3"]), float(const["g_m_s2"])


def test_infinite_frequency_added_mass_is_identical_between_runs_and_thread_counts(coarse):
    from mooredsim.hydro.sweep import solve_infinite_frequency

    sb, depth, rho, g = coarse
    a1 = solve_infinite_frequency(sb.body_no_lid, water_depth=depth, rho=rho, g=g).values
    a2 = solve_infinite_frequency(sb.body_no_lid, water_depth=depth, rho=rho, g=g).values
    assert np.array_equal(a1, a2)
    env = dict(os.environ, OMP_NUM_THREADS="2", OPENBLAS_NUM_THREADS="2",
               PYTHONPATH=os.pathsep.join([str(REPO / "src"), os.environ.get("PYTHONPATH", "")]))
    proc = subprocess.run([sys.executable, "-c", _AINF_SCRIPT, str(REPO / "config" / "config.yaml"),
                           repr(depth), repr(rho), repr(g)], capture_output=True, text=True, env=env, timeout=300)
    assert proc.returncode == 0, proc.stderr[-3000:]
    a3 = np.array([float.fromhex(v) for v in json.loads(proc.stdout.strip().splitlines()[-1])]).reshape(a1.shape)
    assert np.array_equal(a1, a3)


def test_panel_solve_is_bit_identical_with_one_or_two_blas_threads(coarse):
    from threadpoolctl import threadpool_limits

    from mooredsim.hydro.sweep import solve_sweep

    sb, depth, rho, g = coarse
    out = {}
    for n in (1, 2):
        with threadpool_limits(limits=n, user_api="blas"):  # what a rule's `threads` gives the job
            out[n] = solve_sweep(sb.body, [0.6, 1.1], [0.0, np.pi / 2], water_depth=depth, rho=rho, g=g, kochin=True)
    for name in ("added_mass", "radiation_damping", "diffraction_force", "kochin_diffraction", "kochin_radiation"):
        assert np.array_equal(out[1][name].values, out[2][name].values), name


def test_infinite_frequency_prony_decomposition_is_deterministic_and_converged():
    from capytaine.tools.prony_decomposition import find_best_exponential_decomposition

    from mooredsim.hydro.green import X_RANGE, infinite_frequency_function, infinite_frequency_prony

    lam, a, mse = infinite_frequency_prony()
    lam2, a2, mse2 = infinite_frequency_prony.__wrapped__()  # recomputed, not the cached arrays
    assert np.array_equal(lam, lam2) and np.array_equal(a, a2) and mse == mse2
    x = np.linspace(*X_RANGE, 2001)
    err = np.mean(((np.exp(np.outer(x, lam)) * a).sum(axis=1) - infinite_frequency_function(x)) ** 2)
    assert err < 1e-8
    # Capytaine's own search keeps the first fit under 1e-4 on its sample: 100 times worse
    a_c, lam_c = find_best_exponential_decomposition(infinite_frequency_function, *X_RANGE, range(4, 31, 2), tol=1e-4)
    err_c = np.mean(((np.exp(np.outer(x, lam_c)) * a_c).sum(axis=1) - infinite_frequency_function(x)) ** 2)
    assert err_c > 100 * err


def test_no_numba_kernel_is_parallel():
    """A ``parallel=True`` kernel sums in a thread-count-dependent order: none is allowed."""
    import numba

    import mooredsim

    found = 0
    for mod in pkgutil.walk_packages(mooredsim.__path__, "mooredsim."):
        if mod.name.endswith((".cli", "plots", ".plots")) or ".plots." in mod.name:
            continue
        m = importlib.import_module(mod.name)
        for obj in vars(m).values():
            if isinstance(obj, numba.core.registry.CPUDispatcher):
                found += 1
                assert not obj.targetoptions.get("parallel"), f"{mod.name}.{obj.py_func.__name__} is parallel"
    assert found > 10  # the solver, mooring and analysis kernels were seen


# --- end to end: --cores 1 against --cores 2 ---------------------------------------------

_TIMING = ("time", "cpu", "rss", "wall")


def _comparable_attrs(attrs: dict) -> dict:
    return {k: v for k, v in attrs.items() if not any(t in k.lower() for t in _TIMING)}


def assert_datasets_identical(a: xr.Dataset, b: xr.Dataset, what: str, *, attrs: bool = True) -> None:
    """Every variable (data and coordinates) bit-identical; with ``attrs`` the attributes too,
    except timings (names containing time, cpu, rss, wall)."""
    assert set(a.variables) == set(b.variables), what
    for name in a.variables:
        x, y = a[name].values, b[name].values
        assert x.dtype == y.dtype and x.shape == y.shape, (what, name)
        if x.dtype.kind in "fc":
            assert np.array_equal(x, y, equal_nan=True), (what, name, float(np.nanmax(np.abs(x - y))))
        else:
            assert np.array_equal(x, y), (what, name)
    if attrs:
        ka, kb = _comparable_attrs(a.attrs), _comparable_attrs(b.attrs)
        assert ka.keys() == kb.keys(), what
        for k in ka:
            x, y = np.asarray(ka[k]), np.asarray(kb[k])
            assert np.array_equal(x, y, equal_nan=x.dtype.kind in "fc"), (what, k)


@pytest.mark.slow
def test_hydro_database_and_catalog_stores_identical_at_one_and_two_cores(tmp_path):
    overlay = {
        "simulation": {"duration_s": 400.0},
        "analysis": {"segment_s": 120.0},
        "hours_subset": ["E1"],
        "catalog": {"subset": [0, 310]},
    }
    (tmp_path / "tiny.yaml").write_text(yaml.safe_dump(overlay))
    chunk1 = tmp_path / "chunk1.yaml"
    chunk1.write_text(yaml.safe_dump({"catalog": {"chunk_size": 1}}))
    runs = {}
    for cores, extra in ((1, []), (2, [chunk1])):
        work = tmp_path / f"cores{cores}"
        work.mkdir()
        run_snakemake(["catalog", "--cores", str(cores)], work, timeout=1200,
                      configfiles=[REPO / "config" / "quick.yaml", tmp_path / "tiny.yaml", *extra])
        runs[cores] = work / "results_quick"
    for name in ("sweep.nc", "hydrodb.nc"):
        with xr.open_dataset(runs[1] / "hydro" / name) as a, xr.open_dataset(runs[2] / "hydro" / name) as b:
            assert_datasets_identical(a.load(), b.load(), name)
    stores = {c: sorted((runs[c] / "catalog" / "all").glob("*.zarr")) for c in runs}
    assert len(stores[1]) == 1 and len(stores[2]) == 2  # one job against one per configuration
    one = xr.open_zarr(stores[1][0]).load()
    two = xr.concat([xr.open_zarr(p).load() for p in stores[2]], dim="config")
    # the stores' attributes are the job's own (run counts, timings): the numbers are the variables
    assert_datasets_identical(one, two.sel(config=one["config"].values), "catalog stores", attrs=False)
