"""The skill history: the joint error after each model version, with the noise floor.

A *model version* is the set of enabled effects and their parameters (plus the sensor
chain and the model code versions of :mod:`mooredsim.versions`).  Its id is a short hash
of that, so the same model gives the same id on every run.

Two tables, with the same columns:

* the **run ledger** (:func:`run_ledger`): the versions one diagnosis run evaluated —
  ``baseline``, ``+ <effect>`` at the dose, each calibration evaluation, ``+ <effect>
  calibrated``, the tie-break's other calibrated candidates — in that order.  It is an
  output of the run (``history.csv``) and depends on that run's inputs only: no earlier
  file is read.
* the **accumulated history** (:func:`merge_ledgers`, ``mooredsim diagnosis-history``): run
  ledgers (or earlier accumulated histories) merged in the order given, so that the
  history grows as a user adds effects (``mooredsim add-effect``) and reruns.  It is
  built only by that explicit command, from the files named on its command line.

Within a table a ``model_id`` appears once: a later entry of the same model version (a
rerun, or the calibrated model equal to its best evaluation) replaces the row in place,
keeping its ``order``; a new version is appended.

Columns (:data:`COLUMNS`): ``order`` (position in the history, from 0), ``label``,
``model_id``, ``effects`` (JSON of ``simulation.effects`` of that version),
``joint_error`` (mean z² of the features, noise-floor units: 1 is the floor),
``noise_floor`` (mean z² of the null residuals, ≈ 1), ``joint_bha`` and
``joint_bha_floor`` (the paper's joint Bhattacharyya coefficient and its seed-to-seed
floor; the baseline row only, blank elsewhere), ``nrmse_joint`` (blank unless computed),
``timestamp`` (UTC ISO 8601, when the entry was computed).
"""

from __future__ import annotations

import hashlib
import json
from datetime import datetime, timezone
from pathlib import Path

import numpy as np
import pandas as pd

from mooredsim import versions
from mooredsim.io.atomic import write_csv

COLUMNS = ("order", "label", "model_id", "effects", "joint_error", "noise_floor",
           "joint_bha", "joint_bha_floor", "nrmse_joint", "timestamp")

#: columns that must hold a finite number in every row of a ledger file
_REQUIRED_NUMBERS = ("order", "joint_error", "noise_floor")


def model_id(effects_cfg: dict, extra: dict | None = None) -> str:
    """Short stable id of a model version: sha1 of the effects, sensor and code versions."""
    payload = {"effects": effects_cfg or {}, "extra": extra or {}, "solver": versions.solver_chain()}
    return hashlib.sha1(json.dumps(payload, sort_keys=True, default=str).encode()).hexdigest()[:10]


