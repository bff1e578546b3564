"""The catalog store: per-run summaries of many simulations, without time series.

One zarr store per catalog job (``results/catalog/<phase>/<chunk>.zarr``) holds, for
every (``config``, ``hour``, ``seed``) the job ran:

- the analysis summaries of :func:`mooredsim.analysis.skill.summarise` — the 27
  zero up-crossing PDFs (``pdf`` (…, series, bin), ``n_values``), the 9 Welch spectra
  (``spectrum`` (…, channel, f)) and the PIANC significant / maximum amplitudes and
  periods per channel — stored as float32 (probability masses and spectral densities
  carry ~7 significant digits, far below the seed-to-seed noise of the metrics);
- ``line_tension_max`` (…, line) in N and ``fender_reaction_max`` (…, fender) in N,
  the maxima over the analysed record (after the run-up ramp); ``line_broken`` and
  ``line_broken_time`` (s, NaN when intact);
- ``failed`` (bool): the solver flagged the run (divergence, NaN, all lines lost);
  its summaries are NaN.

The ``line`` and ``fender`` dims are the union over the hours' mooring plans; a line
absent from an hour's plan has NaN maxima there.  Coordinates ``event`` and ``plan``
ride on ``hour``.

Spectra are kept up to :data:`STORE_F_MAX_HZ` (above the paper's 0.33 Hz comparison
limit): the comparison band ``analysis.f_max_hz`` is applied by the skill stage, so
changing it does not rerun the simulations.

Stores are written atomically (:func:`write_store`, through
:func:`mooredsim.io.atomic.atomic_path`), compressed with zarr's default codec.
"""

from __future__ import annotations

import math
from pathlib import Path

import numba
import numpy as np
import xarray as xr

from mooredsim.io.atomic import atomic_path

STORE_FORMAT = "1"
#: upper frequency (Hz) of the spectra kept in a store; the skill stage cuts at
#: ``analysis.f_max_hz`` (must not exceed this).
STORE_F_MAX_HZ = 0.5

RUN_DIMS = ("config", "hour", "seed")


class StoreError(ValueError):
    """A store that does not hold what a reader asks for (names the store and key)."""


def _fill_for(dtype) -> object:
    if np.issubdtype(dtype, np.floating):
        return np.nan
    if np.issubdtype(dtype, np.bool_):
        return False
    return 0


@numba.njit(cache=True)
def _column_nanmax(a, out):
    """``out[j] = nanmax(a[:, j])`` (NaN for an all-NaN or empty column); pure.

    Equal to ``numpy.nanmax(a, axis=0)`` (a maximum is exact), without its copy; each
    column's running maximum is kept in a register (the samples of a column are visited
    in time order, the first of equal values kept), about 1.5x faster than updating
    ``out`` in memory at every sample.
    """
    n, m = a.shape
    for j in range(m):
        best = np.nan
        for i in range(n):
            v = a[i, j]
            if v == v and not (best >= v):
                best = v
        out[j] = best


def column_nanmax(a) -> np.ndarray:
    """Maximum over the first axis of a (time, column) array ignoring NaN (see
    :func:`_column_nanmax`); a column with no finite sample gives NaN."""
    a = np.ascontiguousarray(a, dtype=np.float64)
    out = np.empty(a.shape[1])
    _column_nanmax(a, out)
    return out


