"""Shared fixtures: the repository root and a helper that runs the workflow."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]

# -- tests write only to temporary folders ------------------------------------------------
#: never part of the check: caches of Python and pytest, the git link of a worktree
_UNCHECKED = {".git", "__pycache__", ".pytest_cache", ".ruff_cache", ".mypy_cache", ".ci-venv", ".venv"}


def _repo_snapshot(root: Path = REPO) -> dict[str, tuple[int, int]]:
    """{relative path: (mtime_ns, size)} of every file of the repository (a zarr store
    counts as one entry, its directory), caches left out."""
    out = {}
    for top, dirs, files in os.walk(root):
        rel = os.path.relpath(top, root)
        keep = []
        for d in dirs:
            if d in _UNCHECKED or d.endswith(".egg-info"):
                continue
            if d.endswith(".zarr"):
                st = os.stat(os.path.join(top, d))
                out[os.path.normpath(os.path.join(rel, d)) + "/"] = (st.st_mtime_ns, 0)
                continue
            keep.append(d)
        dirs[:] = keep
        for f in files:
            if f in _UNCHECKED or f.endswith(".pyc"):
                continue
            try:
                st = os.stat(os.path.join(top, f))
            except FileNotFoundError:  # removed while walking
                continue
            out[os.path.normpath(os.path.join(rel, f))] = (st.st_mtime_ns, st.st_size)
    return out


def _workflow_running_here(root: Path = REPO) -> bool:
    """Whether a Snakemake run holds a lock on the repository as its working directory."""
    return any((root / ".snakemake" / "locks").glob("*.lock"))


def _tracked_files(root: Path = REPO) -> frozenset[str]:
    """The files git tracks (edited by the developer, perhaps while the tests run)."""
    try:
        out = subprocess.run(["git", "-C", str(root), "ls-files", "-z"], capture_output=True, timeout=30)
    except (OSError, subprocess.SubprocessError):
        return frozenset()
    return frozenset(os.path.normpath(p) for p in out.stdout.decode().split("\0") if p) if out.returncode == 0 \
        else frozenset()


def repository_changes(before: dict, after: dict, *, skip=(), tracked=frozenset()) -> list[str]:
    """Human-readable list of files added, changed or removed between two snapshots,
    leaving out paths under the ``skip`` prefixes and edits of ``tracked`` files (the
    source a developer may be editing meanwhile; a new file always counts)."""
    def kept(p):
        return not any(p == s or p.startswith(s.rstrip("/") + "/") for s in skip)

    added = [f"added {p}" for p in sorted(set(after) - set(before)) if kept(p)]
    removed = [f"removed {p}" for p in sorted(set(before) - set(after)) if kept(p) and p not in tracked]
    changed = [f"changed {p}" for p in sorted(set(after) & set(before))
               if after[p] != before[p] and kept(p) and p not in tracked]
    return added + changed + removed


@pytest.fixture(scope="module", autouse=True)
def _module_leaves_the_repository_alone(request):
    """Fails a test module that leaves new files in the repository, or changes or
    removes files git does not track (results, caches of the workflow): tests write to
    temporary folders (``tmp_path``) only.  While a workflow runs in the
    repository itself (a Snakemake lock under .snakemake/locks), its results folders and
    .snakemake/ change under the tests' feet and are left out of the check."""
    before = _repo_snapshot()
    yield
    after = _repo_snapshot()
    skip = [".snakemake", "results", "results_quick"] if _workflow_running_here() else []
    changes = repository_changes(before, after, skip=skip, tracked=_tracked_files())
    if changes:
        pytest.fail(f"{request.module.__name__} wrote into the repository {REPO} (tests write to tmp_path only):\n  "
                    + "\n  ".join(changes[:20]) + (f"\n  … {len(changes) - 20} more" if len(changes) > 20 else ""),
                    pytrace=False)


_DAG_WORKDIR: list[Path] = []


def dag_workdir() -> Path:
    """A working directory outside the repository for loading the workflow in-process
    (Snakemake's API writes .snakemake/ there and changes into it); one per test process,
    removed at exit."""
    if not _DAG_WORKDIR:
        import atexit
        import shutil
        import tempfile

        d = Path(tempfile.mkdtemp(prefix="mooredsim-dag-"))
        atexit.register(shutil.rmtree, d, ignore_errors=True)
        _DAG_WORKDIR.append(d)
    return _DAG_WORKDIR[0]