def utc_now() -> str:
    """The current UTC time, ISO 8601 to the second (the ``timestamp`` column)."""
    return datetime.now(timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")


def entry(label: str, effects_cfg: dict, joint_error: float, noise_floor: float, *, extra: dict | None = None,
          joint_bha: float | None = None, joint_bha_floor: float | None = None,
          nrmse_joint: float | None = None) -> dict:
    """One history row (``order`` is assigned by :func:`run_ledger`)."""
    return {
        "label": label, "model_id": model_id(effects_cfg, extra),
        "effects": json.dumps(effects_cfg or {}, sort_keys=True),
        "joint_error": float(joint_error), "noise_floor": float(noise_floor),
        "joint_bha": joint_bha, "joint_bha_floor": joint_bha_floor, "nrmse_joint": nrmse_joint,
        "timestamp": utc_now(),
    }


def _merge_rows(rows: list[dict], entries) -> list[dict]:
    """``rows`` (a history, ``order`` set) with ``entries`` merged in (see module doc)."""
    rows = [dict(r) for r in rows]
    index = {r["model_id"]: i for i, r in enumerate(rows)}
    for e in entries:
        e = {k: e.get(k) for k in COLUMNS if k != "order"}
        if e["model_id"] in index:
            i = index[e["model_id"]]
            e["order"] = rows[i]["order"]
            rows[i] = e
        else:
            e["order"] = (max(int(r["order"]) for r in rows) + 1) if rows else 0
            index[e["model_id"]] = len(rows)
            rows.append(e)
    return rows


def _frame(rows: list[dict]) -> pd.DataFrame:
    df = pd.DataFrame(rows, columns=list(COLUMNS))
    if len(df):
        df = df.sort_values("order", kind="stable").reset_index(drop=True)
    df["order"] = df["order"].astype(int)
    return df


def run_ledger(entries: list[dict]) -> pd.DataFrame:
    """The ledger of one run: its entries in order, one row per model version."""
    return _frame(_merge_rows([], entries))


def merge_ledgers(ledgers) -> pd.DataFrame:
    """The accumulated history of ``ledgers`` (DataFrames with :data:`COLUMNS`, oldest
    first): each one's rows, in its own order, merged into the history of the previous
    ones (a known ``model_id`` replaces its row in place, a new one is appended)."""
    rows: list[dict] = []
    for df in ledgers:
        rows = _merge_rows(rows, df.sort_values("order", kind="stable").to_dict(orient="records"))
    return _frame(rows)


def read_ledger(path) -> pd.DataFrame:
    """A ledger file (a run's ``history.csv`` or an accumulated history) as a DataFrame.

    A missing file, a missing column, a blank or non-numeric ``order`` / ``joint_error``
    / ``noise_floor``, a blank ``model_id`` or a ``model_id`` repeated is a ValueError
    naming the file (and the row, counted from 1 after the header)."""
    p = Path(path)
    if not p.is_file():
        raise ValueError(f"history ledger {p}: no such file")
    df = pd.read_csv(p, dtype={"model_id": str, "label": str, "effects": str, "timestamp": str},
                     keep_default_na=False, na_values={c: [""] for c in COLUMNS})
    missing = [c for c in COLUMNS if c not in df.columns]
    if missing:
        raise ValueError(f"history ledger {p}: missing column(s) {missing}; a ledger has {list(COLUMNS)}")
    df = df[list(COLUMNS)].copy()
    for c in _REQUIRED_NUMBERS + ("joint_bha", "joint_bha_floor", "nrmse_joint"):
        num = pd.to_numeric(df[c], errors="coerce")
        bad = df[c].notna() & num.isna()
        if c in _REQUIRED_NUMBERS:
            bad |= ~np.isfinite(num.to_numpy(dtype=float))
        if bad.any():
            i = int(np.flatnonzero(bad.to_numpy())[0])
            raise ValueError(f"history ledger {p}, row {i + 1}: column {c!r} must be a number, "
                             f"got {df[c].iloc[i]!r}")
        df[c] = num
    blank = df["model_id"].isna() | (df["model_id"].astype(str).str.strip() == "")
    if blank.any():
        raise ValueError(f"history ledger {p}, row {int(np.flatnonzero(blank.to_numpy())[0]) + 1}: blank model_id")
    dup = df["model_id"].duplicated()
    if dup.any():
        i = int(np.flatnonzero(dup.to_numpy())[0])
        raise ValueError(f"history ledger {p}, row {i + 1}: model_id {df['model_id'].iloc[i]!r} repeated "
                         "(a ledger holds one row per model version)")
    if (df["order"] != df["order"].round()).any() or (df["order"] < 0).any():
        raise ValueError(f"history ledger {p}: column 'order' must hold integers >= 0")
    df["order"] = df["order"].astype(int)
    return df


def accumulate(ledger_paths, out_path, *, figure=None) -> pd.DataFrame:
    """``mooredsim diagnosis-history``: merge the ledger files ``ledger_paths`` (oldest
    first) into the accumulated history, written atomically to ``out_path`` (and its
    figure to ``figure``).  Nothing but the named files is read: to extend a history,
    name it first (``out_path`` may be one of the inputs)."""
    if not ledger_paths:
        raise ValueError("diagnosis-history: name at least one ledger file")
    frames = [read_ledger(p) for p in ledger_paths]  # every input read before anything is written
    hist = merge_ledgers(frames)
    write_csv(hist, out_path)
    if figure:
        from mooredsim.plots import diagnosis as P

        P.plot_history(hist, figure)
    return hist
