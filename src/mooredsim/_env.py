"""Process environment defaults, applied once when mooredsim is imported, and the thread pinning
that makes results independent of ``--cores`` (docs/hydro.md, "Determinism").

- ``NUMBA_CACHE_DIR``: a per-user writable folder (concurrent jobs sharing a cache in
  the source tree have raced).
- ``CAPYTAINE_CACHE_DIR``: Capytaine tabulates its Green function there on first use;
  it must be set before ``import capytaine``.
- ``OPENBLAS_NUM_THREADS=1`` (and the other BLAS libraries' variables): one BLAS thread.
  A multi-threaded BLAS splits its sums between threads, so the LU solves of the panel
  model differed in the last bits between 1 and 2 threads (up to 9e-14 relative in A(ω),
  2e-9 in the diffraction force), and Capytaine's OpenMP threads and OpenBLAS's threads
  fighting over 2 cores made runs 1–3× slower (measured 4×).  Snakemake sets these
  variables to a rule's ``threads`` for every job, so they are only a default:
  :func:`single_thread_blas` pins the loaded libraries themselves.
Values already set by the user are kept (the pinning does not depend on them).
"""

import os
from pathlib import Path

_cache = Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache")) / "mooredsim"
os.environ.setdefault("NUMBA_CACHE_DIR", str(_cache / "numba"))
os.environ.setdefault("CAPYTAINE_CACHE_DIR", str(_cache / "capytaine"))
for _var in ("OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "BLIS_NUM_THREADS", "VECLIB_MAXIMUM_THREADS"):
    os.environ.setdefault(_var, "1")


def single_thread_blas(preload=()):
    """Context manager: every BLAS/LAPACK library loaded in the process runs on one thread.

    Sums inside a threaded BLAS (dot products, LU and least-squares factorisations) are
    split by thread count, so their last bits depend on it; with one thread they do not.
    ``threadpoolctl`` limits only the libraries already loaded: numpy is imported first,
    and the modules named in ``preload`` (e.g. ``"capytaine"``, which loads scipy's own
    BLAS).  A library loaded later starts with the ``OPENBLAS_NUM_THREADS`` of the process
    (1 by default, a rule's ``threads`` under Snakemake).  OpenMP threads (Capytaine's matrix
    assembly) are left as they are: each panel's influence coefficients are computed by one
    thread, and every output was measured bit-identical with 1 and 2 OpenMP threads.
    """
    import importlib

    import numpy  # noqa: F401  (load numpy's BLAS before limiting it)
    from threadpoolctl import threadpool_limits

    for name in preload:
        importlib.import_module(name)
    return threadpool_limits(limits=1, user_api="blas")


def blas_single_thread(func=None, *, preload=()):
    """Decorator: ``func`` runs inside :func:`single_thread_blas` (its numbers do not depend on
    the BLAS thread count the process was started with, e.g. a Snakemake rule's ``threads``).
    ``@blas_single_thread(preload=("capytaine",))`` loads those modules' libraries first."""
    import functools

    def wrap(f):
        @functools.wraps(f)
        def wrapper(*args, **kwargs):
            with single_thread_blas(preload):
                return f(*args, **kwargs)

        return wrapper

    return wrap(func) if func is not None else wrap
