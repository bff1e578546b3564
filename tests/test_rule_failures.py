"""How a rule fails: the rule's log says why (traceback, a full disk named as such), and
what a killed job left is cleaned up by its next run.

The scripts' one logging set-up is :func:`mooredsim.io.logs.rule_logging`; every
output goes through :func:`mooredsim.io.atomic.atomic_path`.  The disk-full cases run
on a real, tiny tmpfs mounted in a private mount namespace (``unshare``) when the
machine allows it, and on a simulated ``ENOSPC`` always.
"""

from __future__ import annotations

import ast
import errno
import os
import shutil
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path
from types import SimpleNamespace

import pytest

from mooredsim.io import atomic
from mooredsim.io.atomic import DiskFullError, atomic_path, remove_orphaned_temporaries, write_json
from mooredsim.io.logs import rule_logging

REPO = Path(__file__).resolve().parents[1]
SRC = REPO / "src"


def _env():
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(SRC), env.get("PYTHONPATH", "")]).rstrip(os.pathsep)
    return env


# -- every script: one logging set-up --------------------------------------------------

def test_every_script_starts_with_the_one_rule_logging_set_up():
    """Each scripts/*.py calls ``rule_logging(snakemake)`` before it imports or calls any
    other mooredsim code, and hands no log path to the library (a second set-up would
    start a new log file or miss the traceback)."""
    scripts = sorted((REPO / "scripts").glob("*.py"))
    assert len(scripts) >= 20
    for path in scripts:
        text = path.read_text()
        tree = ast.parse(text)
        calls = [n for n in ast.walk(tree) if isinstance(n, ast.Call)]
        names = [getattr(c.func, "id", getattr(c.func, "attr", "")) for c in calls]
        assert names.count("rule_logging") == 1, path.name
        assert "setup_logging" not in text and "log_path=" not in text and "log_file=" not in text, path.name
        body = [n for n in tree.body if not (isinstance(n, ast.Expr) and isinstance(n.value, ast.Constant))]
        first = next(i for i, n in enumerate(body) if isinstance(n, ast.Expr) and isinstance(n.value, ast.Call)
                     and getattr(n.value.func, "id", "") == "rule_logging")
        before = [n for n in body[:first] if isinstance(n, (ast.Import, ast.ImportFrom))]
        mods = {n.module if isinstance(n, ast.ImportFrom) else n.names[0].name for n in before}
        assert mods <= {"sys", "mooredsim.io.logs"}, (path.name, mods)


# -- disk full ---------------------------------------------------------------------------

def test_a_full_disk_is_named_with_its_path_and_the_temporary_removed(tmp_path, monkeypatch):
    """A writer that hits ENOSPC (here simulated) raises DiskFullError: 'disk full', the
    target's path in the message, errno ENOSPC, and no temporary left behind; an
    ordinary error stays what it was."""
    target = tmp_path / "out" / "store.nc"
    with pytest.raises(DiskFullError) as info:
        with atomic_path(target) as tmp:
            tmp.write_bytes(b"partial")
            raise OSError(errno.ENOSPC, "No space left on device", str(tmp))
    msg = str(info.value)
    assert msg.startswith("disk full:") and str(target) in msg and "MiB free" in msg, msg
    assert info.value.errno == errno.ENOSPC
    assert list(target.parent.iterdir()) == []
    # a writer library that hides the errno behind its own exception, chained
    with pytest.raises(DiskFullError):
        with atomic_path(target) as tmp:
            try:
                raise OSError(errno.EDQUOT, "Disk quota exceeded")
            except OSError as err:
                raise RuntimeError("NetCDF: HDF error") from err
    # a failure of the move into place
    def full_replace(src, dst):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(atomic.os, "replace", full_replace)
    with pytest.raises(DiskFullError, match="disk full"):
        write_json({"a": 1}, target)
    monkeypatch.undo()
    with pytest.raises(ValueError, match="not a disk problem"):
        with atomic_path(target) as tmp:
            tmp.write_text("x")
            raise ValueError("not a disk problem")
    assert list(target.parent.iterdir()) == []


def _can_mount_tmpfs(tmp_path) -> bool:
    if shutil.which("unshare") is None:
        return False
    d = tmp_path / "probe"
    d.mkdir()
    proc = subprocess.run(["unshare", "-rm", "sh", "-c", f"mount -t tmpfs -o size=64k none {d}"],
                          capture_output=True, timeout=30)
    return proc.returncode == 0


