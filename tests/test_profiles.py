"""The default workflow profile (profiles/default/config.yaml), read by Snakemake's own parsers.

Snakemake's job-rate limiter (``--max-jobs-per-timespan``, default ``100/1s``) schedules
one extra scheduling pass per timespan after every pass that had ready jobs, each from a
new timer thread, and every finished job adds such a chain.  On the full default's
catalog stage that was most of the controller's CPU (docs/catalog.md, "Cost"), so the profile lengthens the timespan.  These tests fail if the key is
dropped, malformed for Snakemake, shortened back to a busy loop, or made so tight that
it would throttle the 2-core default run.
"""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

REPO = Path(__file__).resolve().parents[1]
PROFILE = REPO / "profiles" / "default" / "config.yaml"


@pytest.fixture(scope="module")
def profile() -> dict:
    return yaml.safe_load(PROFILE.read_text())


def test_rate_limiter_timespan_is_long_and_parsed_by_snakemake(profile):
    from snakemake.settings.types import MaxJobsPerTimespan

    assert "max-jobs-per-timespan" in profile, "profiles/default: max-jobs-per-timespan missing"
    lim = MaxJobsPerTimespan.parse_choice(str(profile["max-jobs-per-timespan"]))
    # >= 10 s: the re-scheduling passes at least 10x rarer than Snakemake's 1 s default
    assert lim.timespan >= 10.0
    # never binding: at least Snakemake's default rate of 100 jobs per second
    assert lim.max_jobs >= 100 * lim.timespan


def test_profile_keys_are_snakemake_options(profile):
    """Every key is a long option of ``snakemake`` (a typo would be ignored by no one:
    Snakemake stops on it, but only at run time)."""
    from snakemake.cli import get_argument_parser

    opts = {a.lstrip("-") for act in get_argument_parser()._actions for a in act.option_strings}
    unknown = sorted(k for k in profile if k not in opts)
    assert not unknown, f"profiles/default/config.yaml: not snakemake options: {unknown}"
