"""Shared fixtures: the repository root and a helper that runs the workflow."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]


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
