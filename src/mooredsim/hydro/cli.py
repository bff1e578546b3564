"""``mooredsim hydro build|check …`` — build a database from a config, or check any database file."""

from __future__ import annotations

import argparse
import sys


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="mooredsim hydro", description="build or check a hydrodynamic database")
    sub = p.add_subparsers(dest="cmd", required=True)
    b = sub.add_parser("build", help="build the database of a configuration (Capytaine sweep)")
    b.add_argument("config", help="YAML configuration (keys as in config/config.yaml)")
    b.add_argument("-o", "--output", required=True, help="netCDF file to write")
    b.add_argument("--coarse", action="store_true", help="coarse mesh and 40 frequencies (a quick look)")
    b.add_argument("--log", default=None, help="log file")
    c = sub.add_parser("check", help="check a database file (own or a user's) and list every problem")
    c.add_argument("database", help="netCDF database")
    a = p.parse_args(argv)
    if a.cmd == "build":
        import yaml

        from mooredsim.hydro.config import coarse_config
        from mooredsim.hydro.stage import build_database_file

        with open(a.config) as f:
            cfg = yaml.safe_load(f)
        build_database_file(coarse_config(cfg) if a.coarse else cfg, a.output, log_path=a.log)
        return 0
    from mooredsim.hydro.checks import check_database
    from mooredsim.hydro.database import load_database

    try:
        ds = load_database(a.database, check=False)
    except (OSError, ValueError) as err:
        print(f"{a.database}: cannot read: {err}", file=sys.stderr)
        return 1
    findings = check_database(ds)
    for f in findings:
        print(f"{a.database}: {f}")
    n_err = sum(f.level == "error" for f in findings)
    print(f"{a.database}: {n_err} error(s), {len(findings) - n_err} warning(s)")
    return 1 if n_err else 0
