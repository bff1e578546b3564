"""Versions that cannot drift: each component's fingerprint (the rounded hash of a tiny
reference computation, mooredsim.fingerprints) must equal the one stored for its
current version in src/mooredsim/fingerprints.json; and every rule whose output
depends on model code gets its version parameter from ``model_version``.

Would catch: a change of a component's numbers without a version bump (or a bump
without a recorded fingerprint); ``--record`` overwriting an existing version's
fingerprint; a rounding that lets a real change through or lets last-bit noise decide;
a rule file assembling a version string by hand or a model rule with no version.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest

from mooredsim import fingerprints, versions
from conftest import dag_workdir

REPO = Path(__file__).resolve().parents[1]


@pytest.mark.parametrize("component", list(versions.COMPONENTS))
def test_fingerprint_matches_the_one_stored_for_the_current_version(component):
    v = versions.COMPONENTS[component]
    stored = versions.stored_fingerprints().get(component, {}).get(v)
    assert stored is not None, (
        f"no fingerprint stored for {component} version {v}: record it with "
        f"`python -m mooredsim.versions --record {component}` (docs/versions.md)")
    got = fingerprints.fingerprint(component)
    assert got == stored, (
        f"the numbers of component {component!r} changed but its version did not "
        f"(stored {stored[:16]}…, the code gives {got[:16]}…). Bump "
        f"{component.upper()} in src/mooredsim/versions.py (now {v!r}), note the change in CHANGELOG.md, "
        f"and record the new fingerprint with `python -m mooredsim.versions --record {component}`. "
        f"If the change was a pure refactor, find out what moved the numbers instead.")


def test_every_component_has_a_computation_and_a_scope():
    assert set(fingerprints.COMPUTATIONS) == set(versions.COMPONENTS) == set(versions.SCOPE)


def test_record_adds_a_new_version_and_refuses_to_overwrite_an_existing_one(tmp_path, monkeypatch):
    path = tmp_path / "fp.json"
    fake = {"report": "a" * 64}
    monkeypatch.setattr(fingerprints, "fingerprint", lambda c: fake[c])
    versions.record(["report"], path=path, log=lambda *a: None)
    data = json.loads(path.read_text())
    assert data["components"]["report"] == {versions.REPORT: "a" * 64}
    assert data["sig_digits"] == fingerprints.SIG_DIGITS
    # the numbers change, the version does not: refused, the file untouched
    fake["report"] = "b" * 64
    before = path.read_text()
    with pytest.raises(versions.FingerprintError, match="bump"):
        versions.record(["report"], path=path, log=lambda *a: None)
    assert path.read_text() == before
    # after a bump the new version is added beside the old one
    monkeypatch.setitem(versions.COMPONENTS, "report", str(int(versions.REPORT) + 1))
    versions.record(["report"], path=path, log=lambda *a: None)
    got = json.loads(path.read_text())["components"]["report"]
    assert got == {versions.REPORT: "a" * 64, str(int(versions.REPORT) + 1): "b" * 64}


def test_rounding_ignores_last_bit_noise_and_catches_a_real_change():
    rng = np.random.default_rng(0)
    # values at the centre of their rounding step, so a noise far below the step cannot flip them
    x = (rng.integers(-10 ** 8, 10 ** 8, 500) + 0.5) / 10 ** 8
    x[0] = 1.0 + 0.5e-8  # the scale (max |x|)
    base = fingerprints.digest({"x": x})
    assert fingerprints.digest({"x": x * (1 + 1e-12 * rng.standard_normal(x.size))}) == base
    assert fingerprints.digest({"x": x + 1e-14}) == base
    y = x.copy()
    y[123] *= 1 + 1e-6  # one value moves by 1e-6 relative
    assert fingerprints.digest({"x": y}) != base
    # a value that is zero up to rounding does not decide the hash, a NaN does
    z = x.copy()
    z[5] = 1e-17
    z2 = z.copy()
    z2[5] = -3e-16
    assert fingerprints.digest({"x": z}) == fingerprints.digest({"x": z2})
    z2[5] = np.nan
    assert fingerprints.digest({"x": z}) != fingerprints.digest({"x": z2})
    # the overall scale counts: the same digits a decade apart differ
    assert fingerprints.digest({"x": 10 * x}) != base


def test_model_version_orders_components_and_rejects_unknown_ones():
    v = versions
    assert v.model_version("solver", "hydro", "forcing") == f"hydro{v.HYDRO}-forcing{v.FORCING}-solver{v.SOLVER}"
    assert v.model_version("hydro", "forcing", "solver") == v.solver_chain()
    assert v.model_version("analysis", store=2) == f"analysis{v.ANALYSIS}-store2"
    with pytest.raises(KeyError, match="slover"):
        v.model_version("slover")
    with pytest.raises(ValueError):
        v.model_version()


# Rules with a script whose output is no model number: the table of configurations read
# from the config, and the stage summaries that count and copy the numbers of their inputs.
NO_MODEL_CODE = {"catalog_table", "catalog_summary", "skill_summary"}


def _rules():
    """{rule name: body text} of every rule in workflow/rules/*.smk."""
    out = {}
    for smk in sorted((REPO / "workflow" / "rules").glob("*.smk")):
        text = smk.read_text()
        heads = list(re.finditer(r"^(\s*)rule (\w+):", text, flags=re.M))
        for i, m in enumerate(heads):
            end = heads[i + 1].start() if i + 1 < len(heads) else len(text)
            out[m.group(2)] = (smk.name, text[m.end():end])
    return out


def test_every_model_rule_takes_its_version_from_model_version():
    rules = _rules()
    assert {"select_subcatalog", "select_optimum", "validate_figures", "report_digest"} <= set(rules)
    missing = [f"{f}: {name}" for name, (f, body) in rules.items()
               if "script:" in body and name not in NO_MODEL_CODE
               and not re.search(r"version=\s*(model_version\(|[A-Z_]+_VERSION\b)", body)]
    assert not missing, f"rules without a version parameter from model_version: {missing}"
    for smk in (REPO / "workflow" / "rules").glob("*.smk"):
        text = smk.read_text()
        assert "VERSIONS." not in text or smk.name == "common.smk", f"{smk.name}: version assembled by hand"
        for m in re.finditer(r"^([A-Z_]+_VERSION) = (.*)$", text, flags=re.M):
            assert m.group(2).startswith("model_version("), f"{smk.name}: {m.group(1)} not from model_version"


def _static_params(monkeypatch, bump=None):
    """{rule: static params} of the quick-case workflow, with component ``bump`` one version on."""
    from snakemake.api import SnakemakeApi
    from snakemake.settings.types import ConfigSettings, OutputSettings, ResourceSettings

    if bump:
        monkeypatch.setitem(versions.COMPONENTS, bump, versions.COMPONENTS[bump] + "1")
    with SnakemakeApi(OutputSettings(quiet=set())) as api:
        wf = api.workflow(resource_settings=ResourceSettings(cores=1), snakefile=REPO / "Snakefile", workdir=dag_workdir(),
                          config_settings=ConfigSettings(configfiles=[REPO / "config" / "config.yaml",
                                                                      REPO / "config" / "quick.yaml"]))._workflow
        return {r.name: {k: v for k, v in r.params.items() if not callable(v)} for r in wf.rules}


def test_a_version_bump_reruns_the_rules_of_that_component_only(monkeypatch):
    base = _static_params(monkeypatch)
    changed = {}
    for comp in ("calibration", "report", "analysis", "hydro"):
        with monkeypatch.context() as m:
            new = _static_params(m, comp)
        changed[comp] = {r for r in base if base[r] != new.get(r)}
    select = {"select_subcatalog", "select_optimum", "select_fig6", "select_summary", "validate_figures"}
    assert select <= changed["calibration"] <= select | {"truth_recovery"}, changed["calibration"]
    assert changed["report"] == {"report_digest"}
    assert {"catalog_job", "skill_measured", "skill_tables", "validate_scores", "operability_type",
            "diagnose_run"} <= changed["analysis"], changed["analysis"]
    assert not changed["analysis"] & ({"hydro_sweep", "catalog_forcing", "campaign_synthesize"} | select)
    assert {"hydro_sweep", "hydro_database", "catalog_forcing", "catalog_job", "campaign_synthesize",
            "diagnose_run"} <= changed["hydro"]
    assert not changed["hydro"] & ({"skill_tables", "report_digest"} | select), changed["hydro"]