class ChunkAccumulator:
    """Collect the per-run summaries of one job into fixed-size arrays.

    Parameters
    ----------
    config_ids : sequence of int
        Catalog ids of the job's configurations (the ``config`` dim).
    hours : sequence of dict
        Hour records (:func:`mooredsim.config.hours.hour_record`): ``hour_id``,
        ``event``, ``plan``.
    seeds : sequence of int
    line_names, fender_names : sequence of str
        Union of the lines / fenders over the hours' plans.
    """

    def __init__(self, config_ids, hours, seeds, line_names, fender_names):
        self.config_ids = [int(c) for c in config_ids]
        self.hours = list(hours)
        self.hour_ids = [str(h["hour_id"]) for h in self.hours]
        self.seeds = [int(s) for s in seeds]
        self.line_names = list(line_names)
        self.fender_names = list(fender_names)
        self._ci = {c: i for i, c in enumerate(self.config_ids)}
        self._hi = {h: i for i, h in enumerate(self.hour_ids)}
        self._si = {s: i for i, s in enumerate(self.seeds)}
        self._li = {n: i for i, n in enumerate(self.line_names)}
        self._fi = {n: i for i, n in enumerate(self.fender_names)}
        shape = (len(self.config_ids), len(self.hour_ids), len(self.seeds))
        self.shape = shape
        nl, nf = len(self.line_names), len(self.fender_names)
        self.failed = np.zeros(shape, dtype=bool)
        self.line_tension_max = np.full(shape + (nl,), np.nan, dtype=np.float32)
        self.line_broken = np.zeros(shape + (nl,), dtype=bool)
        self.line_broken_time = np.full(shape + (nl,), np.nan, dtype=np.float32)
        self.fender_reaction_max = np.full(shape + (nf,), np.nan, dtype=np.float32)
        self._summary_template: xr.Dataset | None = None
        self._summary: dict[str, np.ndarray] = {}
        self._pos_cache = None

    def _index(self, config_id, hour_id, seed):
        try:
            return self._ci[int(config_id)], self._hi[str(hour_id)], self._si[int(seed)]
        except KeyError as err:
            raise StoreError(f"run ({config_id}, {hour_id}, {seed}) is not part of this job: {err}") from None

    @property
    def has_layout(self) -> bool:
        """True once a summary Dataset has fixed the layout of the summaries."""
        return self._summary_template is not None

    def _init_summary(self, summary: xr.Dataset) -> None:
        self._summary_template = summary
        for name, var in summary.data_vars.items():
            dtype = np.float32 if np.issubdtype(var.dtype, np.floating) else var.dtype
            self._summary[name] = np.full(self.shape + var.shape, _fill_for(np.dtype(dtype)), dtype=dtype)

    def _positions(self, run: xr.Dataset) -> tuple[list[int], list[int]]:
        """The job's positions of the run's lines and fenders, looked up once per pair of
        ``line``/``fender`` index objects (the runs of one system share them)."""
        key = (run.indexes["line"], run.indexes["fender"])
        cached = self._pos_cache
        if cached is None or cached[0][0] is not key[0] or cached[0][1] is not key[1]:
            var = run.variables
            try:
                pos = ([self._li[str(n)] for n in var["line"].values], [self._fi[str(n)] for n in var["fender"].values])
            except KeyError as err:
                raise StoreError(f"run has a line or fender {err} that is not part of this job") from None
            self._pos_cache = cached = (key, pos)
        return cached[1]

    def add(self, config_id, hour_id, seed, run: xr.Dataset, summary: xr.Dataset | None) -> None:
        """Record one run: the solver Dataset ``run`` and its analysis ``summary``.

        ``summary`` is None for a failed run (its summaries stay NaN); a Dataset of
        :func:`mooredsim.analysis.skill.summarise` (the first one fixes the layout:
        dims, coordinates, attributes) or, after that, the mapping of plain arrays of
        :func:`mooredsim.analysis.skill.summary_arrays`.  ``run`` must
        carry ``line_tension`` (time, line) and ``fender_reaction`` (time, fender), or
        the maxima ``line_tension_max`` (line) and ``fender_reaction_max`` (fender) of a
        ``record="maxima"`` run (:func:`mooredsim.solver.run.run_system`), and
        ``line_broken_time`` (line) and the attribute ``failed``.
        """
        i, j, k = self._index(config_id, hour_id, seed)
        failed = bool(run.attrs.get("failed", False))
        self.failed[i, j, k] = failed
        var = run.variables
        lines, fenders = self._positions(run)
        if "line_tension_max" in var:  # a run of record="maxima": the integrator's maxima
            self.line_tension_max[i, j, k, lines] = var["line_tension_max"].values
            self.fender_reaction_max[i, j, k, fenders] = var["fender_reaction_max"].values
        else:
            if var["line_tension"].shape[0]:
                self.line_tension_max[i, j, k, lines] = column_nanmax(var["line_tension"].values)
            if var["fender_reaction"].shape[0]:
                self.fender_reaction_max[i, j, k, fenders] = column_nanmax(var["fender_reaction"].values)
        bt = np.asarray(var["line_broken_time"].values, dtype=float)
        self.line_broken_time[i, j, k, lines] = bt
        self.line_broken[i, j, k, lines] = np.isfinite(bt)
        if summary is None or failed:
            return
        if self._summary_template is None:
            if not isinstance(summary, xr.Dataset):
                raise StoreError("the first summary of a job must be a Dataset (it defines the layout)")
            self._init_summary(summary)
        values = summary.variables if isinstance(summary, xr.Dataset) else summary
        for name, arr in self._summary.items():
            if name not in values:
                raise StoreError(f"summary of run ({config_id}, {hour_id}, {seed}) lacks {name!r}")
            vals = np.asarray(values[name].values if isinstance(summary, xr.Dataset) else values[name])
            if vals.shape != arr.shape[3:]:
                raise StoreError(
                    f"summary {name!r} of run ({config_id}, {hour_id}, {seed}) has shape {vals.shape}, "
                    f"expected {arr.shape[3:]} (fixed bins/frequencies across runs)")
            arr[i, j, k] = vals

    def to_dataset(self, attrs: dict | None = None) -> xr.Dataset:
        """The job's store content as an ``xarray.Dataset`` (see module docstring)."""
        coords = {
            "config": ("config", np.asarray(self.config_ids, dtype=np.int64)),
            "hour": ("hour", np.asarray(self.hour_ids, dtype=str)),
            "event": ("hour", np.asarray([str(h["event"]) for h in self.hours], dtype=str)),
            "plan": ("hour", np.asarray([str(h["plan"]) for h in self.hours], dtype=str)),
            "seed": ("seed", np.asarray(self.seeds, dtype=np.int64)),
            "line": ("line", np.asarray(self.line_names, dtype=str)),
            "fender": ("fender", np.asarray(self.fender_names, dtype=str)),
        }
        data = {
            "failed": (RUN_DIMS, self.failed, {"units": "1", "long_name": "run flagged failed by the solver"}),
            "line_tension_max": (RUN_DIMS + ("line",), self.line_tension_max,
                                 {"units": "N", "long_name": "maximum line tension over the record"}),
            "line_broken": (RUN_DIMS + ("line",), self.line_broken, {"units": "1"}),
            "line_broken_time": (RUN_DIMS + ("line",), self.line_broken_time,
                                 {"units": "s", "long_name": "time of breakage (NaN: intact)"}),
            "fender_reaction_max": (RUN_DIMS + ("fender",), self.fender_reaction_max,
                                    {"units": "N", "long_name": "maximum fender reaction over the record"}),
        }
        ds = xr.Dataset(data, coords=coords)
        if self._summary_template is not None:
            tmpl = self._summary_template
            for name, arr in self._summary.items():
                var = tmpl[name]
                ds[name] = xr.DataArray(arr, dims=RUN_DIMS + var.dims, attrs=dict(var.attrs))
            for cname, c in tmpl.coords.items():
                if cname not in ds.coords:
                    ds = ds.assign_coords({cname: c})
        ds.attrs.update({"store_format": STORE_FORMAT, "store_f_max_hz": STORE_F_MAX_HZ,
                         "has_summaries": int(self._summary_template is not None),
                         "conventions": "docs/conventions.md; docs/catalog.md (store layout)"})
        ds.attrs.update(attrs or {})
        return ds


