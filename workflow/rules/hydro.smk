# The hydro stage: one Capytaine sweep → results/hydro/hydrodb.nc, Fig. 14, summary.
# Method and checks: docs/hydro.md; file format: docs/hydro-database.md.


# The hull and mass properties the panel model needs (not the fairleads, windage, sensor…:
# editing those must not rerun Capytaine).
HYDRO_SHIP = {k: v for k, v in config["ship"].items()
              if k in ("name", "loa_m", "lpp_m", "beam_m", "depth_m", "design_draught_m", "draught_m", "hull",
                       "gm_m", "radii_of_gyration_m")}
HYDRO_SWEEP = {k: v for k, v in config["hydro"].items() if k not in ("retardation", "state_space")}
if not HYDRO_SWEEP.get("caissons", {}).get("enabled"):
    HYDRO_SWEEP.pop("caissons", None)   # its settings do not change an open-water or image-wall sweep
# With the caissons in the panel model the sweep also depends on the caisson and fender
# tables and the ship's position along the berth (passed as values: editing them reruns it).
HYDRO_BERTH = {"depth_lwl_m": config["berth"]["depth_lwl_m"]}
if config["hydro"].get("caissons", {}).get("enabled"):
    from mooredsim.hydro.berth import berth_geometry

    HYDRO_BERTH.update(berth_geometry(config))


rule hydro_sweep:
    output:
        sweep=res("hydro", "sweep.nc"),
    log:
        log_path("hydro", "hydro_sweep.log"),
    benchmark:
        log_path("hydro", "hydro_sweep.benchmark.tsv")
    params:
        ship=HYDRO_SHIP,
        berth=HYDRO_BERTH,
        hydro=HYDRO_SWEEP,
        constants=config["constants"],
        version=model_version("hydro"),
    # Capytaine's OpenMP threads (matrix assembly); the numbers do not depend on them and
    # BLAS runs on one thread whatever this value (docs/hydro.md, "Determinism")
    threads: 2
    resources:
        # caissons: dense 3,000-3,500-panel matrices (S, K, the system and its LU, complex)
        mem_mb=4000 if HYDRO_BERTH.get("caissons") else 1500,
        runtime=300 if HYDRO_BERTH.get("caissons") else 60,
    message:
        "Capytaine frequency-direction sweep of the hull → {output.sweep}"
    script:
        "../../scripts/hydro_sweep.py"


rule hydro_database:
    input:
        sweep=res("hydro", "sweep.nc"),
    output:
        database=res("hydro", "hydrodb.nc"),
    log:
        log_path("hydro", "hydro_database.log"),
    benchmark:
        log_path("hydro", "hydro_database.benchmark.tsv")
    params:
        retardation=config["hydro"]["retardation"],
        state_space=config["hydro"]["state_space"],
        dt_s=config["simulation"]["dt_s"],
        version=model_version("hydro"),
    resources:
        mem_mb=1000,
        runtime=20,
    message:
        "retardation functions and state-space fits → {output.database}"
    script:
        "../../scripts/hydro_build.py"


rule hydro_rao_figure:
    input:
        database=res("hydro", "hydrodb.nc"),
    output:
        figure=report(res("hydro", "fig14_rao_maps.png"), category="Hydrodynamics"),
    log:
        log_path("hydro", "hydro_rao_figure.log"),
    params:
        orientation_deg=config["berth"]["orientation_deg"],
        version=model_version("hydro"),
    message:
        "Fig. 14 RAO maps → {output.figure}"
    script:
        "../../scripts/hydro_rao_figure.py"


rule hydro_summary:
    input:
        database=res("hydro", "hydrodb.nc"),
    output:
        summary=summary("hydro"),
    log:
        log_path("hydro", "hydro_summary.log"),
    params:
        version=model_version("hydro"),
    message:
        "hydro stage summary → {output.summary}"
    script:
        "../../scripts/hydro_summary.py"


rule hydro:
    input:
        res("hydro", "hydrodb.nc"),
        res("hydro", "fig14_rao_maps.png"),
        summary("hydro"),


ALL_TARGETS.append(summary("hydro"))
ALL_TARGETS.append(res("hydro", "fig14_rao_maps.png"))
