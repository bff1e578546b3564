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
