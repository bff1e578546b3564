"""Every file a rule reads is one of its declared inputs.

A file handed to a script through ``params`` is invisible to Snakemake: it neither
orders the jobs nor reruns them when it changes, and a rerun's result then depends on
what that file held before.  The check runs on the job DAG of the quick configuration
(every job of ``all``, input functions and callable params evaluated): each string in a
job's params that names a file or folder — under the results directory, or any existing
path — must be one of the job's inputs; the output folder of a job (a param naming the
folder its outputs are in) is the one allowed exception.  The diagnose rule's outputs
are the files the library writes (``mooredsim.diagnosis.run.OUTPUT_FILES`` and
``FIGURE_FILES``; the library side: tests/test_diagnosis_loop.py).
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from conftest import dag_workdir

REPO = Path(__file__).resolve().parents[1]
CONFIGS = [REPO / "config" / "config.yaml", REPO / "config" / "quick.yaml"]


def _strings(value):
    if isinstance(value, str):
        yield value
    elif isinstance(value, dict):
        for v in value.values():
            yield from _strings(v)
    elif isinstance(value, (list, tuple, set)):
        for v in value:
            yield from _strings(v)


@pytest.fixture(scope="module")
def dag_jobs():
    """(rule, wildcards, params, inputs, outputs, results dir, workdir) of every job of
    ``all`` under the quick configuration (the DAG is built as by ``snakemake -n
    --forceall``; nothing is run)."""
    from snakemake.api import SnakemakeApi
    from snakemake.settings.types import ConfigSettings, DAGSettings, OutputSettings, ResourceSettings

    wd = dag_workdir()
    cwd = os.getcwd()
    try:
        with SnakemakeApi(OutputSettings(quiet=set())) as api:
            wfa = api.workflow(resource_settings=ResourceSettings(cores=1), snakefile=REPO / "Snakefile",
                               workdir=wd, config_settings=ConfigSettings(configfiles=CONFIGS))
            wfa.dag(DAGSettings(targets={"all"}, forceall=True))
            wf = wfa._workflow
            wf._prepare_dag(forceall=True, ignore_incomplete=True, lock_warn_only=True, nolock=True)
            wf._build_dag()
            results = str(wf.globals["RESULTS"])
            jobs = [(job.rule.name, dict(job.wildcards), dict(job.params.items()),
                     {os.path.normpath(str(f)) for f in job.input},
                     {os.path.normpath(str(f)) for f in job.output}) for job in wf.dag.jobs]
    finally:
        os.chdir(cwd)
    return {"jobs": jobs, "results": os.path.normpath(results), "workdir": Path(wd)}


def _names_a_path(s: str, results: str, workdir: Path) -> bool:
    if os.sep not in s and not s.startswith(results):
        return False
    p = os.path.normpath(s)
    return (p == results or p.startswith(results + os.sep) or os.path.exists(p)
            or os.path.exists(workdir / p))


def undeclared_reads(dag) -> list[tuple[str, dict, str, str]]:
    """(rule, wildcards, param, path) of every param naming a file that is not an input."""
    bad = []
    for rule, wc, params, inputs, outputs in dag["jobs"]:
        out_dirs = {os.path.dirname(o) for o in outputs}
        for key, value in params.items():
            for s in _strings(value):
                if not _names_a_path(s, dag["results"], dag["workdir"]):
                    continue
                p = os.path.normpath(s)
                if p not in inputs and p not in out_dirs:
                    bad.append((rule, wc, key, s))
    return bad


def test_no_rule_reads_a_file_it_does_not_declare(dag_jobs):
    """No job's params name a file that is not among its inputs (the diagnosis ledger
    `results/diagnosis_history/ledger.csv`, read and appended through a param, was one)."""
    assert undeclared_reads(dag_jobs) == []


def test_the_check_sees_the_paths_in_params(dag_jobs):
    """Not vacuous: the config tables that the model slices carry in their params
    (`*_table` keys) are recognised as paths — and are declared inputs — in the rules
    that run the model, and a results path added to a job's params is reported."""
    seen = {}
    for rule, _, params, inputs, outputs in dag_jobs["jobs"]:
        paths = {os.path.normpath(s) for v in params.values() for s in _strings(v)
                 if _names_a_path(s, dag_jobs["results"], dag_jobs["workdir"])}
        paths -= {os.path.dirname(o) for o in outputs}
        if paths:
            seen[rule] = paths <= inputs
    assert {"catalog_job", "diagnose_run", "operability_type", "validate_scenarios", "campaign_synthesize"} <= set(seen)
    assert all(seen.values()), seen
    rule, wc, params, inputs, outputs = next(j for j in dag_jobs["jobs"] if j[0] == "diagnose_run")
    stale = os.path.join(dag_jobs["results"], "diagnosis_history", "ledger.csv")
    planted = {**dag_jobs, "jobs": [(rule, wc, {**params, "ledger": stale}, inputs, outputs)]}
    assert undeclared_reads(planted) == [(rule, wc, "ledger", stale)]


def test_the_diagnose_rule_declares_every_file_the_library_writes(dag_jobs):
    """diagnose_run's outputs in the diagnosis folder are exactly the files
    write_diagnosis writes there, and its params hold no path but that folder."""
    from mooredsim.diagnosis import run as DR

    rule, _, params, inputs, outputs = next(j for j in dag_jobs["jobs"] if j[0] == "diagnose_run")
    folder = os.path.normpath(params["outdir"])
    assert folder == os.path.join(dag_jobs["results"], "diagnosis")
    assert sorted(os.path.basename(o) for o in outputs if os.path.dirname(o) == folder) == \
        sorted(DR.OUTPUT_FILES + DR.FIGURE_FILES)
    assert not any(o.startswith(os.path.join(dag_jobs["results"], "diagnosis_history")) for o in outputs | inputs)