def store_encoding(ds: xr.Dataset) -> dict:
    """The zarr encoding of a job's store: string variables as variable-length strings."""
    return {name: {"dtype": object} for name, var in ds.variables.items() if var.dtype.kind in "UT"}


def write_store(ds: xr.Dataset, path) -> None:
    """Write a job's store atomically (zarr v2 layout, consolidated metadata, string
    coordinates kept).

    The store is encoded by ``xarray.Dataset.to_zarr`` into an in-memory
    ``zarr.storage.MemoryStore`` over a plain dict (same codecs, chunks and metadata
    as a directory store: the keys and bytes zarr produces do not depend on the store),
    then its ≈ 100 keys are written as the files of a zarr directory store (key
    ``a/b`` → file ``<store>/a/b``, the layout of ``zarr.storage.LocalStore``) under
    :func:`mooredsim.io.atomic.atomic_path`: temporary sibling, moved into place when
    complete.  Bytes identical to ``to_zarr`` on the directory (tested); it skips the
    per-key round trips of zarr's asynchronous local store through its thread pool
    (about half of a job's store-write CPU).
    """
    import zarr

    keys: dict = {}
    ds.to_zarr(zarr.storage.MemoryStore(keys), mode="w", consolidated=True, zarr_format=2,
               encoding=store_encoding(ds))
    with atomic_path(path, directory=True) as tmp:
        tmp.mkdir()
        made = {tmp}
        for key in sorted(keys):
            target = tmp.joinpath(*key.split("/"))
            if target.parent not in made:
                target.parent.mkdir(parents=True, exist_ok=True)
                made.add(target.parent)
            target.write_bytes(keys[key].to_bytes())


