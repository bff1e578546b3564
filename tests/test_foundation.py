"""The foundation: atomic outputs, the command dispatcher, the effect registry."""

from __future__ import annotations

import json

import pytest

from mooredsim import cli
from mooredsim.effects import registry
from mooredsim.effects.base import EffectContext, ExcitationEffect
from mooredsim.io.atomic import atomic_path, write_json


def test_atomic_file_appears_only_on_success(tmp_path):
    target = tmp_path / "out" / "a.json"
    with pytest.raises(RuntimeError):
        with atomic_path(target) as tmp:
            tmp.write_text("half")
            raise RuntimeError("interrupted")
    assert not target.exists()
    assert list(target.parent.iterdir()) == []  # no temporary left behind
    write_json({"x": 1}, target)
    assert json.loads(target.read_text()) == {"x": 1}


def test_atomic_directory_replaces_old_store_only_when_complete(tmp_path):
    target = tmp_path / "store.zarr"
    target.mkdir()
    (target / "old").write_text("old")
    with pytest.raises(ValueError):
        with atomic_path(target, directory=True) as tmp:
            tmp.mkdir()
            (tmp / "new").write_text("new")
            raise ValueError("writer died")
    assert (target / "old").exists() and not (target / "new").exists()
    with atomic_path(target, directory=True) as tmp:
        tmp.mkdir()
        (tmp / "new").write_text("new")
    assert (target / "new").exists() and not (target / "old").exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["store.zarr"]


def test_atomic_path_refuses_a_writer_that_wrote_nothing(tmp_path):
    with pytest.raises(FileNotFoundError, match="produced nothing"):
        with atomic_path(tmp_path / "x.nc"):
            pass


def test_cli_lists_commands_and_refuses_unknown(capsys):
    assert cli.main(["--help"]) == 0
    out = capsys.readouterr().out
    for name in cli.COMMANDS:
        assert name in out
    assert cli.main(["no-such-command"]) == 2
    assert "unknown command 'no-such-command'" in capsys.readouterr().err


def test_registry_names_unknown_effect_and_bad_parameter():
    eff = ExcitationEffect(
        name="_test_constant_force", version="1", description="constant surge force",
        schema={"type": "object", "properties": {"force_N": {"type": "number"}},
                "required": ["force_N"], "additionalProperties": False},
        defaults={"force_N": 1.0},
        excitation=lambda ctx, p: None,
    )
    registry.register(eff, replace=True)
    with pytest.raises(registry.EffectError, match="unknown effect 'nope'"):
        registry.resolve({"nope": {}})
    with pytest.raises(registry.EffectError, match=r"_test_constant_force\.force_N"):
        registry.resolve({"_test_constant_force": {"force_N": "big"}})
    with pytest.raises(registry.EffectError, match="_test_constant_force"):
        registry.resolve({"_test_constant_force": {"force_N": 1.0, "extra": 2}})
    [(got, params)] = registry.resolve({"_test_constant_force": None})
    assert got is eff and params == {"force_N": 1.0}
    with pytest.raises(registry.EffectError, match="cannot import 'no_such_module_xyz'"):
        registry.load_modules(["no_such_module_xyz"])


def test_effect_context_streams_are_reproducible_and_independent():
    ctx = EffectContext(hydro=None, hour={}, config={}, time=None, seed=11, hour_index=3)
    a1 = ctx.rng(1).standard_normal(5)
    a2 = ctx.rng(1).standard_normal(5)
    b = ctx.rng(2).standard_normal(5)
    other_hour = EffectContext(hydro=None, hour={}, config={}, time=None, seed=11, hour_index=4)
    assert (a1 == a2).all()
    assert not (a1 == b).any()
    assert not (a1 == other_hour.rng(1).standard_normal(5)).any()


def test_digest_collects_every_stage_summary(tmp_path):
    from mooredsim.io.digest import write_digest

    (tmp_path / "hydro.json").write_text(json.dumps({"n_panels": 1008, "natural_periods_s": {"Heave": 7.4}}))
    (tmp_path / "select.json").write_text(json.dumps({"subcatalog_size": 115, "paper": "115"}))
    d = write_digest([tmp_path / "hydro.json", tmp_path / "select.json"], tmp_path / "r.json", tmp_path / "r.md")
    assert d["hydro"]["natural_periods_s"]["Heave"] == 7.4
    md = (tmp_path / "r.md").read_text()
    assert "## hydro" in md and "| `natural_periods_s.Heave` | 7.4 |" in md and "| `subcatalog_size` | 115 |" in md
    (tmp_path / "bad.json").write_text("{")
    with pytest.raises(ValueError, match="bad.json: cannot read"):
        write_digest([tmp_path / "bad.json"], tmp_path / "r2.json", tmp_path / "r2.md")


def test_workflow_lint_is_clean_apart_from_the_conda_notice(repo_root, tmp_path):
    """`snakemake --lint`: every finding is the conda/container notice (a pip-installed
    workflow); any other lint (missing log, hard-coded path prefix, …) fails."""
    import re
    import subprocess
    import sys

    out = subprocess.run([sys.executable, "-m", "snakemake", "--lint", "-s", str(repo_root / "Snakefile"),
                          "-d", str(tmp_path), "--workflow-profile", "none"],
                         capture_output=True, text=True, timeout=300)
    text = out.stdout + out.stderr
    kinds = set(re.findall(r"^\s*\* (.+?):?$", text, flags=re.M))
    assert kinds == {"Specify a conda environment or container for each rule."}, (kinds, text[-2000:])
