"""Reruns as users expect: a model change reruns the jobs that run the model, nothing else."""

from __future__ import annotations

from pathlib import Path

from conftest import dag_workdir

REPO = Path(__file__).resolve().parents[1]


def _static_params(configfiles):
    """{rule: static params} of the workflow loaded with these config files."""
    from snakemake.api import SnakemakeApi
    from snakemake.settings.types import ConfigSettings, OutputSettings, ResourceSettings

    with SnakemakeApi(OutputSettings(quiet=set())) as api:
        wf = api.workflow(resource_settings=ResourceSettings(cores=1), snakefile=REPO / "Snakefile",
                          workdir=dag_workdir(), config_settings=ConfigSettings(configfiles=[Path(c) for c in configfiles]))._workflow
        return {r.name: {k: v for k, v in r.params.items() if not callable(v)} for r in wf.rules}


def test_adding_an_effect_changes_the_params_of_the_solver_rules_only(tmp_path):
    """`mooredsim add-effect` (one line under simulation.effects) must rerun what runs the
    model — catalog, scenarios, diagnosis, operability — and not the panel model, the
    memory fit or the synthetic campaign (whose truth has its own effects)."""
    from mooredsim.diagnosis.config_writer import add_effect

    overlay = tmp_path / "with_effect.yaml"
    overlay.write_text((REPO / "config" / "quick.yaml").read_text())
    add_effect(overlay, "bound_long_waves", {"strength": 2.0})
    base = _static_params([REPO / "config" / "config.yaml", REPO / "config" / "quick.yaml"])
    new = _static_params([REPO / "config" / "config.yaml", overlay])
    changed = {r for r in base if base[r] != new.get(r)}
    assert {"catalog_job", "diagnose_run", "operability_type", "validate_scenarios", "campaign_summary"} <= changed, changed
    assert not changed & {"hydro_sweep", "hydro_database", "campaign_synthesize", "skill_measured"}, changed


def test_the_shared_excitation_reruns_on_forcing_physics_only(tmp_path):
    """The per-hour excitation (rule catalog_forcing) is the solver's input shared by
    every catalog job: a simulation setting changes its params (and the jobs'); an
    analysis setting, a mooring setting or a catalog row does not (reference: the
    effects contract — excitation does not depend on the mooring)."""
    import yaml

    quick = (REPO / "config" / "quick.yaml").read_text()
    cfg = yaml.safe_load((REPO / "config" / "config.yaml").read_text())

    def overlay(name, extra):
        data = yaml.safe_load(quick)
        for k, v in extra.items():
            data[k] = {**data.get(k, {}), **v} if isinstance(v, dict) else v
        p = tmp_path / f"{name}.yaml"
        p.write_text(yaml.safe_dump(data, sort_keys=False))
        return p

    factors = cfg["catalog"]["factors"]
    z = next(f for f in factors if f["name"] == "z_hanging")
    z["levels"][next(iter(z["levels"]))] = {"F01": -0.4, "F04": -0.5}
    base = _static_params([REPO / "config" / "config.yaml", REPO / "config" / "quick.yaml"])
    cases = {
        "analysis": ({"analysis": {"segment_s": 100.0, "f_max_hz": 0.3}}, False),
        "row": ({"catalog": {"factors": factors}}, False),
        "mooring": ({"mooring": {"plans": {**cfg["mooring"]["plans"], "a": ["L1", "L2", "L3", "L4", "L5", "L6"]}}},
                    False),
        "simulation": ({"simulation": {"ramp_s": 50.0}}, True),
    }
    for name, (extra, reruns) in cases.items():
        new = _static_params([REPO / "config" / "config.yaml", overlay(name, extra)])
        assert (new["catalog_forcing"] != base["catalog_forcing"]) == reruns, name
        if name in ("mooring", "simulation"):  # the catalog jobs do rerun (not vacuous)
            assert new["catalog_job"] != base["catalog_job"], name


# -- what a change reruns: README's table against Snakemake's own dry run ------------------

import os  # noqa: E402
import re  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402

import pytest  # noqa: E402
import yaml  # noqa: E402

#: docs/workflow.md heading of the table of what a change reruns
RERUN_TABLE_HEADING = "## What a change reruns"


