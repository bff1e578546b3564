"""Cost of the catalog workflow (stages catalog + skill), measured on a fraction, scaled.

Prints ``name=value`` lines:

``dag_catalog_s``          wall time of ``snakemake catalog -n`` on the full default
                           (648 configurations × 32 hours × 3 seeds: 32 ``catalog_forcing``
                           + ``full_catalog_jobs`` ``catalog_job``, 108 with the default
                           ``catalog.chunk_size`` 6);
``dag_all_stages_s``       the same for ``catalog skill select validate`` (a campaign
                           folder stands in for the measurements);
``fraction_runs``          runs in the measured fraction: ``--configs`` configurations
                           (default 2 catalog jobs' worth, 12) × ``--hours`` hours (default 2,
                           of event E) × 3 seeds, full 3-h records at dt 0.2 s;
``fraction_catalog_wall_s`` / ``fraction_skill_wall_s``: wall time of ``snakemake
                           catalog`` / ``snakemake skill`` on that fraction with ``--cores 2``
                           (0 when the outputs of a kept directory were up to date);
``fraction_controller_cpu_s``: CPU seconds of the Snakemake controller process itself
                           during ``snakemake catalog`` on the fraction (its jobs excluded;
                           ``/proc/<pid>/stat``), start-up and DAG included (the excitation
                           files are made beforehand by ``snakemake catalog_forcing_index``);
``controller_cpu_s_per_job``: that minus the controller CPU of ``snakemake catalog -n`` on
                           the finished fraction (start-up + DAG + up-to-date checks), per job
                           run (the catalog jobs + ``catalog_table`` + ``catalog_summary``);
``dag_catalog_controller_cpu_s``: controller CPU of ``snakemake catalog -n`` on the full default;
``forcing_job_cpu_s``      CPU seconds of one ``catalog_forcing`` job (one hour, 3 seeds):
                           start-up + synthesis, from the file's attributes;
``job_startup_cpu_s``      CPU seconds of a ``catalog_job`` before its first line of work
                           (interpreter, Snakemake's script preamble, imports), by
                           ``getrusage`` at the job's entry (stored in the store's attributes);
``job_setup_cpu_s``        CPU seconds once per job inside it: database, model matrices, effects;
``job_first_hour_extra_cpu_s``: the first hour's excess over a later hour (numba kernels
                           loaded from their cache — compiled beforehand by a short warm-up
                           run, as the first jobs of a full run do for the others — and
                           lazy imports);
``job_store_write_cpu_s``  CPU seconds of writing one job's zarr store (re-written here,
                           zarr imported beforehand);
``job_process_cpu_s``      CPU seconds of a whole ``catalog_job`` process: the CPU of every
                           process ``snakemake catalog`` waited for (``getrusage`` children:
                           the controller and its jobs, exit included) minus the controller's
                           own and the ``benchmark:`` ``cpu_time`` of ``catalog_table`` and
                           ``catalog_summary``, per catalog job (``catalog_job`` has no
                           ``benchmark:`` file: its sampling cost the controller), and
``job_after_runs_cpu_s``   its part after the runs (that minus ``cpu_startup_s`` and
                           ``cpu_runs_s``): the zarr import and the store write (the
                           interpreter's shutdown is skipped by
                           ``end_job_process``, ≈ 0.02 s instead of ≈ 0.4 s) — the scaling
                           takes this, or the store write when larger;
``job_cpu_s_per_hour``     CPU seconds of one 4-configuration job per later berthing hour
                           (12 runs, reading the excitation, analysis), from the store's
                           per-hour attributes;
``*_ms_per_run``           the CPU split per run in those hours: ``forcing`` (reading the
                           stored excitation and building the Forcing), ``system``, ``run``
                           (equilibrium, integration, output Dataset; per run),
                           ``analysis`` (sensor chain, summaries, store arrays; per run);
                           ``all_in``: the full default's scaled CPU time (below) per run;
``full_catalog_cpu_h`` / ``full_catalog_wall_min_2cores``: the full default, scaled as
                           32 forcing jobs + ``full_catalog_jobs`` × (start-up + set-up + first-hour extra +
                           after-runs part + 32 × ``job_cpu_s_per_hour``) + the controller
                           (``dag_catalog_controller_cpu_s`` + jobs ×
                           ``controller_cpu_s_per_job``; it competes with the jobs for the
                           cores), over 2 cores; ``full_controller_cpu_s`` that last part;
``skill_ms_per_store`` / ``skill_ms_per_cell``: in-process CPU time of
                           :func:`mooredsim.catalog.skill.score_stores` without the noise
                           floor, split into a cost per store (read, the reference check of
                           the first store's first cell) and one per (configuration, hour)
                           (the score from the loaded arrays, a store's configurations of
                           one hour together as the stage does, timed alone); and
                           ``skill_noise_ms_per_cell`` the extra cost of a cell's
                           leave-one-seed-out floor;
``full_skill_min``         the default's stores + 20,736 cells + 8 noise cells per hour × 32 hours
                           (one job, one core);
``full_catalog_skill_wall_min_2cores``: the two added (the skill job starts when the
                           last store is written);
``store_bytes_per_run`` / ``full_store_gb``: measured store bytes per run, × 62,208 runs;
``forcing_file_mb`` / ``full_forcing_gb``: one hour's excitation file and the 32 of the full
                           default (kept beside the stores);
``max_rss_mb``             peak RSS of the largest job (``getrusage`` of the catalog and
                           forcing jobs, benchmark file of the skill job);
``baseline_ms_per_run``    the baseline, measured in the same sitting: the CPU per run of the
                           library's single-run path — :func:`mooredsim.catalog.jobs.simulate_run`
                           (the excitation synthesised for the run, its own mooring system,
                           full histories) then :func:`~mooredsim.catalog.jobs.summarise_run`
                           (Dataset summaries) — the loop a user writes without the catalog
                           stage, timed in-process on 2 configurations × 1 hour × 3 seeds of
                           the fraction (imports and kernel loads excluded by a warm-up run);
``speedup_vs_single_run_path``: that over the catalog job's steady CPU per run (the sum of the
                           ``*_ms_per_run`` parts);
``target_*``               the targets and the ratios of the figures to them (below 1:
                           met): ``full_catalog_skill_wall_min_2cores`` / 30 min,
                           ``full_store_gb`` / 2 GB, ``max_rss_mb`` / 2048 MB;
``machine``                the CPU model and the number of cores the figures were measured on
                           (``/proc/cpuinfo``, ``os.cpu_count``): the CPU figures scale with it.

The hydrodynamic database is built by the workflow with the quick overlay's coarse
``hydro`` section (its cost is the hydro stage's, not counted here); the cost of a run
does not depend on the panel mesh (state-space radiation), only on the
frequency/direction grid through the forcing.  The measurements are synthetic:
configuration 310 with seed 5, 1-h records.  The machine is shared: CPU times are the
measure (the scaled wall assumes two free cores).  Run: ``python benchmarks/workflow.py
[--keep DIR]``.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]
CONFIG = ROOT / "config" / "config.yaml"
FULL_CONFIGS, FULL_HOURS = 648, 32


def snakemake(args, workdir, configfiles, timeout=7200, *, cpu=None):
    """Run snakemake; return (wall s, stdout).  With ``cpu`` (a dict), ``cpu["controller_s"]``
    receives the controller process's own CPU seconds (user + system, its jobs excluded),
    read from ``/proc/<pid>/stat`` until it exits, and ``cpu["waited_s"]`` the CPU of the
    controller and every process it waited for (``getrusage(RUSAGE_CHILDREN)`` difference)."""
    import os
    import resource

    ru0 = resource.getrusage(resource.RUSAGE_CHILDREN)

    cmd = [sys.executable, "-m", "snakemake", *args, "-s", str(ROOT / "Snakefile"), "-d", str(workdir),
           "--workflow-profile", "none", "--configfile", *[str(c) for c in configfiles]]
    t0 = time.perf_counter()
    with tempfile.TemporaryFile("w+") as out, tempfile.TemporaryFile("w+") as err:
        proc = subprocess.Popen(cmd, stdout=out, stderr=err, text=True)
        tck, own = os.sysconf("SC_CLK_TCK"), 0.0
        while proc.poll() is None:
            try:
                fields = Path(f"/proc/{proc.pid}/stat").read_text().rsplit(")", 1)[1].split()
                own = (int(fields[11]) + int(fields[12])) / tck
            except (OSError, IndexError, ValueError):
                pass
            if time.perf_counter() - t0 > timeout:
                proc.kill()
                raise RuntimeError(f"snakemake timed out after {timeout} s: {' '.join(cmd)}")
            time.sleep(0.2)
        out.seek(0)
        err.seek(0)
        stdout, stderr = out.read(), err.read()
    if proc.returncode != 0:
        raise RuntimeError(f"snakemake failed: {' '.join(cmd)}\n{stderr[-3000:]}")
    if cpu is not None:
        ru1 = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpu["controller_s"] = own
        cpu["waited_s"] = (ru1.ru_utime + ru1.ru_stime) - (ru0.ru_utime + ru0.ru_stime)
    return time.perf_counter() - t0, stdout


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--configs", type=int, default=None,
                    help="configurations of the fraction, a multiple of catalog.chunk_size (default: 2 jobs' worth)")
    ap.add_argument("--hours", type=int, default=2)
    ap.add_argument("--keep", help="work directory to keep (default: a temporary one)")
    args = ap.parse_args(argv)

    from mooredsim.catalog.jobs import physics_config, simulate_run
    from mooredsim.catalog.regenerate import find_hour, find_row
    from mooredsim.catalog.store import open_store, read_benchmark, store_size_bytes
    from mooredsim.config import load_config

    work = Path(args.keep or tempfile.mkdtemp(prefix="mooredsim-bench-"))
    work.mkdir(parents=True, exist_ok=True)
    (work / "campaign").mkdir(exist_ok=True)
    (work / "dag").mkdir(exist_ok=True)
    stand_in = work / "dag.yaml"
    stand_in.write_text(yaml.safe_dump({"campaign": {"source": str(work / "campaign")}}, sort_keys=False))
    dag_ctl: dict = {}
    t, _ = snakemake(["catalog", "-n"], work / "dag", [CONFIG], cpu=dag_ctl)
    print(f"dag_catalog_s={t:.2f}")
    print(f"dag_catalog_controller_cpu_s={dag_ctl['controller_s']:.2f}")
    t, _ = snakemake(["catalog", "skill", "select", "validate", "-n"], work / "dag", [CONFIG, stand_in])
    print(f"dag_all_stages_s={t:.2f}")

    cfg = load_config(CONFIG, base_dir=ROOT)
    from mooredsim.catalog.jobs import CatalogPlan

    full_chunks = CatalogPlan(cfg).phases["all"].chunks  # the default's catalog jobs
    FULL_JOBS = len(full_chunks)
    full_job_configs = max(len(c) for c in full_chunks.values())
    print(f"full_catalog_jobs={FULL_JOBS}")
    hours = [h for h in cfg_hours(cfg) if h.startswith("E")][: args.hours]
    n_configs = args.configs or 2 * full_job_configs
    if n_configs % full_job_configs:
        ap.error(f"--configs {n_configs} is not a multiple of catalog.chunk_size ({full_job_configs}): "
                 "the fraction's jobs must be the size of the full default's")
    ids = list(range(0, FULL_CONFIGS, FULL_CONFIGS // n_configs))[:n_configs]
    hydro = work / "results" / "hydro" / "hydrodb.nc"
    camp = work / "measured"
    camp.mkdir(exist_ok=True)
    coarse = yaml.safe_load((ROOT / "config" / "quick.yaml").read_text())["hydro"]
    over = work / "fraction.yaml"
    over.write_text(yaml.safe_dump({"hydro": coarse, "campaign": {"source": str(camp), "truth_file": None},
                                    "catalog": {"subset": ids}, "hours_subset": hours}, sort_keys=False))
    snakemake(["hydro_database", "--cores", "2"], work, [CONFIG, over])
    # synthetic 1-h measurements of configuration 310, seed 5
    if not (camp / "forcing.csv").exists():
        write_measurements(cfg, hydro, hours, camp, find_row, find_hour, physics_config, simulate_run)
    warm_caches(cfg, hydro)
    snakemake(["catalog_forcing_index", "--cores", "2"], work, [CONFIG, over])
    ctl: dict = {}
    t_cat, _ = snakemake(["catalog", "--cores", "2"], work, [CONFIG, over], cpu=ctl)
    idle: dict = {}
    snakemake(["catalog", "-n"], work, [CONFIG, over], cpu=idle)
    t_sk, _ = snakemake(["skill", "--cores", "2"], work, [CONFIG, over])
    n_runs = len(ids) * len(hours) * len(cfg["simulation"]["seeds"])
    print(f"fraction_runs={n_runs}")
    print(f"fraction_catalog_wall_s={t_cat:.1f}")
    print(f"fraction_skill_wall_s={t_sk:.1f}")
    print(f"fraction_controller_cpu_s={ctl.get('controller_s', 0.0):.2f}")
    res = work / "results"
    stores = sorted((res / "catalog" / "all").glob("*.zarr"))
    n_jobs_run = len(stores) + 2  # + catalog_table, catalog_summary
    ctl_per_job = max(ctl["controller_s"] - idle["controller_s"], 0.0) / n_jobs_run
    print(f"controller_cpu_s_per_job={ctl_per_job:.3f}")
    attrs = [open_store(p).attrs for p in stores]
    forcing = forcing_costs(res / "catalog" / "forcing", hours)
    n_h = len(hours)
    forcing_job = sum(f["cpu_startup_s"] + f["cpu_s"] for f in forcing) / len(forcing)
    split = list(attrs[0]["split"])
    startup = sum(a["cpu_startup_s"] for a in attrs) / len(attrs)
    write = store_write_seconds(stores[0], work)
    # once per job inside it: database, model matrices, effects
    setup = sum(a["cpu_runs_s"] - sum(a["hour_cpu_s"]) for a in attrs) / len(attrs)
    # steady state: the hours after the first (which loads the numba kernels and lazy imports)
    later = [(h, sp) for a in attrs for h, sp in zip(a["hour_cpu_s"][1:], a["hour_split_s"][1:])] or \
        [(a["hour_cpu_s"][0], a["hour_split_s"][0]) for a in attrs]
    per_hour_cpu = sum(h for h, _ in later) / len(later)
    first_extra = sum(a["hour_cpu_s"][0] for a in attrs) / len(attrs) - per_hour_cpu
    runs_per_hour = attrs[0]["n_runs"] / n_h
    # the whole job processes (every process snakemake waited for, minus the controller and
    # the two small rules with benchmark: files): what follows the runs
    others = [read_benchmark(res / "logs" / "catalog" / f"{r}.benchmark.tsv") for r in ("catalog_table", "catalog_summary")]
    jobs_cpu = ctl["waited_s"] - ctl["controller_s"] - sum(b["cpu_time"] for b in others if b)
    process = [jobs_cpu / len(stores)]
    after_runs = process[0] - sum(a["cpu_startup_s"] + a["cpu_runs_s"] for a in attrs) / len(attrs)
    print(f"forcing_job_cpu_s={forcing_job:.2f}")
    print(f"job_startup_cpu_s={startup:.2f}")
    print(f"job_setup_cpu_s={setup:.2f}")
    print(f"job_first_hour_extra_cpu_s={first_extra:.2f}")
    print(f"job_store_write_cpu_s={write:.2f}")
    if process:
        print(f"job_process_cpu_s={sum(process) / len(process):.2f}")
    print(f"job_after_runs_cpu_s={after_runs:.2f}")
    print(f"job_cpu_s_per_hour={per_hour_cpu:.2f}")
    part_s = [sum(sp[i] for _, sp in later) / len(later) / runs_per_hour for i in range(len(split))]
    for k, v in zip(split, part_s):
        print(f"{k[:-2]}_ms_per_run={1000 * v:.1f}")
    job_full = startup + setup + max(first_extra, 0.0) + max(write, after_runs) + FULL_HOURS * per_hour_cpu
    full_ctl = dag_ctl["controller_s"] + (FULL_JOBS + FULL_HOURS + 3) * ctl_per_job
    full_cpu_s = FULL_HOURS * forcing_job + FULL_JOBS * job_full + full_ctl
    all_in = full_cpu_s / (FULL_CONFIGS * FULL_HOURS * 3)
    print(f"all_in_ms_per_run={1000 * all_in:.1f}")
    print(f"full_controller_cpu_s={full_ctl:.0f}")
    print(f"full_catalog_cpu_h={full_cpu_s / 3600:.2f}")
    print(f"full_catalog_wall_min_2cores={full_cpu_s / 2 / 60:.1f}")
    sk = read_benchmark(res / "logs" / "skill" / "skill_tables_all.benchmark.tsv")
    cells = len(ids) * n_h
    meas = res / "skill" / "measured_summaries.nc"
    total = skill_seconds(stores, meas, cfg["analysis"], n_noise=0)
    per_cell = cell_seconds(stores, meas, cfg["analysis"])
    per_store = max(total - per_cell * cells, 0.0) / len(stores)
    noise_cell = max(skill_seconds(stores, meas, cfg["analysis"], n_noise=len(ids)) - total, 0.0) / cells
    print(f"skill_ms_per_store={1000 * per_store:.1f}")
    print(f"skill_ms_per_cell={1000 * per_cell:.2f}")
    print(f"skill_noise_ms_per_cell={1000 * noise_cell:.1f}")
    full_skill = per_store * FULL_JOBS + per_cell * FULL_CONFIGS * FULL_HOURS + noise_cell * 8 * FULL_HOURS
    print(f"full_skill_min={full_skill / 60:.1f}")
    wall_min = (full_cpu_s / 2 + full_skill) / 60
    print(f"full_catalog_skill_wall_min_2cores={wall_min:.1f}")
    size = sum(store_size_bytes(p) for p in stores)
    print(f"store_bytes_per_run={size / n_runs:.0f}")
    full_store_gb = size / n_runs * FULL_CONFIGS * FULL_HOURS * 3 / 1e9
    print(f"full_store_gb={full_store_gb:.2f}")
    fmb = sum(f["bytes"] for f in forcing) / len(forcing) / 1e6
    print(f"forcing_file_mb={fmb:.1f}")
    print(f"full_forcing_gb={fmb * FULL_HOURS / 1e3:.2f}")
    rss = [a["max_rss_mb"] for a in attrs] + [f["max_rss_mb"] for f in forcing] + [sk["max_rss"]]
    print(f"max_rss_mb={max(rss):.0f}")
    steady_ms = 1000 * sum(part_s)
    base_ms = baseline_seconds(cfg, hydro, ids[:2], hours[0]) * 1e3
    print(f"baseline_ms_per_run={base_ms:.1f}")
    print(f"speedup_vs_single_run_path={base_ms / steady_ms:.2f}")
    print(f"target_catalog_skill_min=30 ratio={wall_min / 30:.2f}")
    print(f"target_store_gb=2 ratio={full_store_gb / 2:.2f}")
    print(f"target_job_rss_mb=2048 ratio={max(rss) / 2048:.2f}")
    print(f"machine={machine()}")
    print(f"work_dir={work}")
    return 0


def baseline_seconds(cfg, hydro, ids, hour_id: str) -> float:
    """CPU seconds per run of the single-run path (:func:`mooredsim.catalog.jobs.simulate_run`
    + :func:`~mooredsim.catalog.jobs.summarise_run`) over ``ids`` × ``hour_id`` × the seeds,
    after one warm-up run (imports, kernel loads)."""
    from mooredsim.catalog import jobs
    from mooredsim.catalog.regenerate import find_hour, find_row

    phys = jobs.physics_config(cfg)
    acfg = jobs.store_analysis_cfg(phys["analysis"])
    sensor = jobs.sensor_config(phys)
    hour = find_hour(cfg, hour_id)
    seeds = [int(s) for s in phys["simulation"]["seeds"]]
    jobs.summarise_run(jobs.simulate_run(phys, str(hydro), find_row(cfg, ids[0]), hour, seeds[0]), acfg, sensor)
    t0 = time.process_time()
    for cid in ids:
        row = find_row(cfg, cid)
        for seed in seeds:
            jobs.summarise_run(jobs.simulate_run(phys, str(hydro), row, hour, seed), acfg, sensor)
    return (time.process_time() - t0) / (len(ids) * len(seeds))


def machine() -> str:
    """``<CPU model>, <n> cores`` of this machine."""
    import os

    model = "unknown CPU"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return f"{model}, {os.cpu_count()} cores"


def skill_seconds(stores, measured_path, analysis_cfg, n_noise: int) -> float:
    """CPU time of scoring the stores in this process (imports excluded)."""
    import xarray as xr

    from mooredsim.catalog.skill import score_stores

    measured = xr.load_dataset(measured_path)
    score_stores(stores[:1], measured, analysis_cfg, n_noise=n_noise)  # warm-up (lazy imports)
    t0 = time.process_time()
    score_stores(stores, measured, analysis_cfg, n_noise=n_noise)
    return time.process_time() - t0


def cell_seconds(stores, measured_path, analysis_cfg) -> float:
    """CPU time per (configuration, hour) of the score from loaded arrays, as the stage
    forms it: each store's configurations of one hour together
    (:func:`mooredsim.catalog.skill.score_cells`, the inner loop of ``score_stores``;
    the stores here hold 6 configurations, as the full default's)."""
    import numpy as np
    import xarray as xr

    from mooredsim.catalog.skill import SUMMARY_VARS, cut_band, score_cells
    from mooredsim.catalog.store import open_store

    fmax = float(analysis_cfg["f_max_hz"])
    meas = cut_band(xr.load_dataset(measured_path), fmax)
    n, t = 0, 0.0
    for p in stores:
        st = cut_band(open_store(p)[list(SUMMARY_VARS)].load(), fmax)
        pdf, nv, spec = (np.ascontiguousarray(st[v].values).astype(np.float64) for v in SUMMARY_VARS)
        nc = st.sizes["config"]
        for jh, h in enumerate(st["hour"].values):
            m = meas.sel(hour=h)
            q, qn, y = (np.broadcast_to(np.ascontiguousarray(m[v].values), (nc,) + m[v].shape)
                        for v in ("pdf", "n_values", "spectrum"))
            df = float(m["f"].values[1] - m["f"].values[0])
            t0 = time.process_time()
            score_cells(pdf[:, jh], nv[:, jh], spec[:, jh], q, qn, y, df)
            t += time.process_time() - t0
            n += nc
    return t / n


def warm_caches(cfg, hydro) -> None:
    """Compile the numba kernels of a catalog job once, into their on-disk caches.

    In a full run only the first jobs compile; every later job loads the kernels from
    the cache (counted in its first hour).  One 60-s run of one configuration does it,
    so that the measured jobs are such later jobs.
    """
    import copy

    from mooredsim.catalog import jobs
    from mooredsim.catalog.regenerate import find_hour, find_row

    phys = copy.deepcopy(jobs.physics_config(cfg))
    phys["simulation"].update(duration_s=600.0, ramp_s=60.0)
    phys["analysis"] = dict(phys["analysis"], segment_s=200.0)
    hour = find_hour(cfg, "E1")
    jobs.run_chunk(phys, [find_row(cfg, 0), find_row(cfg, 1)], [hour], str(hydro), seeds=[1])


def store_write_seconds(store: Path, work: Path) -> float:
    """CPU seconds of writing one job's store again (:func:`write_store`, imports excluded)."""
    import shutil

    from mooredsim.catalog.store import open_store, write_store

    ds = open_store(store).load().drop_encoding()
    out = work / "rewrite.zarr"
    write_store(ds, out)  # warm-up: zarr and codec imports
    t0 = time.process_time()
    write_store(ds, out)
    t = time.process_time() - t0
    shutil.rmtree(out)
    return t


def forcing_costs(folder: Path, hours) -> list[dict]:
    """Cost attributes of the hours' excitation files."""
    import xarray as xr

    out = []
    for h in hours:
        p = folder / f"{h}.nc"
        with xr.open_dataset(p) as ds:
            out.append({k: float(ds.attrs[k]) for k in ("cpu_startup_s", "cpu_s", "max_rss_mb")} |
                       {"bytes": p.stat().st_size})
    return out


def cfg_hours(cfg) -> list[str]:
    from mooredsim.config.hours import read_hours

    return [str(h) for h in read_hours(cfg["hours_table"])["hour_id"]]


def write_measurements(cfg, hydro, hours, folder, find_row, find_hour, physics_config, simulate_run):
    """1-h synthetic records of configuration 310 (seed 5) in the campaign format."""
    import pandas as pd

    from mooredsim.campaign import write_campaign
    from mooredsim.campaign.chain import model_record
    from mooredsim.config.hours import read_hours

    phys = physics_config(cfg)
    phys["simulation"] = dict(phys["simulation"], duration_s=3600.0)
    table = read_hours(cfg["hours_table"])
    table = table[table["hour_id"].isin(hours)].reset_index(drop=True)
    recs = {h: model_record(simulate_run(phys, str(hydro), find_row(cfg, 310), find_hour(cfg, h), 5),
                            cfg["campaign"]["sensor"]) for h in hours}
    manifest = {"format_version": 1, "ship": {"name": "Volcán del Teide"}, "berth": {"name": "Berth 3"},
                "sensor": {"position_ship_m": cfg["ship"]["sensor_ship_m"], "sampling_rate_hz": 5.0},
                "time_zone": "UTC", "provenance": "benchmark: configuration 310, seed 5"}
    write_campaign(folder, manifest, pd.DataFrame(table), recs)


if __name__ == "__main__":
    sys.exit(main())