def open_store(path, *, dask: bool = True) -> xr.Dataset:
    """Open one store lazily: dask-backed, or (``dask=False``) with xarray's lazy numpy
    indexing, which reads the same bytes without dask's task graph and threads (the skill
    stage: 37.2 → 26.8 s on the 108 stores of the default, tables identical)."""
    path = Path(path)
    if not path.exists():
        raise StoreError(f"catalog store {path} does not exist")
    if dask:
        return xr.open_zarr(path, consolidated=True)
    return xr.open_zarr(path, consolidated=True, chunks=None)


#: zarr/CF attributes that make xarray's decoded values differ from the raw array
_CF_ENCODING_ATTRS = ("scale_factor", "add_offset", "_FillValue", "missing_value", "calendar")


def read_store_arrays(path, names) -> tuple[dict[str, np.ndarray], dict[str, tuple], dict]:
    """``({name: array}, {name: dims}, attrs)`` of a job's store: the variables ``names``
    read with zarr directly, without building the xarray Dataset.

    The values are those of ``open_store(path)[name].values`` (tested): the stores hold
    plain float32/int64/bool/string arrays whose fill value is NaN (floats) or none, so
    xarray's decoding changes nothing.  An array carrying any other encoding (a CF
    ``scale_factor``, a non-NaN fill value, …) is refused with :class:`StoreError` naming
    it, rather than read raw.  About half the time of ``xr.open_zarr(...).load()`` per
    store (the skill stage reads every store).
    """
    import zarr

    path = Path(path)
    if not path.exists():
        raise StoreError(f"catalog store {path} does not exist")
    try:
        g = zarr.open_group(str(path), mode="r", use_consolidated=True)
    except Exception as e:  # noqa: BLE001 — zarr raises several types for a damaged store
        raise StoreError(f"catalog store {path}: not a readable zarr store ({e})") from None
    out, dims = {}, {}
    for name in names:
        if name not in g:
            raise StoreError(f"catalog store {path} has no variable {name!r}")
        a = g[name]
        bad = [k for k in _CF_ENCODING_ATTRS if k in a.attrs]
        fill = a.fill_value
        if fill is not None and not (isinstance(fill, (float, np.floating)) and np.isnan(fill)):
            bad.append(f"fill value {fill!r}")
        if bad:
            raise StoreError(f"catalog store {path}: variable {name!r} is encoded ({', '.join(map(str, bad))}); "
                             "read it with open_store")
        out[name] = a[...]
        dims[name] = tuple(a.attrs.get("_ARRAY_DIMENSIONS", ()))
    return out, dims, dict(g.attrs)


def store_size_bytes(path) -> int:
    """Bytes on disk of a store directory."""
    return sum(p.stat().st_size for p in Path(path).rglob("*") if p.is_file())