_FULL_WRITERS = r'''
import sys, numpy as np, xarray as xr
from mooredsim.io.atomic import write_json, write_netcdf, write_zarr, write_csv, DiskFullError
import pandas as pd
d = sys.argv[1]
big = xr.Dataset({"x": (("t",), np.random.default_rng(0).standard_normal(200_000))})
cases = {"nc": lambda: write_netcdf(big, f"{d}/a.nc"), "zarr": lambda: write_zarr(big, f"{d}/a.zarr"),
         "csv": lambda: write_csv(pd.DataFrame({"x": big["x"].values}), f"{d}/a.csv"),
         "json": lambda: write_json({"x": big["x"].values.tolist()}, f"{d}/a.json")}
for name, f in cases.items():
    try:
        f()
        print(name, "WROTE")
    except DiskFullError as err:
        print(name, "DISKFULL", err)
    except Exception as err:
        print(name, "OTHER", type(err).__name__, err)
import os
print("LEFT", sorted(os.listdir(d)))
'''


def test_every_writer_on_a_really_full_disk_says_disk_full(tmp_path):
    """netCDF, zarr, CSV and JSON outputs on a 256 kB tmpfs: each raises DiskFullError
    naming its path, and the folder holds nothing afterwards (no partial file)."""
    if not _can_mount_tmpfs(tmp_path):
        pytest.skip("no unshare/tmpfs here (the simulated ENOSPC test covers the logic)")
    mnt = tmp_path / "small"
    mnt.mkdir()
    (tmp_path / "w.py").write_text(_FULL_WRITERS)
    proc = subprocess.run(["unshare", "-rm", "sh", "-c",
                           f"mount -t tmpfs -o size=256k none {mnt} && {sys.executable} {tmp_path / 'w.py'} {mnt}"],
                          capture_output=True, text=True, timeout=120, env=_env())
    assert proc.returncode == 0, proc.stderr[-3000:]
    lines = dict(line.split(" ", 1) for line in proc.stdout.strip().splitlines())
    for name, ext in (("nc", "a.nc"), ("zarr", "a.zarr"), ("csv", "a.csv"), ("json", "a.json")):
        assert lines[name].startswith("DISKFULL disk full:") and f"{mnt}/{ext}" in lines[name], (name, lines[name])
    assert lines["LEFT"] == "[]", lines["LEFT"]


# -- the rule's log: tracebacks, a full disk, orphaned temporaries -----------------------

_SNAKEFILE = r'''
rule fail:
    output: "out/fail.json"
    log: "logs/fail.log"
    script: "fail.py"

rule full:
    output: "small/big.nc"
    log: "logs/full.log"
    script: "full.py"

rule slow:
    output: "out/slow.json"
    log: "logs/slow.log"
    params: sleep=config.get("sleep", 0)
    script: "slow.py"
'''

_SCRIPTS = {
    "fail.py": '''
from mooredsim.io.logs import rule_logging
rule_logging(snakemake)
import json
json.loads("{not json")
''',
    "full.py": '''
from mooredsim.io.logs import rule_logging
rule_logging(snakemake)
import numpy as np, xarray as xr
from mooredsim.io.atomic import write_netcdf
write_netcdf(xr.Dataset({"x": (("t",), np.ones(400_000))}), snakemake.output[0])
''',
    "slow.py": '''
from mooredsim.io.logs import rule_logging
rule_logging(snakemake)
import time
from mooredsim.io.atomic import atomic_path
with atomic_path(snakemake.output[0]) as tmp:
    tmp.write_text("half")
    time.sleep(float(snakemake.params.sleep))
    tmp.write_text("{}")
''',
}


def _mini_workflow(tmp_path) -> Path:
    wd = tmp_path / "wf"
    wd.mkdir()
    (wd / "Snakefile").write_text(_SNAKEFILE)
    for name, text in _SCRIPTS.items():
        (wd / name).write_text(textwrap.dedent(text))
    return wd


def _snakemake(wd, *args, timeout=120, **kw):
    return subprocess.run([sys.executable, "-m", "snakemake", *args, "--cores", "1", "-d", str(wd),
                           "-s", str(wd / "Snakefile")], capture_output=True, text=True, timeout=timeout,
                          env=_env(), **kw)


def test_a_failing_rule_writes_its_traceback_into_its_own_log(tmp_path):
    """An uncaught exception in a script ends up in the rule's log with the traceback
    (file, line, exception), not only in Snakemake's output."""
    wd = _mini_workflow(tmp_path)
    proc = _snakemake(wd, "out/fail.json")
    assert proc.returncode != 0
    log = (wd / "logs" / "fail.log").read_text()
    assert "rule fail: started" in log
    assert "rule fail failed: JSONDecodeError" in log and "Traceback (most recent call last)" in log, log
    assert 'json.loads("{not json")' in log, log


def test_a_rule_on_a_full_disk_says_so_in_its_log(tmp_path):
    """The same rule, its output on a 256 kB tmpfs, its log on the ordinary disk: the
    log names the disk-full condition and the output path."""
    if not _can_mount_tmpfs(tmp_path):
        pytest.skip("no unshare/tmpfs here (the simulated ENOSPC test covers the logic)")
    wd = _mini_workflow(tmp_path)
    mnt = wd / "small"
    mnt.mkdir()
    cmd = (f"mount -t tmpfs -o size=256k none {mnt} && {sys.executable} -m snakemake small/big.nc --cores 1 "
           f"-d {wd} -s {wd / 'Snakefile'}")
    proc = subprocess.run(["unshare", "-rm", "sh", "-c", cmd], capture_output=True, text=True, timeout=180,
                          env=_env())
    assert proc.returncode != 0
    log = (wd / "logs" / "full.log").read_text()
    assert "DiskFullError" in log and f"disk full: no space left on the device of {mnt}" in log, log
    assert f"{mnt}/big.nc" in log, log


