"""The ``mooredsim`` command: ``mooredsim <command> [options]``.

Each command lives in the module of its domain as a function ``main(argv)`` with its
own argparse parser; this file only dispatches, so importing it is cheap.
"""

from __future__ import annotations

import importlib
import sys

# command -> (module, one-line help).  A command whose module is not part of this
# version is listed as unavailable rather than hidden.
COMMANDS: dict[str, tuple[str, str]] = {
    "check-config": ("mooredsim.config.cli", "validate a configuration file and list every problem"),
    "hydro": ("mooredsim.hydro.cli", "build or check a hydrodynamic database"),
    "simulate": ("mooredsim.solver.cli", "run one time-domain simulation and write its time series"),
    "check-campaign": ("mooredsim.campaign.cli", "check a measurement-campaign folder and list every problem"),
    "compare": ("mooredsim.analysis.cli", "compare model and measurements for an hour, an event or the campaign"),
    "regenerate": ("mooredsim.catalog.cli", "the full time series of one catalog run (configuration, hour, seed), exactly"),
    "diagnose": ("mooredsim.diagnosis.cli", "where the model fails, which physical effect is missing, its calibration"),
    "diagnosis-history": ("mooredsim.diagnosis.history_command",
                          "merge diagnosis ledgers (history.csv of runs) into the history across runs"),
    "add-effect": ("mooredsim.diagnosis.add_effect", "enable an effect in a config file (the one-line change)"),
}


def _usage() -> str:
    lines = ["usage: mooredsim <command> [options]", "", "commands:"]
    for name, (_, help_) in COMMANDS.items():
        lines.append(f"  {name:<16} {help_}")
    lines.append("")
    lines.append("`mooredsim <command> --help` for the options of one command.")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if not argv or argv[0] in ("-h", "--help"):
        print(_usage())
        return 0
    if argv[0] == "--version":
        from mooredsim import __version__

        print(__version__)
        return 0
    name, rest = argv[0], argv[1:]
    if name not in COMMANDS:
        print(f"mooredsim: unknown command {name!r}\n\n{_usage()}", file=sys.stderr)
        return 2
    module_name, _ = COMMANDS[name]
    try:
        module = importlib.import_module(module_name)
    except ModuleNotFoundError as err:
        if err.name == module_name:
            print(f"mooredsim: command {name!r} is not available in this version", file=sys.stderr)
            return 2
        raise
    return int(module.main(rest) or 0)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
