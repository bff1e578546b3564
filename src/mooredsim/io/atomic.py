"""Atomic output: write to a temporary sibling, then move into place.

An interrupted job must leave nothing that looks finished.  Every writer in
mooredsim goes through :func:`atomic_path`, which yields a temporary path in the
same directory as the target (so the final ``os.replace`` is atomic on POSIX) and
moves it onto the target only if the block finishes without an exception.
Directories (zarr stores) are handled too: an existing target directory is
removed only after the new one is complete.

A job killed hard (``SIGKILL``, a node lost) leaves its temporary behind.  Its name,
``.<target name>.<host>.<pid>.<random>.tmp``, says which process wrote it: the next
write of the same target removes the temporaries of dead processes of this host, and
the next run of the job removes every temporary of its outputs before it starts
(:func:`remove_orphaned_temporaries`, called by :func:`mooredsim.io.logs.rule_logging`).

A full disk is reported as such: :class:`DiskFullError` names the target, the
temporary (removed) and the free space, whichever writer (netCDF, zarr, CSV, PNG, JSON)
ran into it.
"""

from __future__ import annotations

import contextlib
import errno
import json
import os
import shutil
import socket
import tempfile
import time
from pathlib import Path
from typing import Iterator

import numpy as np


#: errno values of a full disk or an exhausted quota
DISK_FULL_ERRNOS = frozenset(e for e in (errno.ENOSPC, getattr(errno, "EDQUOT", None)) if e is not None)


class DiskFullError(OSError):
    """No space left where an output is written (the message names the paths)."""

    def __init__(self, target: Path, tmp: Path | None, cause: BaseException):
        self.target, self.tmp, self.cause = Path(os.path.abspath(target)), tmp, cause
        free = _free_space(self.target.parent)
        super().__init__(errno.ENOSPC, (
            f"disk full: no space left on the device of {self.target.parent} while writing {self.target}"
            f" ({free}; the partial output {tmp.name if tmp else '(none)'} is removed): free space there,"
            f" or point results_dir elsewhere, and rerun the job; cause: {type(cause).__name__}: {cause}"))

    def __str__(self) -> str:
        return self.strerror


def _free_space(folder: Path) -> str:
    try:
        st = os.statvfs(folder)
    except OSError:
        return "free space unknown"
    return f"{st.f_bavail * st.f_frsize / 2**20:.1f} MiB free of {st.f_blocks * st.f_frsize / 2**20:.1f} MiB"


def is_disk_full(err: BaseException, folder: str | os.PathLike | None = None) -> bool:
    """True when ``err`` (or an exception it was raised from) is a full disk / quota, or,
    for writers that hide the errno (HDF5, numcodecs), when ``folder``'s file system has
    no block left for this user at the time of the failure."""
    seen = set()
    e: BaseException | None = err
    while e is not None and id(e) not in seen:
        seen.add(id(e))
        if isinstance(e, OSError) and e.errno in DISK_FULL_ERRNOS:
            return True
        if "No space left on device" in str(e) or "Disk quota exceeded" in str(e):
            return True
        e = e.__cause__ or e.__context__
    if folder is not None:
        try:
            return os.statvfs(folder).f_bavail == 0
        except OSError:
            return False
    return False


_HOST = socket.gethostname().split(".")[0].replace(".", "_") or "host"


def _temporaries(target: Path):
    """The temporary siblings ``atomic_path`` makes for ``target`` (and the ``.old`` copy
    of a directory being replaced)."""
    head, old = f".{target.name}.", f".{target.name}.old"
    try:
        entries = list(os.scandir(target.parent))
    except FileNotFoundError:
        return
    for entry in entries:
        if entry.name == old:
            yield Path(entry.path)
        elif entry.name.startswith(head) and entry.name.endswith(".tmp"):
            parts = entry.name[len(head):].split(".")
            # <host>.<pid>.<random>.tmp, or <random>.tmp (mkstemp's own form, older versions)
            if (len(parts) == 4 and parts[1].isdigit()) or len(parts) == 2:
                yield Path(entry.path)


def _writer_alive(tmp: Path, target: Path) -> bool:
    """Whether the process named in a temporary's name may still be writing it."""
    parts = tmp.name[len(target.name) + 2:].split(".")
    if len(parts) < 4 or parts[0] != _HOST:
        return True  # another host (shared file system) or an unknown name: leave it
    try:
        pid = int(parts[1])
    except ValueError:
        return True
    if pid == os.getpid():
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def _remove(path: Path) -> None:
    if path.is_dir() and not path.is_symlink():
        shutil.rmtree(path, ignore_errors=True)
    else:
        with contextlib.suppress(FileNotFoundError):
            path.unlink()


