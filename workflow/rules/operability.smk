# The operability stage (paper, Sections 2.3.3 and 3.2, Figs. 9-17): every wave-agitation
# spectral type of operability.spectral_types_table (Table 5) × mooring plan
# (operability.plans) × seed (simulation.seeds), 3-h runs of the optimum configuration at
# operability.sea_level_m without wind; PIANC amplitudes and periods, % of the motion
# limits with the colour classes, line % MBL and breakage, verdicts, probability-weighted
# operability per plan.  One job per spectral type.  Method: docs/operability.md.
#
# The configuration assessed is the select stage's optimum (results/select/optimum.json)
# when the select stage can run (a campaign is present, SKILL_HAS_CAMPAIGN); otherwise
# Table 4's Opt. 1 (catalog.reference.opt1, found in the catalog by design.find_config).

from mooredsim.operability import assess as OPERABILITY_ASSESS
from mooredsim.operability import spectral_types as OPERABILITY_TYPES_MOD

OPERABILITY_PARAMS = OPERABILITY_ASSESS.workflow_params(config)
OPERABILITY_TYPES = [r["hour_id"] for r in OPERABILITY_TYPES_MOD.spectral_type_records(config)]
OPERABILITY_PLANS = list(config["operability"]["plans"])
OPERABILITY_USE_SELECT = bool(globals().get("SKILL_HAS_CAMPAIGN", False)) and "select_optimum" in {
    r.name for r in workflow.rules}
OPERABILITY_TABLES = sorted(set(CATALOG_JOBS.table_files(OPERABILITY_PARAMS)))
OPERABILITY_VERSION = model_version("hydro", "forcing", "solver", "analysis", "operability")


OPERABILITY_INPUTS = {"hydro": res("hydro", "hydrodb.nc"), "tables": OPERABILITY_TABLES}
if OPERABILITY_USE_SELECT:
    OPERABILITY_INPUTS["optimum"] = res("select", "optimum.json")


rule operability_type:
    input:
        **OPERABILITY_INPUTS,
    output:
        netcdf=res("operability", "types", "{st}.nc"),
    log:
        log_path("operability", "operability_type_{st}.log"),
    benchmark:
        log_path("operability", "operability_type_{st}.benchmark.tsv")
    params:
        cfg=OPERABILITY_PARAMS,
        version=OPERABILITY_VERSION,
    wildcard_constraints:
        st="|".join(OPERABILITY_TYPES),
    resources:
        mem_mb=1500,
        runtime=30,
    message:
        "operability: spectral type {wildcards.st} × plans {OPERABILITY_PLANS} × seeds → {output.netcdf}"
    script:
        "../../scripts/operability_type.py"


rule operability_figures:
    input:
        netcdf=res("operability", "types", "{st}.nc"),
    output:
        pattern=report(res("operability", "figures", "{st}_pattern.png"), category="Operability"),
        joint=[report(p, category="Operability")
               for p in expand(res("operability", "figures", "{{st}}_joint_{plan}.png"), plan=OPERABILITY_PLANS)],
    log:
        log_path("operability", "operability_figures_{st}.log"),
    benchmark:
        log_path("operability", "operability_figures_{st}.benchmark.tsv")
    params:
        plans=OPERABILITY_PLANS,
        version=model_version("operability"),
    wildcard_constraints:
        st="|".join(OPERABILITY_TYPES),
    resources:
        mem_mb=800,
        runtime=5,
    message:
        "operability figures of {wildcards.st}: pattern (Figs. 9-13) and joint A_ZP-T_ZZ (Figs. 15-17)"
    script:
        "../../scripts/operability_figures.py"


rule operability_table:
    input:
        types=expand(res("operability", "types", "{st}.nc"), st=OPERABILITY_TYPES),
        figures=expand(res("operability", "figures", "{st}_pattern.png"), st=OPERABILITY_TYPES)
        + expand(res("operability", "figures", "{st}_joint_{plan}.png"), st=OPERABILITY_TYPES, plan=OPERABILITY_PLANS),
    output:
        table=report(res("operability", "operability.csv"), category="Operability"),
        netcdf=res("operability", "operability.nc"),
        summary=summary("operability"),
    log:
        log_path("operability", "operability_table.log"),
    benchmark:
        log_path("operability", "operability_table.benchmark.tsv")
    params:
        version=model_version("operability"),
    resources:
        mem_mb=800,
        runtime=5,
    message:
        "operability table (types × plans), verdicts and operability per plan → {output.table}, {output.summary}"
    script:
        "../../scripts/operability_table.py"


rule operability:
    input:
        summary("operability"),


ALL_TARGETS.append(summary("operability"))
