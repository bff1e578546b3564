"""The hydro stage's rule split: a change of the memory fit settings, or of ship data the
panel model does not use, must not rerun the Capytaine sweep."""

from __future__ import annotations

from pathlib import Path

from conftest import dag_workdir

REPO = Path(__file__).resolve().parents[1]


def _rules():
    from snakemake.api import SnakemakeApi
    from snakemake.settings.types import OutputSettings, ResourceSettings

    with SnakemakeApi(OutputSettings(quiet=set())) as api:
        wf = api.workflow(resource_settings=ResourceSettings(cores=1), snakefile=REPO / "Snakefile",
                          workdir=dag_workdir())._workflow
        return {r.name: r for r in wf.rules}


def test_sweep_params_exclude_memory_fit_and_non_hull_ship_data():
    rules = _rules()
    sweep = dict(rules["hydro_sweep"].params.items())
    assert "retardation" not in sweep["hydro"] and "state_space" not in sweep["hydro"]
    assert "dt_s" not in sweep
    for key in ("fairleads_table", "windage", "sensor_ship_m", "midship_x_m"):
        assert key not in sweep["ship"], key
    for key in ("lpp_m", "beam_m", "draught_m", "hull", "gm_m", "radii_of_gyration_m"):
        assert key in sweep["ship"], key
    memory = dict(rules["hydro_database"].params.items())
    assert memory["state_space"]["impedance_error_max"] == 0.03 and "memory_s" in memory["retardation"]
    assert "dt_s" in memory
    assert [Path(p).name for p in rules["hydro_database"].input] == ["sweep.nc"]


def test_database_is_sweep_plus_memory(study_cfg, coarse_db):
    """build_database == add_memory(sweep): the memory step alone rebuilds the same K(t)
    and state space from the sweep's variables."""
    import numpy as np

    from mooredsim.hydro import coarse_config
    from mooredsim.hydro.database import add_memory

    cfg = coarse_config(study_cfg)
    sweep = coarse_db.drop_vars([v for v in coarse_db.data_vars if v.startswith("ss_") or v == "retardation_kernel"])
    again = add_memory(sweep, cfg)
    np.testing.assert_allclose(again["retardation_kernel"].values, coarse_db["retardation_kernel"].values, rtol=1e-12)
    np.testing.assert_array_equal(again["ss_order"].values, coarse_db["ss_order"].values)
    np.testing.assert_allclose(again["ss_impedance_error"].values, coarse_db["ss_impedance_error"].values, rtol=1e-6)
    assert float(again["ss_impedance_error"].max()) <= cfg["hydro"]["state_space"]["impedance_error_max"]