def _snakemake(workdir, *args, overlays=()):
    """Snakemake on config.yaml + quick.yaml (+ overlays), in ``workdir``."""
    cmd = [sys.executable, "-m", "snakemake", *args, "--cores", "1", "-s", str(REPO / "Snakefile"), "-d", str(workdir),
           "--workflow-profile", "none", "--configfile", str(REPO / "config" / "config.yaml"),
           str(REPO / "config" / "quick.yaml"), *map(str, overlays)]
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(REPO / "src"), os.environ.get("PYTHONPATH", "")])}
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=300, env=env)
    assert proc.returncode == 0, f"{' '.join(cmd)}\n{proc.stdout[-2000:]}\n{proc.stderr[-3000:]}"
    return proc.stdout + proc.stderr


def _job_stats(text: str) -> dict[str, int]:
    """{rule: jobs} of a dry run's "Job stats" table ({} when nothing is to be done)."""
    m = re.search(r"Job stats:\n(.*?)\n\n", text, re.S)
    if not m:
        assert "Nothing to be done" in text, text[-3000:]
        return {}
    rows = [line.split() for line in m.group(1).splitlines()[2:] if line.strip()]
    return {r[0]: int(r[1]) for r in rows if r[0] not in ("total", "all")}


@pytest.fixture(scope="module")
def finished_quick_run(tmp_path_factory):
    """A working directory where the quick DAG looks finished: every output exists and
    Snakemake's metadata (params, inputs, code) is recorded by ``--touch --forceall``,
    as after a real run, in seconds instead of minutes."""
    wd = tmp_path_factory.mktemp("quick-done")
    summary = _snakemake(wd, "--summary")
    for line in summary.splitlines()[1:]:
        path = line.split("\t")[0]
        if not path.startswith("results_quick/"):
            continue
        p = wd / path
        if p.suffix == ".zarr" or p.name == "synthetic":  # directory() outputs
            p.mkdir(parents=True, exist_ok=True)
        else:
            p.parent.mkdir(parents=True, exist_ok=True)
            p.touch()
    _snakemake(wd, "--touch", "--forceall")
    assert _job_stats(_snakemake(wd, "-n")) == {}  # the DAG is up to date
    return wd


def readme_rerun_table() -> list[tuple[str, dict, dict[str, int]]]:
    """(change, overlay, {rule: jobs}) of each row of README's table; ``…select`` in a
    cell stands for the rules listed under the table."""
    text = (REPO / "docs" / "workflow.md").read_text()
    section = text.split(RERUN_TABLE_HEADING, 1)[1].split("\n#", 1)[0]
    group = re.search(r"`…select` = (.*?)\.\n", section, re.S).group(1)
    select = _rules_cell(group)
    rows = []
    for line in section.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")] if line.startswith("|") else []
        if len(cells) != 3 or cells[0] in ("change", "") or set(cells[0]) <= {"-"}:
            continue
        overlay = yaml.safe_load(cells[1].strip("`"))
        jobs = _rules_cell(cells[2].replace("`…select`", ""))
        if "`…select`" in cells[2]:
            jobs.update(select)
        rows.append((cells[0], overlay, jobs))
    return rows


def _rules_cell(cell: str) -> dict[str, int]:
    """``rule`` or ``rule`` ×N names, comma-separated → {rule: jobs}."""
    out = {}
    for name, n in re.findall(r"`([a-z_0-9]+)`(?:\s*×\s*(\d+))?", cell):
        out[name] = int(n) if n else 1
    return out


def test_readme_rerun_table_has_the_documented_changes():
    rows = readme_rerun_table()
    names = [r[0] for r in rows]
    assert len(rows) >= 8, names
    assert any("bin width" in n for n in names), names


@pytest.mark.parametrize("change,overlay,expected", readme_rerun_table(), ids=lambda v: v if isinstance(v, str) else "")
def test_each_documented_change_reruns_exactly_the_jobs_the_readme_lists(finished_quick_run, tmp_path, change,
                                                                        overlay, expected):
    """Apply the README row's overlay on the finished quick DAG and ask Snakemake (dry
    run, every rerun trigger) which jobs it would run: exactly the row's list."""
    p = tmp_path / "change.yaml"
    p.write_text(yaml.safe_dump(overlay, sort_keys=False))
    got = _job_stats(_snakemake(finished_quick_run, "-n", overlays=[p]))
    assert got == expected, (change, {"missing from README": sorted(set(got) - set(expected)),
                                      "listed but not rerun": sorted(set(expected) - set(got)),
                                      "counts": {k: (got.get(k), expected.get(k)) for k in set(got) | set(expected)
                                                 if got.get(k) != expected.get(k)}})
