"""Model-code versions, one per component, and their fingerprints.

Snakemake does not track ``src/``.  Each rule whose output depends on model code takes
the versions of the components it uses as its ``version`` parameter, built by
:func:`model_version` (in the rule files: ``model_version("solver", "analysis")``
from ``workflow/rules/common.smk``), so bumping one of these strings reruns exactly
the jobs whose results it changes.  Bump a version when a change alters numbers
(physics, numerics, defaults); do not bump it for refactors.

Each version has a *fingerprint*: the rounded hash of a tiny reference computation of
the component (:mod:`mooredsim.fingerprints`), stored in ``fingerprints.json`` beside
this module and checked by ``tests/test_fingerprints.py``.  After a bump, record the
new version's fingerprint with::

    python -m mooredsim.versions --record

which never overwrites the fingerprint stored for an existing version.  Manual:
docs/versions.md; the history of the versions: CHANGELOG.md.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

HYDRO = "4"
FORCING = "1"
SOLVER = "6"
ANALYSIS = "1"
CAMPAIGN = "1"
DIAGNOSIS = "7"
OPERABILITY = "1"
CALIBRATION = "1"
REPORT = "1"

#: every component, in the order its tag appears in a version string
COMPONENTS = {"hydro": HYDRO, "forcing": FORCING, "solver": SOLVER, "analysis": ANALYSIS, "campaign": CAMPAIGN,
              "diagnosis": DIAGNOSIS, "operability": OPERABILITY, "calibration": CALIBRATION, "report": REPORT}

#: what each component's version covers
SCOPE = {
    "hydro": "hull mesh, Capytaine sweep, retardation functions, A-infinity, state-space fits",
    "forcing": "spectra, dispersion, FFT wave synthesis, drift, wind, long waves",
    "solver": "Cummins integrator, radiation memory, lines, fenders, static equilibrium, effects",
    "analysis": "zero up-crossings, PDFs, Welch spectra, PIANC parameters, skill metrics",
    "campaign": "measurement format, IMU sensor model, synthetic campaign",
    "diagnosis": "residual maps, candidate signatures, detection and ranking, tie-break, calibration",
    "operability": "spectral types, motion limits, run statistics, verdicts",
    "calibration": "sub-catalog, ranking and optimum, parameter ranges, validation tables and figures",
    "report": "digest of the stage summaries",
}

FINGERPRINTS_FILE = Path(__file__).with_name("fingerprints.json")


def model_version(*components: str, **formats) -> str:
    """The version parameter of a rule using ``components`` (and stored ``formats``).

    ``model_version("hydro", "forcing", "solver", store=2)`` →
    ``"hydro3-forcing1-solver6-store2"``: the components in the order of
    :data:`COMPONENTS` (whatever order they are given in), then each format tag in the
    order given.  An unknown component raises ``KeyError`` naming the known ones.
    """
    if not components:
        raise ValueError("model_version: name at least one component")
    unknown = [c for c in components if c not in COMPONENTS]
    if unknown:
        raise KeyError(f"model_version: unknown component(s) {unknown}; known: {list(COMPONENTS)}")
    tags = [f"{c}{v}" for c, v in COMPONENTS.items() if c in components]
    tags += [f"{k}{v}" for k, v in formats.items()]
    return "-".join(tags)


def solver_chain() -> str:
    """Version string of everything a time-domain run depends on."""
    return model_version("hydro", "forcing", "solver")


# --------------------------------------------------------------------------- fingerprints

class FingerprintError(RuntimeError):
    """A stored fingerprint would be overwritten, or the file is unreadable."""


def stored_fingerprints(path=FINGERPRINTS_FILE) -> dict:
    """{component: {version: fingerprint}} from ``path`` (empty when absent)."""
    path = Path(path)
    if not path.exists():
        return {}
    try:
        data = json.loads(path.read_text())
    except json.JSONDecodeError as err:
        raise FingerprintError(f"{path}: not valid JSON ({err})") from None
    from mooredsim.fingerprints import SIG_DIGITS

    if data.get("sig_digits") != SIG_DIGITS:
        raise FingerprintError(f"{path}: key 'sig_digits' is {data.get('sig_digits')!r}, the fingerprints "
                               f"round to {SIG_DIGITS} digits (mooredsim.fingerprints.SIG_DIGITS)")
    return {c: dict(v) for c, v in data.get("components", {}).items()}


def record(components=None, *, path=FINGERPRINTS_FILE, log=print) -> dict:
    """Compute the fingerprints of ``components`` (default all) at their current versions
    and store the missing ones in ``path``.

    A fingerprint already stored for a component's current version is never replaced:
    if the new one differs, nothing is written and :class:`FingerprintError` names the
    components whose version must be bumped.  Returns {component: fingerprint}.
    """
    from mooredsim.fingerprints import SIG_DIGITS, fingerprint

    path = Path(path)
    names = list(components) if components else list(COMPONENTS)
    unknown = [c for c in names if c not in COMPONENTS]
    if unknown:
        raise KeyError(f"unknown component(s) {unknown}; known: {list(COMPONENTS)}")
    stored = stored_fingerprints(path)
    new, clash = {}, []
    for c in names:
        v = COMPONENTS[c]
        fp = fingerprint(c)
        new[c] = fp
        old = stored.get(c, {}).get(v)
        if old is None:
            log(f"{c} {v}: recorded {fp[:16]}…")
            stored.setdefault(c, {})[v] = fp
        elif old == fp:
            log(f"{c} {v}: unchanged")
        else:
            clash.append(f"{c} (version {v} is stored as {old[:16]}…, the code gives {fp[:16]}…)")
    if clash:
        raise FingerprintError(
            "refusing to overwrite the fingerprint of an existing version: " + "; ".join(clash)
            + ". The numbers of these components changed: bump their versions in src/mooredsim/versions.py "
              "(and note why in CHANGELOG.md), then run `python -m mooredsim.versions --record` again.")
    ordered = {c: dict(sorted(stored[c].items(), key=lambda kv: (len(kv[0]), kv[0])))
               for c in COMPONENTS if c in stored}
    ordered.update({c: v for c, v in stored.items() if c not in ordered})  # retired components stay
    text = json.dumps({"sig_digits": SIG_DIGITS, "components": ordered}, indent=2) + "\n"
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(text)
    tmp.replace(path)
    return new


def main(argv=None) -> int:
    import argparse

    p = argparse.ArgumentParser(prog="python -m mooredsim.versions",
                                description="Component versions and their fingerprints (docs/versions.md).")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--record", action="store_true",
                   help="store the fingerprints of the current versions that are not stored yet "
                        "(refuses to overwrite an existing version's)")
    g.add_argument("--check", action="store_true", help="compare each fingerprint with the stored one")
    p.add_argument("components", nargs="*", help=f"components (default all): {', '.join(COMPONENTS)}")
    a = p.parse_args(argv)
    if a.record:
        try:
            record(a.components or None)
        except (FingerprintError, KeyError) as err:
            print(f"error: {err}", file=sys.stderr)
            return 1
        return 0
    if a.check:
        from mooredsim.fingerprints import fingerprint

        stored, bad = stored_fingerprints(), 0
        for c in a.components or COMPONENTS:
            fp, old = fingerprint(c), stored.get(c, {}).get(COMPONENTS[c])
            state = "ok" if fp == old else ("not recorded" if old is None else "CHANGED: bump the version")
            bad += fp != old
            print(f"{c:12s} {COMPONENTS[c]:>4s}  {fp[:16]}…  {state}")
        return 1 if bad else 0
    for c, v in COMPONENTS.items():
        print(f"{c:12s} {v:>4s}  {SCOPE[c]}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