def test_a_killed_job_is_unlocked_and_its_temporary_removed_by_the_next_run(tmp_path):
    """Kill Snakemake and its job hard (SIGKILL to the process group) while the job's
    temporary output exists; the next run is refused until `snakemake --unlock`
    (README: troubleshooting), then the rerun of that job removes the orphaned temporary
    and says so in its log, and the output is complete."""
    wd = _mini_workflow(tmp_path)
    proc = subprocess.Popen([sys.executable, "-m", "snakemake", "out/slow.json", "--cores", "1", "-d", str(wd),
                             "-s", str(wd / "Snakefile"), "--config", "sleep=60"], env=_env(),
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    try:
        deadline = time.time() + 90
        while time.time() < deadline and not list((wd / "out").glob(".slow.json.*.tmp")):
            time.sleep(0.2)
        orphans = list((wd / "out").glob(".slow.json.*.tmp"))
        assert orphans, "the job never started its write"
    finally:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait(timeout=30)
    assert orphans[0].exists() and not (wd / "out" / "slow.json").exists()
    locked = _snakemake(wd, "out/slow.json")
    out = locked.stdout + locked.stderr
    assert locked.returncode != 0 and "Directory cannot be locked" in out and "--unlock" in out, out[-2000:]
    assert _snakemake(wd, "--unlock").returncode == 0
    rerun = _snakemake(wd, "out/slow.json", "--rerun-incomplete")
    assert rerun.returncode == 0, rerun.stderr[-3000:]
    assert (wd / "out" / "slow.json").read_text() == "{}"
    assert list((wd / "out").iterdir()) == [wd / "out" / "slow.json"]
    log = (wd / "logs" / "slow.log").read_text()
    assert f"removed out/{orphans[0].name}, left by an interrupted earlier run of this job" in log, log


def test_a_write_removes_the_temporaries_of_dead_writers_only(tmp_path):
    """Before its own write, atomic_path removes temporaries of dead processes of this
    host and keeps those of a live process (a concurrent writer of a shared cache) and
    of another host; a job start (rule_logging) removes all of its outputs'."""
    target = tmp_path / "db.nc"
    host = atomic._HOST
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    names = {"dead": f".db.nc.{host}.{dead.pid}.abcd1234.tmp", "live": f".db.nc.{host}.{os.getppid()}.abcd1234.tmp",
             "other_host": ".db.nc.elsewhere.1.abcd1234.tmp", "unrelated": f".db.nc.bak.{host}.{dead.pid}.abcd1234.tmp"}  # db.nc.bak's
    for n in names.values():
        (tmp_path / n).write_text("x")
    (tmp_path / f".db.nc.{host}.{dead.pid}.dir00000.tmp").mkdir()
    write_json({"a": 1}, target)
    left = {p.name for p in tmp_path.iterdir()}
    assert names["dead"] not in left and f".db.nc.{host}.{dead.pid}.dir00000.tmp" not in left
    assert {names["live"], names["other_host"], names["unrelated"], "db.nc"} <= left
    # a job start: every temporary of its outputs goes, nothing else
    log = tmp_path / "logs" / "r.log"
    rule_logging(SimpleNamespace(log=[str(log)], output=[str(target)], rule="r", wildcards=None))
    try:
        left = {p.name for p in tmp_path.iterdir()}
        assert left == {"db.nc", names["unrelated"], "logs"}, left
        assert "left by an interrupted earlier run" in log.read_text()
    finally:
        from mooredsim.io import logs

        import logging

        logging.captureWarnings(False)
        sys.excepthook = sys.__excepthook__
        logs._RULE_LOG = None
        logs.setup_logging(None)
    assert remove_orphaned_temporaries(target) == []


def test_library_functions_log_into_the_rule_log_after_rule_logging(tmp_path):
    """After rule_logging a library function's own setup_logging(None) keeps the rule's
    log file (it neither truncates it nor drops it)."""
    from mooredsim.io import logs

    log = tmp_path / "r.log"
    try:
        lg = rule_logging(SimpleNamespace(log=[str(log)], output=[], rule="r"))
        lg.info("first line")
        logs.setup_logging(None).info("from the library")
        logs.setup_logging(str(log)).info("again")
        text = log.read_text()
        assert "first line" in text and "from the library" in text and "again" in text, text
    finally:
        import logging

        logging.captureWarnings(False)
        sys.excepthook = sys.__excepthook__
        logs._RULE_LOG = None
        logs.setup_logging(None)