def remove_orphaned_temporaries(target: str | os.PathLike, *, all_writers: bool = True) -> list[Path]:
    """Remove what an interrupted write of ``target`` left: its temporaries and the
    ``.old`` copy of a replaced directory.  ``all_writers=False`` keeps the temporaries
    of live processes (or of other hosts): what a writer does before its own write.
    Returns the paths removed."""
    target = Path(target)
    removed = []
    for tmp in _temporaries(target):
        if tmp.name.endswith(".old") and not all_writers:
            continue  # the replace of a live writer may be in progress
        if all_writers or not _writer_alive(tmp, target):
            _remove(tmp)
            removed.append(tmp)
    return removed


@contextlib.contextmanager
def atomic_path(target: str | os.PathLike, *, directory: bool = False) -> Iterator[Path]:
    """Yield a temporary path that replaces ``target`` when the block succeeds.

    Parameters
    ----------
    target:
        Final path of the file or directory.
    directory:
        True when the output is a directory (a zarr store).  The temporary path
        does not exist yet when yielded; the writer creates it.

    Raises :class:`DiskFullError` (an ``OSError``, errno ``ENOSPC``) when the block or
    the move fails for want of space; the temporary is removed either way.
    """
    target = Path(target)
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        if is_disk_full(err):
            raise DiskFullError(target, None, err) from err
        raise
    remove_orphaned_temporaries(target, all_writers=False)
    try:
        fd, tmp_name = tempfile.mkstemp(prefix=f".{target.name}.{_HOST}.{os.getpid()}.", suffix=".tmp",
                                        dir=target.parent)
    except OSError as err:
        if is_disk_full(err, target.parent):
            raise DiskFullError(target, None, err) from err
        raise
    os.close(fd)
    tmp = Path(tmp_name)
    tmp.unlink()  # the writer creates it (file or directory)
    try:
        yield tmp
        if not tmp.exists():
            raise FileNotFoundError(f"writer produced nothing for {target}")
        if directory:
            if target.exists():
                old = target.with_name(f".{target.name}.old")
                if old.exists():
                    shutil.rmtree(old)
                os.replace(target, old)
                os.replace(tmp, target)
                shutil.rmtree(old)
            else:
                os.replace(tmp, target)
        else:
            os.replace(tmp, target)
    except Exception as err:
        if not isinstance(err, DiskFullError) and is_disk_full(err, target.parent):
            raise DiskFullError(target, tmp, err) from err
        raise
    finally:
        if tmp.exists():
            if tmp.is_dir():
                _remove_tree_settled(tmp)
            else:
                tmp.unlink()


def _remove_tree_settled(path: Path, quiet_s: float = 0.05, max_s: float = 5.0) -> None:
    """Remove a failed writer's directory and keep removing it until it stays gone: an
    asynchronous writer (zarr 3 stores chunks from its own event-loop thread) may still
    have writes in flight after the error reached us, which recreate the tree."""
    t_end = time.monotonic() + max_s
    while True:
        shutil.rmtree(path, ignore_errors=True)
        time.sleep(quiet_s)
        if not path.exists() or time.monotonic() > t_end:
            return


def _json_default(obj):
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, Path):
        return str(obj)
    raise TypeError(f"cannot serialise {type(obj).__name__} to JSON")


def write_json(obj, target: str | os.PathLike) -> None:
    """Write ``obj`` as indented JSON, atomically (numpy scalars allowed)."""
    with atomic_path(target) as tmp:
        tmp.write_text(json.dumps(obj, indent=2, sort_keys=True, default=_json_default) + "\n")


def write_netcdf(ds, target: str | os.PathLike, **kwargs) -> None:
    """Write an xarray Dataset to netCDF, atomically."""
    with atomic_path(target) as tmp:
        ds.to_netcdf(tmp, **kwargs)


def write_zarr(ds, target: str | os.PathLike, **kwargs) -> None:
    """Write an xarray Dataset to a zarr store (a directory), atomically."""
    with atomic_path(target, directory=True) as tmp:
        ds.to_zarr(tmp, mode="w", **kwargs)


def write_csv(df, target: str | os.PathLike, **kwargs) -> None:
    """Write a pandas DataFrame to CSV, atomically."""
    kwargs.setdefault("index", False)
    with atomic_path(target) as tmp:
        df.to_csv(tmp, **kwargs)
