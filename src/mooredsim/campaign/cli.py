"""``mooredsim check-campaign FOLDER``: print every problem of a campaign.

Exit status 0 when the campaign can be used, 1 when there is an error or a warning that
is not accepted (a manifest ``accept`` entry with a reason accepts one warning,
``--accept-warnings`` all of them; errors are never accepted).
"""

from __future__ import annotations

import argparse

from mooredsim.campaign.check import DEFAULT_DT_S, blocking_problems, check_campaign
from mooredsim.campaign.load import DEFAULT_MAX_GAP_S, DEFAULT_MIN_DURATION_S


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``mooredsim check-campaign``; returns the exit status (0 usable, 1 not)."""
    parser = argparse.ArgumentParser(
        prog="mooredsim check-campaign",
        description="Check a measurement-campaign folder (docs/measurements.md) and list every problem. "
                    "Exit 1 on an error or on a warning that is not accepted.")
    parser.add_argument("folder", help="campaign folder holding manifest.yaml and forcing.csv")
    parser.add_argument("--dt-s", type=float, default=DEFAULT_DT_S, help="model time step, s (default %(default)s)")
    parser.add_argument("--max-gap-s", type=float, default=DEFAULT_MAX_GAP_S,
                        help="longest gap interpolated, s (default %(default)s)")
    parser.add_argument("--min-duration-s", type=float, default=DEFAULT_MIN_DURATION_S,
                        help="least gap-free data per record, s (default %(default)s)")
    parser.add_argument("--lpp-m", type=float, default=None,
                        help="ship length between perpendiculars, m, for the surge/sway bound "
                             "(default: the manifest's ship.lpp_m; none: no such bound)")
    parser.add_argument("--accept-warnings", action="store_true",
                        help="accept every warning (exit 0 when there is no error); they are still printed")
    args = parser.parse_args(argv)
    problems = check_campaign(args.folder, args.dt_s, max_gap_s=args.max_gap_s, min_duration_s=args.min_duration_s,
                              lpp_m=args.lpp_m)
    for p in problems:
        print(p)
    n_err = sum(p.severity == "error" for p in problems)
    warns = [p for p in problems if p.severity == "warning"]
    n_acc = sum(p.accepted is not None for p in warns)
    n_note = sum(p.severity == "note" for p in problems)
    blocking = blocking_problems(problems, accept_warnings=args.accept_warnings)
    verdict = "refused" if blocking else "usable"
    extra = " (--accept-warnings)" if args.accept_warnings and warns and not n_err else ""
    print(f"{args.folder}: {n_err} error(s), {len(warns)} warning(s) ({n_acc} accepted in the manifest), "
          f"{n_note} note(s): {verdict}{extra}")
    if blocking and not n_err:
        print("accept a warning with an entry {check, file, column, reason} in the manifest's 'accept' list, "
              "or all of them with --accept-warnings")
    return 1 if blocking else 0
