"""Assemble a :class:`~mooredsim.mooring.system.MooringSystem` from the configuration.

Inputs are the study-case tables (``config/README.md``): fairleads in the ship frame
(x from midship, y from the centreline positive to port, z from the baseline),
bollards and fenders in the berth frame ``E`` (x north along the berth, y west into
the basin, z above LWL; origin on the fender face line at mid-pier), a mooring plan
(the lines present), one catalog row (diameter, pretension, load–elongation curve of
each line; hysteresis and Z offset of each fender) and the hour's sea level.

Geometry at rest (``docs/conventions.md``):

* the ship lies bow north, starboard to the pier, so the body frame ``B`` is parallel
  to ``E``; its starboard side plane ``y_B = -B/2`` touches the outermost undeflected
  fender face, ``y_E = max(face_y_m)``, so the CoG is at
  ``y_G = max(face_y_m) + B/2`` (CoG on the centreline);
* ``x_G = ship.midship_x_m + x_CoG`` (CoG position from midship);
* the ship floats at the hour's mean water level: keel at ``z = sea_level - T``, so
  ``z_G = sea_level - T + z_CoG`` (z_CoG from the baseline); bollards stay at their
  height above LWL, so a higher sea level raises the fairleads relative to them;
* a fairlead at ship-frame ``p`` is at ``p - CoG`` in ``B``.

Conversions to SI: diameters mm → m, pretension and MBL kN → N, fender rated
reaction kN → N, curves in % / fractions → m and N (fender deflection = % of the
fender height; SPC rated at 70 %, cylindrical at 50 % — ShibataFenderTeam and
Trelleborg catalogue shapes, ``config/README.md``), hysteresis % → fraction.
Line tension = ``tension_frac · MBL(diameter)`` at the tabulated strains (load–
elongation curves as fractions of the MBL, OCIMF MEG4 practice for synthetic
ropes).
"""

from __future__ import annotations

import dataclasses
from typing import Mapping, Sequence

import numpy as np
import pandas as pd

from mooredsim.config.tables import table
from mooredsim.mooring.system import MooringSystem

KN = 1.0e3  # N per kN
MM = 1.0e-3  # m per mm