def chunk_ids(config_ids, chunk_size: int) -> list[list[int]]:
    """Split sorted configuration ids into consecutive chunks of ``chunk_size``."""
    if int(chunk_size) < 1:
        raise StoreError(f"catalog.chunk_size must be ≥ 1, got {chunk_size}")
    ids = sorted(int(c) for c in config_ids)
    n = int(chunk_size)
    return [ids[i:i + n] for i in range(0, len(ids), n)]


def chunk_name(index: int, n_chunks: int) -> str:
    """Wildcard value of a chunk: ``c`` + zero-padded index (sorts like the ids)."""
    width = max(3, int(math.log10(max(n_chunks, 1))) + 1)
    return f"c{index:0{width}d}"


def read_benchmark(path) -> dict | None:
    """The first row of a Snakemake ``benchmark:`` TSV (s, max_rss in MB, …), or None."""
    import pandas as pd

    p = Path(path)
    if not p.exists():
        return None
    df = pd.read_csv(p, sep="\t")
    if df.empty:
        return None
    return {k: (float(v) if isinstance(v, (int, float, np.number)) else v) for k, v in df.iloc[0].items()}


def catalog_summary(store_paths, *, protocol: str) -> dict:
    """Headline numbers of the catalog stage from its stores.

    The jobs' costs come from the stores' own attributes (:func:`mooredsim.catalog.jobs.
    process_cost`, the kernel's ``getrusage``): ``job_wall_s_*`` from ``wall_s``,
    ``job_max_rss_mb_max`` from ``max_rss_mb`` (the process's true peak RSS, where
    Snakemake's ``benchmark:`` file sampled it every 0.5-30 s).  ``catalog_job`` carries
    no ``benchmark:`` directive: its psutil sampling cost the Snakemake controller about
    half its CPU time (docs/catalog.md, "Cost").
    """
    n_runs = n_failed = n_broken = 0
    configs: set[int] = set()
    sizes = []
    walls = []
    rss = []
    for p in store_paths:
        ds = open_store(p)
        configs.update(int(c) for c in ds["config"].values)
        n = int(ds["failed"].size)
        n_runs += n
        n_failed += int(ds["failed"].values.sum())
        if ds.sizes.get("line", 0) and n:
            n_broken += int(ds["line_broken"].values.any(axis=-1).sum())
        sizes.append(store_size_bytes(p))
        if "wall_s" in ds.attrs:
            walls.append(float(ds.attrs["wall_s"]))
        if "max_rss_mb" in ds.attrs:
            rss.append(float(ds.attrs["max_rss_mb"]))
    return {
        "protocol": protocol,
        "n_jobs": len(store_paths),
        "n_configs": len(configs),
        "n_runs": n_runs,
        "n_failed_runs": n_failed,
        "n_runs_with_line_breakage": n_broken,
        "store_bytes_total": int(sum(sizes)),
        "store_bytes_max": int(max(sizes)) if sizes else 0,
        "job_wall_s_total": round(sum(walls), 3),
        "job_wall_s_max": round(max(walls), 3) if walls else None,
        "job_max_rss_mb_max": round(max(rss), 1) if rss else None,
    }


def write_catalog_summary(store_paths, out_path, *, protocol: str, log_path=None) -> None:
    """Workflow entry of ``catalog_summary`` (``results/summary/catalog.json``)."""
    from mooredsim.io.atomic import write_json
    from mooredsim.io.logs import setup_logging

    logger = setup_logging(log_path)
    s = catalog_summary(store_paths, protocol=protocol)
    logger.info("catalog: %s", s)
    write_json(s, out_path)


def write_catalog_table(rows, out_path, *, log_path=None) -> None:
    """Workflow entry of ``catalog_table``: the configurations run, one row each (CSV)."""
    import pandas as pd

    from mooredsim.io.atomic import write_csv
    from mooredsim.io.logs import setup_logging

    setup_logging(log_path)
    write_csv(pd.DataFrame(list(rows)), out_path)
