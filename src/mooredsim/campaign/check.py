"""Check a measurement-campaign folder without loading it for use.

:func:`check_campaign` runs every validation of :func:`mooredsim.campaign.load.load_campaign`
(the same code path, :func:`~mooredsim.campaign.load.scan_campaign`) and returns the
problems instead of raising: errors first, then warnings, then notes.
:func:`blocking_problems` is the rule of ``mooredsim check-campaign`` and of the
workflow's configuration check: every error, and every warning not accepted.
"""

from __future__ import annotations

from mooredsim.campaign.format import Problem
from mooredsim.campaign.load import DEFAULT_MAX_GAP_S, DEFAULT_MIN_DURATION_S, scan_campaign

#: model time step used when none is given, s (config ``simulation.dt_s``, paper Section 2.3.1)
DEFAULT_DT_S = 0.2

_ORDER = {"error": 0, "warning": 1, "note": 2}


def check_campaign(folder, dt_s: float = DEFAULT_DT_S, *, max_gap_s: float = DEFAULT_MAX_GAP_S,
                   min_duration_s: float = DEFAULT_MIN_DURATION_S, lpp_m: float | None = None,
                   resample: bool = True) -> list[Problem]:
    """Every problem of the campaign in ``folder``: errors, warnings, notes, each in file order.

    ``dt_s`` (s) is the model step the records would be resampled to; ``max_gap_s``,
    ``min_duration_s`` (s), ``lpp_m`` (m) and ``resample`` as in
    :func:`~mooredsim.campaign.load.scan_campaign` (``resample=False`` checks the same
    and is faster).
    """
    problems = scan_campaign(folder, dt_s, max_gap_s=max_gap_s, min_duration_s=min_duration_s,
                             lpp_m=lpp_m, resample=resample).problems
    return sorted(problems, key=lambda p: _ORDER[p.severity])


def blocking_problems(problems, *, accept_warnings: bool = False) -> list[Problem]:
    """The problems that stop a run: every error, and every warning that is not accepted
    (by a manifest ``accept`` entry, or all of them with ``accept_warnings``)."""
    return [p for p in problems
            if p.severity == "error" or (p.severity == "warning" and p.accepted is None and not accept_warnings)]