@pytest.fixture(scope="session")
def repo_root() -> Path:
    return REPO


def run_snakemake(args, workdir, *, timeout=600, check=True, configfiles=()):
    """Run ``python -m snakemake -s <repo>/Snakefile -d <workdir> <args>``.

    Targets must come before options (``--configfile`` takes several values), so
    ``args`` is placed first and the config files last.
    """
    cmd = [sys.executable, "-m", "snakemake", *args, "-s", str(REPO / "Snakefile"),
           "-d", str(workdir), "--workflow-profile", "none"]
    if configfiles:
        cmd += ["--configfile", *[str(c) for c in configfiles]]
    env = dict(os.environ)
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, env=env)
    if check and proc.returncode != 0:
        raise AssertionError(
            f"snakemake failed ({proc.returncode}): {' '.join(cmd)}\n"
            f"--- stdout\n{proc.stdout[-4000:]}\n--- stderr\n{proc.stderr[-6000:]}"
        )
    return proc


@pytest.fixture(scope="session")
def study_cfg():
    """The validated default study case (config/config.yaml)."""
    from mooredsim.config import load_config

    return load_config(REPO / "config" / "config.yaml")


@pytest.fixture(scope="session")
def coarse_db(study_cfg):
    """The study ship's coarse Capytaine database (mooredsim.hydro.coarse_config), built
    once and cached on disk by the hash of everything it depends on (tens of seconds)."""
    import hashlib
    import json

    from mooredsim import versions
    from mooredsim.hydro import build_database, coarse_config, load_database, save_database
    from mooredsim.io.atomic import atomic_path

    cfg = coarse_config(study_cfg)
    deps = {k: cfg[k] for k in ("ship", "hydro", "constants")}
    deps["depth"] = cfg["berth"]["depth_lwl_m"]
    deps["dt_s"] = cfg.get("simulation", {}).get("dt_s")  # the step of K(t) (add_memory)
    deps["version"] = versions.HYDRO
    key = hashlib.sha256(json.dumps(deps, sort_keys=True, default=str).encode()).hexdigest()[:16]
    cache = Path(os.environ.get("NUMBA_CACHE_DIR", Path.home() / ".cache")).parent / "test-databases"
    path = cache / f"coarse-{key}.nc"
    if not path.exists():
        db = build_database(cfg)
        with atomic_path(path) as tmp:
            save_database(db, tmp)
    return load_database(path)


def write_valid_campaign(folder, hour_ids=("E1",)) -> Path:
    """A small valid measured campaign: one-hour records at 2 Hz (sines plus noise) for
    ``hour_ids``, passing every check of ``mooredsim check-campaign``.  For tests whose
    configuration names a measured campaign (checked with the configuration) before the
    real one is made."""
    import numpy as np
    import pandas as pd

    from mooredsim.campaign import make_record, write_campaign
    from mooredsim.conventions import HOUR_COLUMNS

    t = np.arange(0.0, 3600.0, 0.5)
    rng = np.random.default_rng(3)
    sig = [(0.2, 60.0), (0.3, 80.0), (0.1, 8.0), (0.01, 9.0), (0.003, 7.0), (0.005, 70.0),
           (0.05, 8.0), (0.06, 9.0), (0.04, 7.0)]
    recs, rows = {}, []
    for i, h in enumerate(hour_ids):
        recs[h] = make_record(np.vstack([a * np.sin(2 * np.pi * t / p + k) + 1e-3 * a * rng.standard_normal(t.size)
                                         for k, (a, p) in enumerate(sig)]), t)
        row = {c: np.nan for c in HOUR_COLUMNS}
        row.update(hour_id=h, event=h[0], hour_index=i, start_time=f"2020-02-04T{10 + i:02d}:00:00", plan="a",
                   hm0_1_m=0.3, tp_1_s=5.0, dm_1_deg=180.0, spread_1_deg=20.0, gamma_1=3.3, shape_1="jonswap",
                   wind_speed_ms=4.0, wind_dir_deg=90.0, sea_level_m=1.5)
        rows.append(row)
    write_campaign(folder, {"ship": {"name": "Volcán del Teide"}, "berth": {"name": "Berth 3"},
                            "sensor": {"position_ship_m": {"x": 10.0, "y": 0.0, "z": 18.0}},
                            "time_zone": "UTC", "provenance": "test placeholder"}, pd.DataFrame(rows), recs)
    return Path(folder)