def _pad_piecewise(x: np.ndarray, y: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Return the same piecewise-linear curve with ``n`` points: extra points are
    inserted at the interior of the last segment (so the curve is unchanged)."""
    k = n - len(x)
    if k <= 0:
        return x, y
    t = np.arange(1, k + 1) / (k + 1)
    xs = x[-2] + t * (x[-1] - x[-2])
    ys = y[-2] + t * (y[-1] - y[-2])
    return np.concatenate([x[:-1], xs, x[-1:]]), np.concatenate([y[:-1], ys, y[-1:]])


def _stack(curves: list[tuple[np.ndarray, np.ndarray]]) -> tuple[np.ndarray, np.ndarray]:
    n = max(len(c[0]) for c in curves)
    padded = [_pad_piecewise(x, y, n) for x, y in curves]
    return np.array([p[0] for p in padded]), np.array([p[1] for p in padded])


def _value(row: Mapping, col: str, where: str):
    try:
        v = row[col]
    except KeyError:
        raise KeyError(f"catalog row has no column {col!r} ({where})") from None
    if v is None or (not isinstance(v, str) and pd.isna(v)):
        raise ValueError(f"catalog row column {col!r} is empty ({where})")
    return v


def mbl_for_diameter(mbl_by_d: Mapping[float, float], d_mm: float, what: str = "line") -> float:
    """MBL (kN) of a rope of diameter ``d_mm`` from the ``mooring.mbl_table`` points.

    A tabulated diameter gives its value; between table points the breaking load is
    interpolated as MBL = c(d)·d² with c linear in d, since a rope's breaking load scales
    with its cross-section (the table itself is MBL ∝ d², config/README.md).  Diameters
    outside the table are refused rather than extrapolated.
    """
    d_mm = float(d_mm)
    if d_mm in mbl_by_d:
        return float(mbl_by_d[d_mm])
    ds = np.array(sorted(mbl_by_d), dtype=float)
    if not ds[0] <= d_mm <= ds[-1]:
        raise ValueError(f"{what}: diameter {d_mm} mm is outside mooring.mbl_table "
                         f"({ds[0]:g}–{ds[-1]:g} mm); add a row for it")
    c = np.array([mbl_by_d[d] / d**2 for d in ds])
    return float(np.interp(d_mm, ds, c) * d_mm**2)


def _rest_z(ship: Mapping, sea_level_m: float, cog: np.ndarray) -> float:
    """CoG height in E at rest (m): keel at ``sea_level - T``, CoG ``z_CoG`` above it."""
    return sea_level_m - float(ship["draught_m"]) + cog[2]


def _rest_lengths(cog_E: np.ndarray, fl_B: np.ndarray, bo_E: np.ndarray) -> np.ndarray:
    """Fairlead–bollard distances at rest (m; B parallel to E at rest)."""
    return np.linalg.norm(cog_E + fl_B - bo_E, axis=1)


def with_sea_level(system: MooringSystem, cfg: Mapping, sea_level_m: float,
                   cog_ship_frame: Sequence[float]) -> MooringSystem:
    """``system`` (from :func:`build_system`) moved to another hour's sea level (m above LWL).

    The sea level enters :func:`build_system` only through the CoG height at rest
    (``z_G = sea_level - T + z_CoG``; the bollards stay at their height above LWL) and
    the rest lengths that follow from it, so this is ``build_system(cfg, plan, row,
    sea_level_m, cog_ship_frame)`` for the plan and row ``system`` was built with,
    computed with the same expressions (bit-identical, tested in
    ``tests/test_layout.py``) without re-reading the tables.  The arrays that do not
    depend on the sea level are shared with ``system`` (no code mutates a system's
    arrays in place; the effects copy what they change).
    """
    cog = np.asarray(cog_ship_frame, dtype=float)
    if cog.shape != (3,) or not np.all(np.isfinite(cog)):
        raise ValueError(f"cog_ship_frame must be 3 finite numbers (value {cog_ship_frame!r})")
    sea_level_m = float(sea_level_m)
    cog_E = np.array(system.cog_rest_E, dtype=float, copy=True)
    cog_E[2] = _rest_z(cfg["ship"], sea_level_m, cog)
    meta = dict(system.meta)
    meta["sea_level_m"] = sea_level_m
    meta["line_rest_length"] = _rest_lengths(cog_E, system.line_fairlead_B, system.line_bollard_E)
    return dataclasses.replace(system, cog_rest_E=cog_E, meta=meta)


def build_system(cfg: Mapping, plan: str, catalog_row: Mapping, sea_level_m: float,
                 cog_ship_frame: Sequence[float]) -> MooringSystem:
    """The mooring system of one (plan, configuration, hour).

    Parameters
    ----------
    cfg : dict
        A validated configuration (:func:`mooredsim.config.validate_config`).
    plan : str
        A key of ``cfg["mooring"]["plans"]`` (``"a"``, ``"b"``, ``"c"``).
    catalog_row : mapping
        One row of :func:`mooredsim.catalog.design.build_catalog` (a ``pandas.Series``
        or dict): ``<line>_diameter_mm``, ``<line>_pretension_kN``, ``<line>_curve``
        for every line of the plan; ``<fender>_hysteresis_pct`` and
        ``<fender>_z_offset_m`` where present (absent → 0).
    sea_level_m : float
        Mean water level above LWL for the hour (m).
    cog_ship_frame : (3,) floats
        CoG in the ship frame: x from midship (m, forward +), y from the centreline
        (m, must be 0: the side plane of the contract is ``y_B = -B/2``), z above the
        baseline (m).

    Returns
    -------
    MooringSystem
        All SI; ``meta`` holds ``plan``, ``config_id``, ``sea_level_m``,
        ``line_roles``, ``line_rest_length`` (fairlead–bollard distance at rest, m),
        ``bollards``, ``fairleads``.
    """
    plans = cfg["mooring"]["plans"]
    if plan not in plans:
        raise KeyError(f"unknown mooring plan {plan!r} (mooring.plans has {sorted(plans)})")
    cog = np.asarray(cog_ship_frame, dtype=float)
    if cog.shape != (3,) or not np.all(np.isfinite(cog)):
        raise ValueError(f"cog_ship_frame must be 3 finite numbers (value {cog_ship_frame!r})")
    if abs(cog[1]) > 1e-6:
        raise ValueError(f"cog_ship_frame y must be 0 (CoG on the centreline), got {cog[1]} m")
    sea_level_m = float(sea_level_m)
    ship = cfg["ship"]
    half_beam = 0.5 * float(ship["beam_m"])

    lines = table(cfg, "mooring", "lines_table").set_index("line")
    fairleads = table(cfg, "ship", "fairleads_table").set_index("fairlead")
    bollards = table(cfg, "berth", "bollards_table").set_index("bollard")
    curves = table(cfg, "mooring", "curves_table")
    mbl = table(cfg, "mooring", "mbl_table")
    mbl_by_d = {float(d): float(v) for d, v in zip(mbl["diameter_mm"], mbl["mbl_kN"])}
    fenders = table(cfg, "berth", "fenders_table")
    fcurves = table(cfg, "berth", "fender_curves_table")

    # ship rest position in E
    face_y = float(fenders["face_y_m"].max())
    cog_E = np.array([
        float(ship["midship_x_m"]) + cog[0],
        face_y + half_beam,
        _rest_z(ship, sea_level_m, cog),
    ])

    names = list(plans[plan])
    unknown = [ln for ln in names if ln not in lines.index]
    if unknown:
        raise ValueError(f"mooring plan {plan!r} names unknown line(s) {unknown} "
                         f"(mooring.lines_table has {list(lines.index)})")
    fl_B, bo_E, lcurves, mbls, pre, dia = [], [], [], [], [], []
    for ln in names:
        r = lines.loc[ln]
        if r["fairlead"] not in fairleads.index:
            raise ValueError(f"line {ln}: unknown fairlead {r['fairlead']!r}")
        if r["bollard"] not in bollards.index:
            raise ValueError(f"line {ln}: unknown bollard {r['bollard']!r}")
        f = fairleads.loc[r["fairlead"]]
        fl_B.append(np.array([f["x_m"], f["y_m"], f["z_m"]], dtype=float) - cog)
        b = bollards.loc[r["bollard"]]
        bo_E.append(np.array([b["x_m"], b["y_m"], b["z_m"]], dtype=float))
        d_mm = float(_value(catalog_row, f"{ln}_diameter_mm", f"line {ln}"))
        mbl_kN = mbl_for_diameter(mbl_by_d, d_mm, f"line {ln}")
        cname = str(_value(catalog_row, f"{ln}_curve", f"line {ln}"))
        g = curves[curves["curve"] == cname]
        if g.empty:
            raise ValueError(f"line {ln}: unknown load-elongation curve {cname!r}")
        m_N = mbl_kN * KN
        lcurves.append((g["strain"].to_numpy(float), g["tension_frac"].to_numpy(float) * m_N))
        mbls.append(m_N)
        pre.append(float(_value(catalog_row, f"{ln}_pretension_kN", f"line {ln}")) * KN)
        dia.append(d_mm * MM)
    strain, tension = _stack(lcurves)
    fl_B, bo_E = np.array(fl_B), np.array(bo_E)
    rest_len = _rest_lengths(cog_E, fl_B, bo_E)

    f_names, f_types, f_pos, f_curves, f_h, f_mu = [], [], [], [], [], []
    for _, r in fenders.iterrows():
        fn = r["fender"]
        g = fcurves[fcurves["type"] == r["type"]]
        if g.empty:
            raise ValueError(f"fender {fn}: no reaction-deflection curve for type {r['type']!r}")
        dz = catalog_row.get(f"{fn}_z_offset_m", 0.0) if hasattr(catalog_row, "get") else 0.0
        h_pct = catalog_row.get(f"{fn}_hysteresis_pct", 0.0) if hasattr(catalog_row, "get") else 0.0
        f_names.append(fn)
        f_types.append(r["type"])
        f_pos.append([float(r["x_m"]), float(r["face_y_m"]), float(r["z_m"]) + float(dz)])
        f_curves.append((g["deflection_pct"].to_numpy(float) / 100.0 * float(r["height_m"]),
                         g["reaction_pct"].to_numpy(float) / 100.0 * float(r["rated_reaction_kN"]) * KN))
        f_h.append(float(h_pct) / 100.0)
        f_mu.append(float(r["friction_mu"]))
    defl, reac = _stack(f_curves)

    config_id = catalog_row.get("config_id") if hasattr(catalog_row, "get") else None
    return MooringSystem(
        cog_rest_E=cog_E,
        half_beam=half_beam,
        line_names=names,
        line_fairlead_B=fl_B,
        line_bollard_E=bo_E,
        line_strain=strain,
        line_tension=tension,
        line_mbl=np.array(mbls),
        line_pretension=np.array(pre),
        line_diameter=np.array(dia),
        fender_names=f_names,
        fender_type=f_types,
        fender_pos_E=np.array(f_pos),
        fender_deflection=defl,
        fender_reaction=reac,
        fender_hysteresis=np.array(f_h),
        fender_mu=np.array(f_mu),
        fender_v_reg=float(cfg["berth"].get("fender_v_reg_ms", 0.01)),
        meta={
            "plan": plan,
            "config_id": None if config_id is None else int(config_id),
            "sea_level_m": sea_level_m,
            "line_roles": [str(lines.loc[ln, "role"]) for ln in names],
            "line_rest_length": rest_len,
            "bollards": [str(lines.loc[ln, "bollard"]) for ln in names],
            "fairleads": [str(lines.loc[ln, "fairlead"]) for ln in names],
        },
    )
