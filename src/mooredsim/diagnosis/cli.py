"""``mooredsim diagnose …``, ``mooredsim diagnosis-history …`` and ``mooredsim add-effect …``.

``mooredsim diagnose --config FILE [FILE …] --hydro DB.nc --campaign FOLDER --out DIR``
    runs :func:`mooredsim.diagnosis.run.diagnose_campaign` (the model is the merged
    config's ``simulation.effects``) and prints what was found; ``DIR/history.csv`` is
    the ledger of this run's model versions.
``mooredsim diagnosis-history --out HISTORY.csv [--figure H.png] LEDGER [LEDGER …]``
    merges ledgers (runs' ``history.csv``, or an accumulated history), oldest first,
    into the history across runs (:func:`mooredsim.diagnosis.history.accumulate`); only
    the files named are read, so name the existing history first to extend it.
``mooredsim add-effect NAME [--strength S] --config FILE``
    writes the one-line change that enables an effect (:mod:`config_writer`).  NAME is
    a candidate of the library (``slow_drift``, ``infragravity``, ``fender_friction``…;
    ``--strength`` sets its strength parameter, default its dose) or any registered
    effect (``--strength`` sets its ``strength`` parameter when it has one); ``--param
    KEY=VALUE`` adds further parameters (VALUE parsed as YAML).
"""

from __future__ import annotations

import argparse
import sys

import yaml


def _diagnose_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="mooredsim diagnose",
                                description="where the model fails, which effect is missing, its calibration")
    p.add_argument("--config", nargs="+", required=True, help="config file(s), later ones override earlier")
    p.add_argument("--hydro", required=True, help="hydrodynamic database (netCDF)")
    p.add_argument("--campaign", required=True, help="measurement campaign folder (docs/measurements.md)")
    p.add_argument("--out", required=True, help="output folder")
    p.add_argument("--seeds", type=int, default=None, help="number of model seeds (default 6)")
    p.add_argument("--candidates", default=None, help="comma-separated subset of the candidate library")
    p.add_argument("--no-calibrate", action="store_true", help="skip the calibration of the named effect")
    p.add_argument("--no-figures", action="store_true")
    p.add_argument("--workers", type=int, default=1,
                   help="processes for the model runs (default 1; the numbers do not depend on it)")
    return p


def main(argv=None) -> int:
    """``mooredsim diagnose``; exit 0 on success, 2 on bad input."""
    args = _diagnose_parser().parse_args(argv)
    from mooredsim.config import ConfigError, load_config

    from .run import diagnose_campaign

    try:
        cfg = load_config(*args.config)
    except ConfigError as err:
        print(f"mooredsim diagnose: invalid configuration: {err}", file=sys.stderr)
        return 2
    dcfg = dict(cfg.get("diagnosis") or {})  # the config's diagnosis section, then the options
    if args.seeds:
        dcfg["n_seeds"] = args.seeds
    if args.candidates:
        dcfg["candidates"] = [c.strip() for c in args.candidates.split(",") if c.strip()]
    if args.no_calibrate:
        dcfg["calibrate"] = False
    summary = diagnose_campaign(cfg, args.hydro, args.campaign, args.out, diagnosis_cfg=dcfg,
                                figures=not args.no_figures, workers=args.workers)
    print(summary["text"])
    return 0


def _history_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="mooredsim diagnosis-history",
        description="merge diagnosis ledgers (history.csv of runs, oldest first) into the skill history across runs",
        epilog="only the files named are read: to extend a history, name it first, e.g. "
               "mooredsim diagnosis-history --out hist.csv hist.csv results/diagnosis/history.csv")
    p.add_argument("ledgers", nargs="+", metavar="LEDGER",
                   help="ledger CSV files, oldest first (a run's history.csv or an accumulated history)")
    p.add_argument("--out", required=True, help="accumulated history CSV to write (may be one of the LEDGERs)")
    p.add_argument("--figure", default=None, help="also draw the history (PNG)")
    return p


def history_main(argv=None) -> int:
    """``mooredsim diagnosis-history``; exit 0 on success, 2 on a bad ledger."""
    args = _history_parser().parse_args(argv)
    from .history import accumulate

    try:
        hist = accumulate(args.ledgers, args.out, figure=args.figure)
    except ValueError as err:
        print(f"mooredsim diagnosis-history: {err}", file=sys.stderr)
        return 2
    print(f"{args.out}: {len(hist)} model versions from {len(args.ledgers)} ledger(s)")
    for _, r in hist.iterrows():
        print(f"  {int(r['order']):>3}  {r['joint_error']:10.4g}  {r['label']}")
    return 0


def _add_effect_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="mooredsim add-effect",
                                description="enable an effect with a one-line change of a config file")
    p.add_argument("name", help="candidate name (see the diagnosis library) or registered effect name")
    p.add_argument("--strength", type=float, default=None, help="strength parameter value")
    p.add_argument("--param", action="append", default=[], metavar="KEY=VALUE", help="extra parameter")
    p.add_argument("--config", required=True, help="YAML file to edit (created if absent)")
    p.add_argument("--user-module", action="append", default=[],
                   help="module registering user effects (simulation.user_effect_modules)")
    return p


def effect_change(name: str, strength: float | None = None, extra: dict | None = None, user_modules=()) -> tuple[str, dict]:
    """(registered effect name, parameters) that enabling ``name`` at ``strength`` means."""
    from mooredsim.effects import registry

    from . import effects as _effects  # noqa: F401  (registers fender_hysteresis)
    from .signatures import LIBRARY

    registry.load_modules(user_modules)
    if name in LIBRARY:
        c = LIBRARY[name]
        if c.effect is None:
            raise ValueError(f"candidate {name!r} is a sensor-chain change ({c.sensor}), not an effect: "
                             "set it in the sensor configuration of the diagnosis (diagnosis.sensor)")
        params = c.effect_params(strength)
        effect = c.effect
    else:
        eff = registry.get(name)
        params = {}
        if strength is not None:
            if "strength" not in (eff.schema.get("properties") or {}):
                raise ValueError(f"effect {name!r} has no 'strength' parameter; use --param KEY=VALUE "
                                 f"(parameters: {sorted((eff.schema.get('properties') or {}))})")
            params["strength"] = float(strength)
        effect = name
    params.update(extra or {})
    registry.resolve({effect: params}, user_modules)  # validates against the schema
    return effect, params


def add_effect_main(argv=None) -> int:
    """``mooredsim add-effect``; exit 0 on success, 2 on bad input."""
    args = _add_effect_parser().parse_args(argv)
    from mooredsim.effects.registry import EffectError

    from .config_writer import ConfigEditError, add_effect

    extra = {}
    for kv in args.param:
        if "=" not in kv:
            print(f"mooredsim add-effect: --param {kv!r} must be KEY=VALUE", file=sys.stderr)
            return 2
        k, v = kv.split("=", 1)
        extra[k.strip()] = yaml.safe_load(v)
    try:
        effect, params = effect_change(args.name, args.strength, extra, args.user_module)
        line = add_effect(args.config, effect, params)
    except (EffectError, ConfigEditError, ValueError) as err:
        print(f"mooredsim add-effect: {err}", file=sys.stderr)
        return 2
    print(f"{args.config}: simulation.effects.{line}")
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
