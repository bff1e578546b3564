"""docs/tutorial.md, executed.

The tutorial's ``bash`` and ``python`` blocks are extracted in order and run in a fresh
folder (``tmp_path``) with ``MOOREDSIM`` set to this checkout, as a user would type them.
The fast test runs the blocks before the marker ``<!-- tutorial: the fast test stops
here -->`` (hull mesh, berth tables, overlay, ``check-config``, a dry run); the slow one
runs them all on the quick overlay (synthetic campaign as the user's folder, calibration,
diagnosis) and checks what the tutorial tells the reader to look at.
"""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest

REPO = Path(__file__).resolve().parents[1]
TUTORIAL = REPO / "docs" / "tutorial.md"
FAST_MARKER = "<!-- tutorial: the fast test stops here -->"
FENCE = re.compile(r"^```(\w*)\n(.*?)^```", re.S | re.M)


def tutorial_blocks(text: str) -> list[tuple[str, str, bool]]:
    """(language, code, before the fast marker) of every fenced block, in order."""
    cut = text.index(FAST_MARKER)
    return [(m.group(1), m.group(2), m.start() < cut) for m in FENCE.finditer(text)]


def run_blocks(blocks, workdir: Path, timeout: float) -> list[str]:
    env = dict(os.environ)
    env["MOOREDSIM"] = str(REPO)
    env["PATH"] = os.path.dirname(sys.executable) + os.pathsep + env.get("PATH", "")
    env["PYTHONPATH"] = str(REPO / "src") + os.pathsep + env.get("PYTHONPATH", "")
    outputs = []
    for lang, code, _ in blocks:
        if lang == "bash":
            cmd = ["bash", "-euo", "pipefail", "-c", code]
        elif lang == "python":
            cmd = [sys.executable, "-c", code]
        else:
            continue
        proc = subprocess.run(cmd, cwd=workdir, env=env, capture_output=True, text=True, timeout=timeout)
        if proc.returncode != 0:
            raise AssertionError(f"tutorial block failed ({proc.returncode}):\n{code}\n"
                                 f"--- stdout\n{proc.stdout[-3000:]}\n--- stderr\n{proc.stderr[-5000:]}")
        outputs.append(proc.stdout)
    return outputs


def test_tutorial_names_only_existing_commands_and_has_runnable_blocks():
    from mooredsim.cli import COMMANDS

    text = TUTORIAL.read_text()
    blocks = tutorial_blocks(text)
    used = set(re.findall(r"^\s*mooredsim ([a-z-]+)", "\n".join(code for _, code, _ in blocks), re.M))
    assert used and used <= set(COMMANDS), used - set(COMMANDS)
    langs = [lang for lang, _, _ in blocks]
    assert "bash" in langs and "python" in langs
    # the fast part stops before the campaign, the calibration and the diagnosis
    assert any(not fast for _, _, fast in blocks)
    assert all("snakemake diagnose" not in code for _, code, fast in blocks if fast)


def test_tutorial_first_steps(tmp_path):
    """Hull mesh, berth tables, overlay, check-config and the dry run, as written."""
    blocks = [b for b in tutorial_blocks(TUTORIAL.read_text()) if b[2]]
    out = run_blocks(blocks, tmp_path, timeout=300)
    # the exported mesh is a closed hull of both sides, read back by Capytaine
    import capytaine as cpt

    mesh = cpt.load_mesh(str(tmp_path / "hull.gdf"))
    assert mesh.nb_faces > 200
    assert mesh.vertices[:, 1].min() < -13.0 and mesh.vertices[:, 1].max() > 13.0  # beam 26.4 m
    assert mesh.vertices[:, 2].min() == pytest.approx(-6.4, abs=1e-6)  # draught
    fenders = pd.read_csv(tmp_path / "berth" / "fenders.csv")
    assert fenders.set_index("fender").loc["F03", "rated_reaction_kN"] == 1100.0
    # the overlay's paths are this folder's, and the dry run plans the whole DAG on them
    from mooredsim.config import load_config

    cfg = load_config(REPO / "config" / "config.yaml", REPO / "config" / "quick.yaml",
                      tmp_path / "my_site.yaml", base_dir=REPO)
    assert cfg["ship"]["hull"]["mesh_file"] == str(tmp_path / "hull.gdf")
    assert cfg["berth"]["fenders_table"] == str(tmp_path / "berth" / "fenders.csv")
    assert cfg["results_dir"] == "results"
    planned = dict(line.split() for line in out[-1].splitlines())
    assert {"hydro_sweep", "catalog_job", "diagnose_run", "total"} <= set(planned), out[-1]
    assert not (tmp_path / "results").exists()  # a dry run writes nothing


@pytest.mark.slow
def test_tutorial_end_to_end(tmp_path):
    """Every block: synthetic rehearsal campaign as the user's folder, calibration, diagnosis."""
    run_blocks(tutorial_blocks(TUTORIAL.read_text()), tmp_path, timeout=1800)
    res = tmp_path / "results"
    # the model ran on the user's mesh and berth
    import xarray as xr

    with xr.open_dataset(res / "hydro" / "hydrodb.nc") as db:
        assert db.attrs["mesh_source"] == str(tmp_path / "hull.gdf")
    # the campaign stage is gone once the source is a folder: skill read my_campaign
    assert (tmp_path / "my_campaign" / "manifest.yaml").exists()
    optimum = json.loads((res / "select" / "optimum.json").read_text())
    assert optimum["optimum_config_id"] in (0, 310, 647)  # quick.yaml's catalog subset
    assert 0.0 < optimum["optimum_mean_joint_bha"] <= 1.0
    d = json.loads((res / "diagnosis" / "diagnosis.json").read_text())
    assert isinstance(d["verdict"], str) and d["verdict"]
    for fig in ("residual_map.png", "ranking.png", "history.png"):
        assert (res / "diagnosis" / fig).stat().st_size > 1000
    assert (res / "validate" / "fig7_optimum_scatter.png").exists()
