"""The suite's guard (tests/conftest.py): a test module that leaves files in the
repository fails; tests write to temporary folders only."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]

_PROBE = '''
from pathlib import Path

def test_writes_into_the_repository():
    root = Path(__file__).resolve().parent
    (root / "results" / "summary").mkdir(parents=True, exist_ok=True)
    (root / "results" / "summary" / "diagnose.json").write_text("{}")

def test_changes_an_untracked_file():
    p = Path(__file__).resolve().parent / "results" / "old.json"
    p.write_text(p.read_text() + "more")
'''

_CLEAN = '''
def test_writes_to_tmp_path_only(tmp_path):
    (tmp_path / "x.json").write_text("{}")
'''


def _run_probe(tmp_path: Path, module: str) -> subprocess.CompletedProcess:
    """The repository's conftest.py, its root moved to ``tmp_path``, over one module."""
    conftest = (REPO / "tests" / "conftest.py").read_text()
    line = "REPO = Path(__file__).resolve().parents[1]\n"
    assert line in conftest
    (tmp_path / "conftest.py").write_text(conftest.replace(line, "REPO = Path(__file__).resolve().parent\n", 1))
    (tmp_path / "results").mkdir()
    (tmp_path / "results" / "old.json").write_text("{}")
    (tmp_path / "test_probe.py").write_text(module)
    return subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "-p", "no:randomly",
                           str(tmp_path / "test_probe.py")], cwd=tmp_path, capture_output=True, text=True,
                          timeout=120)


def test_a_module_that_writes_into_the_repository_fails(tmp_path):
    proc = _run_probe(tmp_path, _PROBE)
    assert proc.returncode != 0, proc.stdout
    assert "test_probe wrote into the repository" in proc.stdout, proc.stdout
    assert "added results/summary/diagnose.json" in proc.stdout and "changed results/old.json" in proc.stdout


def test_a_module_that_writes_to_tmp_path_passes(tmp_path):
    proc = _run_probe(tmp_path, _CLEAN)
    assert proc.returncode == 0, proc.stdout + proc.stderr


def test_snapshot_sees_files_and_zarr_stores_but_not_caches(tmp_path):
    sys.path.insert(0, str(REPO / "tests"))
    try:
        from conftest import _repo_snapshot, repository_changes
    finally:
        sys.path.pop(0)
    (tmp_path / "a.txt").write_text("a")
    (tmp_path / "s.zarr").mkdir()
    before = _repo_snapshot(tmp_path)
    assert set(before) == {"a.txt", "s.zarr/"}
    (tmp_path / "__pycache__").mkdir()
    (tmp_path / "__pycache__" / "m.pyc").write_bytes(b"")
    (tmp_path / "s.zarr" / "x").mkdir()
    (tmp_path / "b.txt").write_text("b")
    changes = repository_changes(before, _repo_snapshot(tmp_path))
    assert changes == ["added b.txt", "changed s.zarr/"], changes
    assert repository_changes(before, _repo_snapshot(tmp_path), skip=["b.txt", "s.zarr/"]) == []

    # an edit of a file git tracks (the developer's, during the run) is not the tests'
    assert repository_changes(before, _repo_snapshot(tmp_path), tracked=frozenset({"b.txt"})) == [
        "added b.txt", "changed s.zarr/"]
    (tmp_path / "a.txt").write_text("edited")
    assert "changed a.txt" not in repository_changes(before, _repo_snapshot(tmp_path), tracked=frozenset({"a.txt"}))
    assert "changed a.txt" in repository_changes(before, _repo_snapshot(tmp_path))
