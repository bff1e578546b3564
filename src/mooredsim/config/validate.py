"""Validation of a mooredsim configuration: structure (JSON Schema) and meaning.

:func:`validate_config` checks the structure, types and unknown keys of the merged
configuration against ``schema.yaml`` (JSON Schema draft 2020-12,
``additionalProperties: false`` everywhere) after refusing every NaN or infinite
number (YAML ``.nan``/``.inf``), fills the schema's defaults, resolves every
table/file path against the workflow directory, and then checks what a schema
cannot: every numeric cell of every table a finite number (:func:`cell_problems`),
cross references between the tables (a line on a bollard or fairlead that does not
exist, a plan naming an unknown line), the physical plausibility of the geometry
(fairleads and IMU aboard, bollards on their caisson's deck, fenders in front of their
wall), the curves, every catalog line able to reach its bollard below its MBL, the
catalog multiplying out to its ``size``, the contents of the hourly forcing table, the
time step (database frequency, integrator stability from
:func:`natural_frequency_bound`, memory), the ship's hydrostatic consistency.  All
problems are collected and raised together in one :class:`ConfigError`, each naming
its key path (or table, row, column, file and line) and the value; every criterion is
stated in ``config/README.md``.
"""

from __future__ import annotations

import copy
import datetime
import os
from functools import lru_cache
from pathlib import Path
from typing import Any, Mapping

import jsonschema
import numpy as np
import pandas as pd
import yaml

from mooredsim.config.errors import ConfigError
from mooredsim.config.tables import BLANK_OK, GROUP_COLUMN, STRING_COLUMNS, TABLES, get_key, key_name, read_csv
from mooredsim.conventions import HOUR_COLUMNS

SCHEMA_PATH = Path(__file__).with_name("schema.yaml")
LINE_ROLES = ("head", "fore_spring", "aft_spring", "aft_breast", "stern", "breast")
FENDER_TYPES = ("spc", "cylindrical")
FAIRLEAD_DECKS = ("bow", "stern")
#: the lead a line of each role takes from its fairlead to its bollard (OCIMF MEG4's
#: terms): sign of the bollard's x minus the fairlead's (+1 forward, -1 aft), or 0 for
#: a breast line, which runs more across the ship than along it
ROLE_LEAD = {"head": 1, "fore_spring": -1, "aft_spring": 1, "stern": -1, "breast": 0, "aft_breast": 0}
SHAPES = ("jonswap", "pm", "tma")
OPTIONAL_HOUR_COLUMNS = ("current_speed_ms", "current_dir_deg")


@lru_cache(maxsize=1)
def load_schema() -> dict:
    with open(SCHEMA_PATH, encoding="utf-8") as fh:
        return yaml.safe_load(fh)


# --------------------------------------------------------------------------- merge
def merge(base: Mapping, overlay: Mapping) -> dict:
    """Deep merge: mappings merge key by key, anything else in ``overlay`` replaces
    (the behaviour of ``snakemake --configfile a.yaml b.yaml``)."""
    out = copy.deepcopy(dict(base))
    for k, v in overlay.items():
        if isinstance(v, Mapping) and isinstance(out.get(k), Mapping):
            out[k] = merge(out[k], v)
        else:
            out[k] = copy.deepcopy(v)
    return out


def load_config(*paths, base_dir=None) -> dict:
    """Read and merge YAML files (later override earlier), then validate.

    ``base_dir`` (default: the current directory) is the workflow directory the
    relative table paths are resolved against.
    """
    if not paths:
        raise ConfigError("load_config: no configuration file given")
    cfg: dict = {}
    for p in paths:
        with open(p, encoding="utf-8") as fh:
            data = yaml.safe_load(fh) or {}
        if not isinstance(data, Mapping):
            raise ConfigError(f"{p}: top level must be a mapping, got {type(data).__name__}")
        cfg = merge(cfg, data)
    return validate_config(cfg, base_dir=os.getcwd() if base_dir is None else base_dir)


# --------------------------------------------------------------------------- schema
def _path_str(path) -> str:
    parts = []
    for p in path:
        if isinstance(p, int):
            parts.append(f"[{p}]")
        else:
            parts.append(("." if parts else "") + str(p))
    return "".join(parts) or "<top level>"


def _schema_problems(cfg: Mapping) -> list[str]:
    validator = jsonschema.Draft202012Validator(load_schema())
    problems = []
    for err in sorted(validator.iter_errors(cfg), key=lambda e: (list(map(str, e.absolute_path)), e.message)):
        path = list(err.absolute_path)
        if err.validator == "additionalProperties":
            allowed = set((err.schema.get("properties") or {}).keys())
            for k in sorted(set(err.instance) - allowed):
                problems.append(f"{_path_str([*path, k])}: unknown key (value {err.instance[k]!r})")
        elif err.validator == "required":
            missing = err.message.split("'")[1] if "'" in err.message else err.message
            problems.append(f"{_path_str([*path, missing])}: missing required key")
        elif err.validator == "propertyNames":
            problems.append(f"{_path_str(path)}: invalid name {err.instance!r} (letters, digits, _ only)")
        else:
            problems.append(f"{_path_str(path)}: {err.message} (value {err.instance!r})")
    return problems


def _resolve_ref(schema: dict, root: dict) -> dict:
    while "$ref" in schema:
        ref = schema["$ref"]
        node = root
        for part in ref.lstrip("#/").split("/"):
            node = node[part]
        schema = {**node, **{k: v for k, v in schema.items() if k != "$ref"}}
    return schema


def fill_defaults(cfg: dict, schema: dict | None = None, root: dict | None = None) -> dict:
    """Insert the schema's ``default`` values for absent keys, recursively (in place)."""
    root = load_schema() if root is None else root
    schema = _resolve_ref(root if schema is None else schema, root)
    for key, sub in (schema.get("properties") or {}).items():
        sub = _resolve_ref(sub, root)
        if key not in cfg and "default" in sub:
            cfg[key] = copy.deepcopy(sub["default"])
        if isinstance(cfg.get(key), dict) and sub.get("type") == "object":
            fill_defaults(cfg[key], sub, root)
    return cfg


# --------------------------------------------------------------------------- paths
def _resolve_paths(cfg: dict, base: Path) -> None:
    def res(v):
        return v if v is None or os.path.isabs(v) else str((base / v).resolve())

    for key in TABLES:
        node = get_key(cfg, key[:-1]) if len(key) > 1 else cfg
        if isinstance(node, dict) and isinstance(node.get(key[-1]), str):
            node[key[-1]] = res(node[key[-1]])
    hull = cfg.get("ship", {}).get("hull", {})
    if isinstance(hull.get("mesh_file"), str):
        hull["mesh_file"] = res(hull["mesh_file"])
    camp = cfg.get("campaign", {})
    if isinstance(camp.get("truth_file"), str):
        camp["truth_file"] = res(camp["truth_file"])
    if isinstance(camp.get("source"), str) and camp["source"] != "synthetic":
        camp["source"] = res(camp["source"])


# --------------------------------------------------------------------------- semantics
class _Checker:
    def __init__(self, cfg: dict, files: Mapping[tuple[str, ...], str] | None = None):
        self.cfg = cfg
        self.problems: list[str] = []
        self.tables: dict[tuple[str, ...], pd.DataFrame] = {}
        #: table key -> the path as written in the configuration (for messages)
        self.files = dict(files or {})
        #: table key -> {row id (or curve name) -> CSV line number of its first row}
        self.lines: dict[tuple[str, ...], dict] = {}
        #: table key -> the ids of a table read (also of one whose cells are refused)
        self.ids: dict[tuple[str, ...], list] = {}

    def add(self, where: str, what: str, value: Any = None, *, show_value: bool = True):
        if isinstance(value, np.generic):
            value = value.item()
        self.problems.append(f"{where}: {what}" + (f" (value {value!r})" if show_value else ""))

    def at(self, key: tuple[str, ...], rid=None, col: str | None = None, line: int | None = None) -> str:
        """``table[row].column (file, line n)``: where a table problem is, for messages."""
        name = key_name(key)
        if isinstance(rid, (float, np.floating)) and float(rid).is_integer():
            rid = int(rid)  # a numeric id (mbl_table's diameter_mm) as written
        w = name if rid is None else f"{name}[{rid}]"
        if col:
            w += f".{col}"
        if line is None and rid is not None:
            line = self.lines.get(key, {}).get(rid)
        f = self.files.get(key) or get_key(self.cfg, key)
        return f"{w} ({f}" + (f", line {line})" if line is not None else ")")

    # tables ------------------------------------------------------------
    def load_tables(self):
        for key, (id_col, cols) in TABLES.items():
            path = get_key(self.cfg, key)
            name = key_name(key)
            if path is None:
                continue
            if not os.path.isfile(path):
                self.add(name, "table file not found", path)
                continue
            try:
                df = read_csv(path)
            except Exception as err:  # pandas parser errors of any kind
                self.add(name, f"cannot read CSV: {err}", path)
                continue
            missing = [c for c in cols if c not in df.columns]
            if missing:
                self.add(name, f"missing column(s) {missing}", path)
                continue
            row_col = id_col or GROUP_COLUMN.get(key)
            if row_col is not None:
                first: dict = {}
                for i, v in enumerate(df[row_col]):
                    first.setdefault(v, i + 2)
                self.lines[key] = first
            if id_col is not None:
                self.ids[key] = list(df[id_col])
            ok = True
            if id_col is not None:
                dup = df[id_col][df[id_col].duplicated()].tolist()
                if dup:
                    self.add(f"{self.at(key, col=id_col)}", "duplicate id(s)", dup)
                    ok = False
                for i in np.flatnonzero(df[id_col].astype(str).str.strip().eq("").to_numpy()):
                    self.add(self.at(key, f"line {i + 2}", id_col, i + 2), "empty id", "")
                    ok = False
            numeric = [c for c in df.columns
                       if c not in STRING_COLUMNS and (c in cols or c in BLANK_OK.get(key, ()))]
            bad = cell_problems(df, numeric, BLANK_OK.get(key, frozenset()),
                                lambda i, c: self.at(key, df[row_col].iloc[i] if row_col else None, c, i + 2))
            for where, what, value in bad:
                self.add(where, what, value)
            if bad or not ok:
                # the value checks of this table (and the cross references to it) run
                # once its cells are readable: they would only repeat these problems
                continue
            self.tables[key] = df

    def t(self, *key):
        return self.tables.get(tuple(key))

    # individual checks ---------------------------------------------------
    def ship_and_berth(self):
        c = self.cfg
        s, b = c["ship"], c["berth"]
        if b["depth_lwl_m"] <= 0:
            self.add("berth.depth_lwl_m", "water depth below LWL must be positive", b["depth_lwl_m"])
        elif s["draught_m"] >= b["depth_lwl_m"]:
            self.add("ship.draught_m", f"draught reaches the sea bed at LWL (depth {b['depth_lwl_m']} m)",
                     s["draught_m"])
        if s["lpp_m"] > s["loa_m"]:
            self.add("ship.lpp_m", f"longer than loa_m = {s['loa_m']}", s["lpp_m"])
        if s["draught_m"] >= s["depth_m"]:
            self.add("ship.draught_m", f"not below the main deck (depth_m = {s['depth_m']})", s["draught_m"])
        rog = s["radii_of_gyration_m"]
        if rog["roll"] >= s["beam_m"]:
            self.add("ship.radii_of_gyration_m.roll", f"not smaller than the beam {s['beam_m']} m", rog["roll"])
        for k in ("pitch", "yaw"):
            if rog[k] >= s["loa_m"]:
                self.add(f"ship.radii_of_gyration_m.{k}", f"not smaller than loa {s['loa_m']} m", rog[k])
        # displacement = rho Cb Lpp B T must exceed the deadweight (positive lightship)
        rho = c["constants"]["rho_kg_m3"]
        disp_t = rho * s["hull"]["block_coefficient"] * s["lpp_m"] * s["beam_m"] * s["draught_m"] / 1000.0
        dwt = s.get("deadweight_t")
        if dwt is not None and disp_t <= dwt:
            self.add("ship.hull.block_coefficient",
                     f"displacement rho*Cb*Lpp*B*T = {disp_t:.0f} t does not exceed deadweight {dwt} t",
                     s["hull"]["block_coefficient"])
        h = c["hydro"]
        if h["omega_min_rad_s"] >= h["omega_max_rad_s"]:
            self.add("hydro.omega_min_rad_s", f"not below omega_max_rad_s = {h['omega_max_rad_s']}",
                     h["omega_min_rad_s"])
        if abs(h.get("sea_level_m", 0.0)) > b["tidal_range_m"] + 1.0:
            self.add("hydro.sea_level_m", f"outside the tidal range 0..{b['tidal_range_m']} m (+1 m)",
                     h.get("sea_level_m"))
        if h.get("quay_wall", {}).get("enabled") and h.get("caissons", {}).get("enabled"):
            self.add("hydro.caissons.enabled", "true together with hydro.quay_wall.enabled: choose one berth model",
                     True)

    def simulation(self):
        sim = self.cfg["simulation"]
        dt = sim["dt_s"]
        for k in ("duration_s", "ramp_s"):
            v = sim.get(k, 0.0)
            n = round(v / dt)
            if abs(n * dt - v) > 1e-9 * max(v, 1.0):
                self.add(f"simulation.{k}", f"not a whole number of time steps dt_s = {dt}", v)
        seg = self.cfg["analysis"].get("segment_s", 0.0)
        if seg > sim["duration_s"]:
            self.add("analysis.segment_s", f"longer than simulation.duration_s = {sim['duration_s']}", seg)
        fmax = self.cfg["analysis"].get("f_max_hz", 0.0)
        if fmax > 0.5 / dt:
            self.add("analysis.f_max_hz", f"above the Nyquist frequency 1/(2 dt) = {0.5 / dt} Hz", fmax)
        f_db = float(self.cfg["hydro"]["omega_max_rad_s"]) / (2.0 * np.pi)
        if fmax > f_db:
            self.add("analysis.f_max_hz", f"above the database's highest frequency hydro.omega_max_rad_s / 2π = "
                     f"{f_db:.4g} Hz: the model has no wave forcing there to compare", fmax)

    def berth_tables(self):
        BOL, FEN, CUR, CAI = (("berth", "bollards_table"), ("berth", "fenders_table"),
                              ("berth", "fender_curves_table"), ("berth", "pier", "caissons_table"))
        bol, fen, cur, cai = self.t(*BOL), self.t(*FEN), self.t(*CUR), self.t(*CAI)
        b = self.cfg["berth"]
        depth, deck = float(b["depth_lwl_m"]), float(b["pier"]["deck_level_m"])
        half_len, width = 0.5 * float(b["pier"]["length_m"]), float(b["pier"]["width_m"])
        tol = 1e-6 * max(1.0, half_len)
        caissons = cai.set_index("caisson") if cai is not None else None
        if cai is not None:
            for _, r in cai.iterrows():
                cid = r["caisson"]
                if not r["x_start_m"] < r["x_end_m"]:
                    self.add(self.at(CAI, cid, "x_end_m"), f"not after x_start_m = {r['x_start_m']}", r["x_end_m"])
                for col in ("x_start_m", "x_end_m"):
                    if abs(r[col]) > half_len + tol:
                        self.add(self.at(CAI, cid, col), f"outside the pier: |x| <= berth.pier.length_m / 2 "
                                 f"= {half_len:g} m (berth x origin at mid-pier)", r[col])
                if not r["y_back_m"] < r["y_face_m"]:
                    self.add(self.at(CAI, cid, "y_back_m"), f"not behind the berthing face y_face_m = {r['y_face_m']} "
                             "(y points from the pier into the basin)", r["y_back_m"])
                elif r["y_face_m"] - r["y_back_m"] > width + tol:
                    self.add(self.at(CAI, cid, "y_back_m"), f"caisson {r['y_face_m'] - r['y_back_m']:g} m wide, "
                             f"wider than the pier (berth.pier.width_m = {width:g} m)", r["y_back_m"])
        if bol is not None:
            for _, r in bol.iterrows():
                bid = r["bollard"]
                if caissons is not None and r["caisson"] not in caissons.index:
                    self.add(self.at(BOL, bid, "caisson"), "unknown caisson", r["caisson"])
                elif caissons is not None:
                    c = caissons.loc[r["caisson"]]
                    if not c["x_start_m"] <= r["x_m"] <= c["x_end_m"]:
                        self.add(self.at(BOL, bid, "x_m"), f"not on its caisson {r['caisson']} "
                                 f"(x_m {c['x_start_m']:g} … {c['x_end_m']:g})", r["x_m"])
                    if not c["y_back_m"] <= r["y_m"] <= c["y_face_m"]:
                        self.add(self.at(BOL, bid, "y_m"), f"not on its caisson {r['caisson']} "
                                 f"(y_m {c['y_back_m']:g} … {c['y_face_m']:g})", r["y_m"])
                if r["z_m"] < -depth:
                    self.add(self.at(BOL, bid, "z_m"), f"below the sea bed (berth.depth_lwl_m = {depth:g} m below LWL)",
                             r["z_m"])
                elif r["z_m"] < deck:
                    self.add(self.at(BOL, bid, "z_m"), f"below the pier deck (berth.pier.deck_level_m = {deck:g} m): "
                             "a bollard stands on the deck", r["z_m"])
                if not r["swl_kN"] > 0:
                    self.add(self.at(BOL, bid, "swl_kN"), "must be positive", r["swl_kN"])
        curve_types, max_defl = set(), {}
        if cur is not None:
            for typ, g in cur.groupby("type", sort=False):
                curve_types.add(typ)
                d, r = g["deflection_pct"].to_numpy(float), g["reaction_pct"].to_numpy(float)
                line = int(g.index[0]) + 2
                if len(d) < 2:
                    self.add(self.at(CUR, typ, line=line), "a curve needs at least 2 points", len(d))
                    continue
                if d[0] != 0 or r[0] != 0:
                    self.add(self.at(CUR, typ, line=line), "curve must start at deflection 0, reaction 0", (d[0], r[0]))
                for k in np.flatnonzero(np.diff(d) <= 0):
                    self.add(self.at(CUR, typ, "deflection_pct", int(g.index[k + 1]) + 2),
                             f"must increase strictly (previous point {d[k]:g})", d[k + 1])
                for k in np.flatnonzero(r < 0):
                    self.add(self.at(CUR, typ, "reaction_pct", int(g.index[k]) + 2), "negative reaction", r[k])
                if r.max() < 100.0:
                    self.add(self.at(CUR, typ, "reaction_pct"), "curve never reaches the rated reaction (100 %), "
                             "which it is normalised by", r.max())
                max_defl[typ] = d.max() / 100.0
            for typ in FENDER_TYPES:
                if typ not in curve_types:
                    self.add(self.at(CUR, col="type"), f"no curve for fender type {typ!r}", sorted(curve_types))
        if fen is not None:
            bollards = bol.set_index("bollard") if bol is not None else None
            for _, r in fen.iterrows():
                fid = r["fender"]
                if r["type"] not in FENDER_TYPES:
                    self.add(self.at(FEN, fid, "type"), f"unknown fender type (one of {list(FENDER_TYPES)})", r["type"])
                c = None
                if caissons is not None and r["caisson"] not in caissons.index:
                    self.add(self.at(FEN, fid, "caisson"), "unknown caisson", r["caisson"])
                elif caissons is not None:
                    c = caissons.loc[r["caisson"]]
                    if not c["x_start_m"] <= r["x_m"] <= c["x_end_m"]:
                        self.add(self.at(FEN, fid, "x_m"), f"not on its caisson {r['caisson']} "
                                 f"(x_m {c['x_start_m']:g} … {c['x_end_m']:g})", r["x_m"])
                    standoff = r["face_y_m"] - c["y_face_m"]
                    if not standoff > 0:
                        self.add(self.at(FEN, fid, "face_y_m"), f"not in front of the berthing wall of caisson "
                                 f"{r['caisson']} (y_face_m = {c['y_face_m']:g}): the hull would touch the wall "
                                 "first", r["face_y_m"])
                    elif r["type"] in max_defl and r["height_m"] > 0 \
                            and max_defl[r["type"]] * r["height_m"] > standoff + 1e-9:
                        self.add(self.at(FEN, fid, "height_m"),
                                 f"its {r['type']} curve compresses it by {max_defl[r['type']] * r['height_m']:.3g} m, "
                                 f"more than it stands proud of the wall ({standoff:.3g} m = face_y_m − y_face_m)",
                                 r["height_m"])
                if not -depth < r["z_m"] <= deck:
                    self.add(self.at(FEN, fid, "z_m"), f"contact centre not between the sea bed (−{depth:g} m) and "
                             f"the pier deck ({deck:g} m above LWL)", r["z_m"])
                if r["hung_from"] and bollards is not None:
                    if r["hung_from"] not in bollards.index:
                        self.add(self.at(FEN, fid, "hung_from"), "unknown bollard", r["hung_from"])
                    elif bollards.loc[r["hung_from"], "caisson"] != r["caisson"]:
                        self.add(self.at(FEN, fid, "hung_from"),
                                 f"bollard on caisson {bollards.loc[r['hung_from'], 'caisson']}, the fender on "
                                 f"caisson {r['caisson']}", r["hung_from"])
                for col in ("height_m", "rated_reaction_kN"):
                    if not r[col] > 0:
                        self.add(self.at(FEN, fid, col), "must be positive", r[col])
                if not r["friction_mu"] >= 0:
                    self.add(self.at(FEN, fid, "friction_mu"), "must be >= 0", r["friction_mu"])

    def ship_points(self):
        """Fairleads and the IMU are aboard: inside the hull's length and breadth and
        between the keel (fairleads: the waterline) and the top of the lateral windage
        profile."""
        s = self.cfg["ship"]
        x_ext = float(s["loa_m"]) - 0.5 * float(s["lpp_m"])
        half_b = 0.5 * float(s["beam_m"])
        T = float(s["draught_m"])
        z_top = T + 2.0 * float(s["windage"]["lateral_centroid_height_m"])

        def check(where, x, y, z, z_min, z_min_what):
            out = []
            if abs(x) > x_ext:
                out.append(("x", x, f"outside the hull: |x| <= loa_m − lpp_m / 2 = {x_ext:g} m from midship "
                                    "(midship at mid-Lpp, the whole overhang at one end)"))
            if abs(y) > half_b:
                out.append(("y", y, f"outside the hull: |y| <= beam_m / 2 = {half_b:g} m from the centreline"))
            above = z > z_min if z_min_what == "waterline" else z >= z_min
            if not (above and z <= z_top):
                out.append(("z", z, f"not between the {z_min_what} ({z_min:g} m) and the top of the lateral windage "
                                    f"profile (draught_m + 2 windage.lateral_centroid_height_m = {z_top:g} m) "
                                    "above the baseline"))
            for ax, v, what in out:
                self.add(where(ax), what, v)

        p = s["sensor_ship_m"]
        check(lambda ax: f"ship.sensor_ship_m.{ax}", p["x"], p["y"], p["z"], 0.0, "keel")
        FL = ("ship", "fairleads_table")
        fl = self.t(*FL)
        if fl is not None:
            for _, r in fl.iterrows():
                check(lambda ax, r=r: self.at(FL, r["fairlead"], f"{ax}_m"), r["x_m"], r["y_m"], r["z_m"], T,
                      "waterline")
                if r["deck"] not in FAIRLEAD_DECKS:
                    self.add(self.at(FL, r["fairlead"], "deck"), f"unknown mooring deck (one of {list(FAIRLEAD_DECKS)})",
                             r["deck"])
                elif (r["x_m"] > 0) != (r["deck"] == "bow"):
                    self.add(self.at(FL, r["fairlead"], "x_m"), f"on the {r['deck']} deck but "
                             f"{'ahead of' if r['x_m'] > 0 else 'abaft'} midship", r["x_m"])

    def time_step(self):
        """``simulation.dt_s`` against the integrator's stability bound, the sampling of
        the database's wave frequencies and the memory of one run (config/README.md)."""
        c, sim = self.cfg, self.cfg["simulation"]
        dt = float(sim["dt_s"])
        fen, cur = self.t("berth", "fenders_table"), self.t("berth", "fender_curves_table")
        om_max = float(c["hydro"]["omega_max_rad_s"])
        if dt >= np.pi / om_max:
            self.add("simulation.dt_s", f"does not sample the database's highest wave frequency: dt_s < π / "
                     f"hydro.omega_max_rad_s = {np.pi / om_max:.4g} s (Nyquist)", dt)
        if fen is not None and cur is not None:
            w = natural_frequency_bound(c, self.tables)
            limit = STABILITY_LIMIT[sim.get("integrator", "verlet")]
            if w * dt >= limit:
                self.add("simulation.dt_s", f"unstable: the ship on its hydrostatics, fenders and lines (stiffest "
                         f"segment of each curve, no added mass) has ω_max = {w:.4g} rad/s; the {sim.get('integrator', 'verlet')}"
                         f" integrator needs ω_max dt_s < {limit:.4g}, i.e. dt_s < {limit / w:.4g} s", dt)
        n_steps = (float(sim["duration_s"]) + float(sim.get("ramp_s", 0.0))) / dt
        n_lines = len(self.t("mooring", "lines_table")) if self.t("mooring", "lines_table") is not None else 0
        n_fen = len(fen) if fen is not None else 0
        need = n_steps * 8.0 * (2 * 6 + 6 + 6 + 3 + n_lines + n_fen)
        mem = physical_memory()
        if mem and need > mem:
            self.add("simulation.dt_s", f"{n_steps:.3g} steps of one run need {need / 2**30:.3g} GiB of arrays, more "
                     f"than this machine's {mem / 2**30:.3g} GiB of memory", dt)

    def line_lead(self, r, f, b) -> None:
        """A line leads from its fairlead (at the rest position of ``mooredsim.mooring.
        layout``) the way its role says: head lines and aft springs forward, stern lines
        and fore springs aft, breast lines more across than along the ship."""
        fen = self.t("berth", "fenders_table")
        s = self.cfg["ship"]
        dx = float(b["x_m"]) - (float(s["midship_x_m"]) + float(f["x_m"]))
        lead = ROLE_LEAD[r["role"]]
        where = self.at(("mooring", "lines_table"), r["line"], "role")
        if lead and not dx * lead > 0:
            self.add(where, f"a {r['role']} line leads {'forward' if lead > 0 else 'aft'}, but bollard "
                     f"{r['bollard']} is {abs(dx):g} m {'aft of' if dx < 0 else 'ahead of'} fairlead {r['fairlead']}",
                     r["role"])
        elif lead == 0 and fen is not None:
            dy = float(b["y_m"]) - (float(fen["face_y_m"].max()) + 0.5 * float(s["beam_m"]) + float(f["y_m"]))
            if abs(dx) > abs(dy):
                self.add(where, f"a breast line runs more across the ship than along it, but from fairlead "
                         f"{r['fairlead']} to bollard {r['bollard']} it runs {abs(dx):g} m along and {abs(dy):g} m "
                         "across", r["role"])

    def mooring(self):
        m = self.cfg["mooring"]
        LIN, CUR, MBL = ("mooring", "lines_table"), ("mooring", "curves_table"), ("mooring", "mbl_table")
        lines, fl, bol = self.t(*LIN), self.t("ship", "fairleads_table"), self.t("berth", "bollards_table")
        if lines is not None:
            fairleads = set(fl["fairlead"]) if fl is not None else None
            bollards = set(bol["bollard"]) if bol is not None else None
            fl_i = fl.set_index("fairlead") if fl is not None else None
            bol_i = bol.set_index("bollard") if bol is not None else None
            for _, r in lines.iterrows():
                lid = r["line"]
                if r["role"] not in LINE_ROLES:
                    self.add(self.at(LIN, lid, "role"), f"unknown role (one of {list(LINE_ROLES)})", r["role"])
                if fairleads is not None and r["fairlead"] not in fairleads:
                    self.add(self.at(LIN, lid, "fairlead"), "no such fairlead in ship.fairleads_table", r["fairlead"])
                if bollards is not None and r["bollard"] not in bollards:
                    self.add(self.at(LIN, lid, "bollard"), "no such bollard in berth.bollards_table", r["bollard"])
                elif (bollards is not None and fairleads is not None and r["fairlead"] in fairleads
                      and r["role"] in ROLE_LEAD):
                    self.line_lead(r, fl_i.loc[r["fairlead"]], bol_i.loc[r["bollard"]])
        names = set(lines["line"]) if lines is not None else (set(self.ids.get(LIN, ())) or None)
        if names is not None:
            for plan, members in m["plans"].items():
                for ln in members:
                    if ln not in names:
                        self.add(f"mooring.plans.{plan}", "names an unknown line (not in mooring.lines_table)", ln)
        cur = self.t(*CUR)
        if cur is not None:
            for name, g in cur.groupby("curve", sort=False):
                e, f = g["strain"].to_numpy(float), g["tension_frac"].to_numpy(float)
                line = int(g.index[0]) + 2
                if len(e) < 2:
                    self.add(self.at(CUR, name, line=line), "a curve needs at least 2 points", len(e))
                    continue
                if e[0] != 0 or f[0] != 0:
                    self.add(self.at(CUR, name, line=line), "curve must start at strain 0, tension 0", (e[0], f[0]))
                for col, v in (("strain", e), ("tension_frac", f)):
                    for k in np.flatnonzero(np.diff(v) <= 0):
                        self.add(self.at(CUR, name, col, int(g.index[k + 1]) + 2),
                                 f"must increase strictly along the curve (previous point {v[k]:g})", v[k + 1])
                if f.max() < 1.0:
                    self.add(self.at(CUR, name, "tension_frac"), "curve must reach the MBL (tension_frac >= 1)", f.max())
        mbl = self.t(*MBL)
        if mbl is not None:
            for _, r in mbl.iterrows():
                if not r["diameter_mm"] > 0:
                    self.add(self.at(MBL, r["diameter_mm"], "diameter_mm"), "must be positive", r["diameter_mm"])
                if not r["mbl_kN"] > 0:
                    self.add(self.at(MBL, r["diameter_mm"], "mbl_kN"), "must be positive", r["mbl_kN"])
            srt = mbl.sort_values("diameter_mm")
            d, v = srt["diameter_mm"].to_numpy(float), srt["mbl_kN"].to_numpy(float)
            for k in np.flatnonzero(np.diff(v) <= 0):
                self.add(self.at(MBL, srt["diameter_mm"].iloc[k + 1], "mbl_kN"),
                         f"not above the MBL of the thinner {d[k]:g}-mm rope ({v[k]:g} kN): the breaking load "
                         "grows with the rope's cross-section", v[k + 1])

    def events_and_hours(self):
        c = self.cfg
        plans = c["mooring"]["plans"]
        for ev, e in c["events"].items():
            if e["plan"] not in plans:
                self.add(f"events.{ev}.plan", f"unknown plan (plans: {sorted(plans)})", e["plan"])
        starts = {}
        for ev, e in c["events"].items():
            try:
                starts[ev] = pd.Timestamp(datetime.date.fromisoformat(e["date"])) + pd.Timedelta(hours=e["start_hour"])
            except (ValueError, TypeError):
                self.add(f"events.{ev}.date", "not a calendar date (YYYY-MM-DD)", e["date"])
        for key in ("calibration_event", "validation_event"):
            if c.get(key) not in c["events"]:
                self.add(key, f"unknown event (events: {sorted(c['events'])})", c.get(key))
        hours = self.t("hours_table")
        if hours is None:
            return
        extra = [col for col in hours.columns if col not in HOUR_COLUMNS and col not in OPTIONAL_HOUR_COLUMNS]
        if extra:
            self.add("hours_table", f"unknown column(s) (allowed: HOUR_COLUMNS + {list(OPTIONAL_HOUR_COLUMNS)})", extra)
        problems_before = len(self.problems)
        hour_problems(hours, "hours_table", self.add, plans=set(plans), events=c["events"],
                      at=lambda rid, col: self.at(("hours_table",), rid, col))
        if len(self.problems) == problems_before:
            for ev, e in c["events"].items():
                n = int((hours["event"] == ev).sum())
                if n != e["duration_h"]:
                    self.add(f"events.{ev}.duration_h", f"hours_table has {n} hours for event {ev}", e["duration_h"])
            for hid in c.get("hours_subset") or []:
                if hid not in set(hours["hour_id"]):
                    self.add("hours_subset", "no such hour_id in hours_table", hid)
            for hid in (c.get("campaign") or {}).get("check_hours") or []:
                if hid not in set(hours["hour_id"]):
                    self.add("campaign.check_hours", "no such hour_id in hours_table", hid)
            tr = float(c["berth"]["tidal_range_m"])
            for _, r in hours.iterrows():
                if not -1.0 <= r["sea_level_m"] <= tr + 1.0:
                    self.add(f"hours_table[{r['hour_id']}].sea_level_m",
                             f"outside the tidal range 0..{tr} m above LWL (+/- 1 m surge)", r["sea_level_m"])
            hidx = pd.to_numeric(hours["hour_index"], errors="coerce")
            frac = hidx.dropna() % 1 != 0
            for i in np.flatnonzero(frac.to_numpy()):
                self.add(self.at(("hours_table",), hours["hour_id"].iloc[i], "hour_index"), "not a whole number",
                         hidx.iloc[i])
            idx = sorted(hidx.dropna().astype(int).tolist()) if not hidx.isna().any() else None
            if idx != list(range(len(hours))):
                self.add(self.at(("hours_table",), col="hour_index"), "must be 0..n-1, each once", idx)
            # the k-th hour of an event (by hour_index) starts k hours after the event
            for ev, g in hours.sort_values("hour_index").groupby("event", sort=False):
                if ev not in starts:
                    continue
                for k, (_, r) in enumerate(g.iterrows()):
                    t = pd.Timestamp(r["start_time"])
                    want = starts[ev] + pd.Timedelta(hours=k)
                    if t.tzinfo is not None:
                        t = t.tz_convert("UTC").tz_localize(None)
                    if t != want:
                        self.add(self.at(("hours_table",), r["hour_id"], "start_time"),
                                 f"hour {k + 1} of event {ev} starts at {want.isoformat()} (events.{ev}.date "
                                 f"{c['events'][ev]['date']}, start_hour {c['events'][ev]['start_hour']})",
                                 r["start_time"])

    def catalog(self):
        from mooredsim.catalog.design import build_catalog, catalog_size, find_config

        cat = self.cfg["catalog"]
        n = catalog_size(self.cfg)
        if n != cat["size"]:
            counts = " x ".join(f"{len(f['levels'])} {f['name']}" for f in cat["factors"])
            self.add("catalog.size", f"the factors multiply out to {counts} = {n}", cat["size"])
        names = [f["name"] for f in cat["factors"]]
        for nm in {x for x in names if names.count(x) > 1}:
            self.add("catalog.factors", "duplicate factor name", nm)
        seen_cols: dict[tuple[str, str], str] = {}
        lines, fen = self.t("mooring", "lines_table"), self.t("berth", "fenders_table")
        if lines is None or fen is None:
            return
        line_names, fender_names = list(lines["line"]), list(fen["fender"])
        curves = set(self.t("mooring", "curves_table")["curve"]) if self.t("mooring", "curves_table") is not None else None
        diams = set(self.t("mooring", "mbl_table")["diameter_mm"].astype(float)) if self.t("mooring", "mbl_table") is not None else None
        fen_z = fen.set_index("fender")["z_m"]
        depth, deck = float(self.cfg["berth"]["depth_lwl_m"]), float(self.cfg["berth"]["pier"]["deck_level_m"])
        ok = True
        for i, f in enumerate(cat["factors"]):
            w = f"catalog.factors[{i}]"
            col = f["column"]
            line_col = col in ("diameter_mm", "pretension_kN", "curve")
            if f["targets"] == "lines":
                targets = line_names
            elif f["targets"] == "fenders":
                targets = fender_names
            else:
                targets = f["targets"]
                pool = line_names if line_col else fender_names
                for tname in targets:
                    if tname not in pool:
                        self.add(f"{w}.targets", f"unknown {'line' if line_col else 'fender'}", tname)
                        ok = False
            if (f["targets"] == "fenders" and line_col) or (f["targets"] == "lines" and not line_col):
                self.add(f"{w}.targets", f"column {col!r} does not apply to {f['targets']}", f["targets"])
                ok = False
            for tname in targets:
                if (tname, col) in seen_cols:
                    self.add(f"{w}.targets", f"{tname}.{col} already set by factor {seen_cols[(tname, col)]!r}", tname)
                    ok = False
                seen_cols[(tname, col)] = f["name"]
            for level, value in f["levels"].items():
                lw = f"{w}.levels.{level}"
                if isinstance(value, Mapping):
                    for tname in targets:
                        if tname not in value:
                            self.add(lw, f"no value for target {tname}", None, show_value=False)
                            ok = False
                    for k in value:
                        if k not in targets:
                            self.add(f"{lw}.{k}", "not a target of this factor", value[k])
                            ok = False
                    vals = list(value.items())
                else:
                    vals = [(tname, value) for tname in targets]
                for tname, v in vals:
                    vw = f"{lw}.{tname}" if isinstance(value, Mapping) else lw
                    if col == "curve":
                        if not isinstance(v, str) or (curves is not None and v not in curves):
                            self.add(vw, "unknown load-elongation curve (mooring.curves_table)", v)
                            ok = False
                    elif isinstance(v, str) or isinstance(v, bool):
                        self.add(vw, f"{col} must be a number", v)
                        ok = False
                    elif col == "diameter_mm" and diams is not None and float(v) not in diams:
                        self.add(vw, "diameter has no MBL in mooring.mbl_table", v)
                    elif col == "pretension_kN" and v < 0:
                        self.add(vw, "pretension must be >= 0", v)
                    elif col == "hysteresis_pct" and not 0 <= v < 100:
                        self.add(vw, "hysteresis must be in [0, 100) %", v)
                    elif col == "z_offset_m" and tname in fen_z.index:
                        z = float(fen_z[tname]) + float(v)
                        if not -depth < z <= deck:
                            self.add(vw, f"moves the contact centre of {tname} to z = {z:g} m, not between the sea "
                                     f"bed (−{depth:g} m) and the pier deck ({deck:g} m above LWL)", v)
        if not ok or n != cat["size"]:
            return
        df = build_catalog(self.cfg, line_names=line_names, fender_names=fender_names)
        value_cols = [c for c in df.columns if c != "config_id" and not c.endswith("_level")]
        ndup = int(df.duplicated(subset=value_cols).sum())
        if ndup:
            self.add("catalog.factors", f"{ndup} configurations repeat another one (levels with equal values)", ndup)
        self.line_reach(df, line_names)
        for cid in cat.get("subset") or []:
            if cid >= n:
                self.add("catalog.subset", f"config_id outside 0..{n - 1}", cid)
        for name, spec in (cat.get("reference") or {}).items():
            try:
                find_config(df, spec)
            except (KeyError, LookupError) as err:
                self.add(f"catalog.reference.{name}", str(err), None, show_value=False)

    def line_reach(self, df: pd.DataFrame, line_names) -> None:
        """Every catalog configuration's pretension below the MBL of its rope.

        The line model (``mooredsim.mooring.lines``) makes each line fast at the rest
        geometry with unstretched length ``L0 = L_rest / (1 + ε_pre)``, ``ε_pre`` the
        strain of the pretension on its load–elongation curve; stretched to its breaking
        strain ``ε_MBL`` it spans ``L0 (1 + ε_MBL)``.  It reaches its bollard intact,
        ``L0 (1 + ε_MBL) > L_rest``, exactly when ``ε_pre < ε_MBL``, i.e. when the
        pretension is below the MBL (the curves increase strictly).
        """
        from mooredsim.mooring.layout import mbl_for_diameter

        mbl = self.t("mooring", "mbl_table")
        if mbl is None:
            return
        mbl_by_d = {float(d): float(v) for d, v in zip(mbl["diameter_mm"], mbl["mbl_kN"])}
        factors = self.cfg["catalog"]["factors"]
        pre_factor = {}
        for i, f in enumerate(factors):
            if f["column"] == "pretension_kN":
                for ln in (line_names if f["targets"] == "lines" else f["targets"]):
                    pre_factor[ln] = (i, f["name"])
        for ln in line_names:
            pc, dc = f"{ln}_pretension_kN", f"{ln}_diameter_mm"
            if pc not in df.columns or dc not in df.columns:
                continue
            try:
                mbls = np.array([mbl_for_diameter(mbl_by_d, d) for d in df[dc]])
            except ValueError:
                continue  # a diameter without MBL, already reported
            ratio = df[pc].to_numpy(float) / mbls
            j = int(np.argmax(ratio))
            if ratio[j] >= 1.0:
                i, fname = pre_factor.get(ln, (None, None))
                level = df[f"{fname}_level"].iloc[j] if fname and f"{fname}_level" in df.columns else None
                where = f"catalog.factors[{i}].levels.{level}.{ln}" if level is not None else f"catalog ({ln})"
                self.add(where, f"pretension {df[pc].iloc[j]:g} kN is not below the MBL {mbls[j]:g} kN of the "
                         f"{df[dc].iloc[j]:g}-mm rope it is combined with (config_id {int(df['config_id'].iloc[j])}): "
                         "the line cannot reach its bollard without breaking", df[pc].iloc[j])

    def operability(self):
        o = self.cfg["operability"]
        for p in o["plans"]:
            if p not in self.cfg["mooring"]["plans"]:
                self.add("operability.plans", "unknown plan", p)
        cls = o["classes"]
        for i, k in enumerate(cls):
            if i == 0 and k["lower_pct"] != 0:
                self.add("operability.classes[0].lower_pct", "first class must start at 0", k["lower_pct"])
            if i + 1 < len(cls):
                if k["upper_pct"] is None or k["upper_pct"] != cls[i + 1]["lower_pct"]:
                    self.add(f"operability.classes[{i}].upper_pct",
                             f"must equal the next class's lower_pct {cls[i + 1]['lower_pct']}", k["upper_pct"])
            elif k["upper_pct"] is not None:
                self.add(f"operability.classes[{i}].upper_pct", "last class must be open (null)", k["upper_pct"])
        st = self.t("operability", "spectral_types_table")
        if st is not None:
            hour_problems(st, "operability.spectral_types_table", self.add, id_col="st",
                          at=lambda rid, col: self.at(("operability", "spectral_types_table"), rid, col))
            if (st["prob_occurrence_pct"] < 0).any() or st["prob_occurrence_pct"].sum() > 100:
                self.add("operability.spectral_types_table.prob_occurrence_pct",
                         "must be >= 0 and sum to <= 100", st["prob_occurrence_pct"].tolist())

    def campaign(self):
        camp = self.cfg["campaign"]
        src = camp["source"]
        if src == "synthetic":
            return
        if not os.path.isdir(src):
            self.add("campaign.source", "neither 'synthetic' nor an existing folder", src)
            return
        # a measured campaign is checked here, before any job reads it: every check of
        # the loader except the resampling (mooredsim check-campaign)
        from mooredsim.campaign.check import blocking_problems, check_campaign

        problems = check_campaign(src, float(self.cfg["simulation"]["dt_s"]), max_gap_s=float(camp["max_gap_s"]),
                                  min_duration_s=float(camp["min_duration_s"]),
                                  lpp_m=float(self.cfg["ship"]["lpp_m"]), resample=False)
        for p in blocking_problems(problems, accept_warnings=bool(camp.get("accept_warnings", False))):
            hint = ("" if p.severity == "error" else
                    " — accept it in the campaign manifest's 'accept' list with a reason, or set "
                    "campaign.accept_warnings: true")
            self.add(f"campaign.source ({src})", f"{p}{hint}", show_value=False)


#: |ω dt| below which the integrator is stable for an undamped linear oscillator:
#: velocity Verlet 2 (Hairer, Lubich & Wanner 2006, §I.5), classic RK4 2√2 (its
#: stability region on the imaginary axis)
STABILITY_LIMIT = {"verlet": 2.0, "rk4": 2.0 * np.sqrt(2.0)}


def physical_memory() -> int | None:
    """Bytes of physical memory of this machine (None where unknown)."""
    try:
        return int(os.sysconf("SC_PAGE_SIZE")) * int(os.sysconf("SC_PHYS_PAGES"))
    except (ValueError, OSError, AttributeError):
        return None


def natural_frequency_bound(cfg: Mapping, tables: Mapping[tuple[str, ...], pd.DataFrame]) -> float:
    """An upper bound (rad/s) of the highest natural frequency of the moored ship, from
    the configuration alone (before the hydrodynamic database exists).

    The linearised undamped ship: rigid-body mass ``m = ρ Cb Lpp B T`` and inertias
    ``m r²`` (``ship.radii_of_gyration_m``), no added mass (which only lowers the
    frequencies); hydrostatic stiffness with the waterplane bounded by the rectangle
    ``Lpp × B`` (heave ``ρ g Lpp B``, roll ``m g GM``, pitch ``ρ g B Lpp³ / 12``);

    * every fender in contact on the steepest segment of its reaction–deflection curve
      (largest tangent stiffness; the curve is extended linearly beyond its last
      point), acting along y at ``(x_f − midship_x_m, z_f − z_G)``;
    * every line of ``mooring.lines_table`` taut at the steepest segment of any
      load–elongation curve times the largest MBL of ``mooring.mbl_table``, over its
      shortest possible unstretched length ``L_rest / (1 + ε_MBL)`` (the pretension is
      below the MBL), plus the geometric stiffness ``MBL / L_rest`` across it; its
      rest length from the rest geometry of ``mooredsim.mooring.layout`` (bow north,
      starboard side on the outermost fender face);

    each element's stiffness ``k`` along its direction ``u`` at the point ``r`` from the
    CoG enters as ``Jᵀ k u uᵀ J`` with ``J = [I, −[r]×]``.  The CoG height ``z_G`` is
    scanned between the keel and the main deck, at sea levels 0 and ``tidal_range_m``
    (the largest value is kept).  Returns ``sqrt(λ_max)`` of ``K v = λ M v``.
    """
    import scipy.linalg

    s, b, k = cfg["ship"], cfg["berth"], cfg["constants"]
    rho, g = float(k["rho_kg_m3"]), float(k["g_m_s2"])
    L, B, T, D = (float(s[x]) for x in ("lpp_m", "beam_m", "draught_m", "depth_m"))
    x_mid = float(s["midship_x_m"])
    m = rho * float(s["hull"]["block_coefficient"]) * L * B * T
    rg = s["radii_of_gyration_m"]
    M = np.diag([m, m, m, m * rg["roll"] ** 2, m * rg["pitch"] ** 2, m * rg["yaw"] ** 2])
    K0 = np.diag([0.0, 0.0, rho * g * L * B, m * g * float(s["gm_m"]), rho * g * B * L**3 / 12.0, 0.0])

    def slopes(df, gcol, xcol, ycol, xs=1.0, ys=1.0):
        out = {}
        for name, gr in df.groupby(gcol):
            x, y = gr[xcol].to_numpy(float) * xs, gr[ycol].to_numpy(float) * ys
            with np.errstate(divide="ignore", invalid="ignore"):
                sl = np.diff(y) / np.diff(x)
            out[name] = (float(np.nanmax(sl)) if sl.size and np.isfinite(sl).any() else 0.0, x, y)
        return out

    def element(K, kk, u, r):
        gv = np.array([u[0], u[1], u[2], r[1] * u[2] - r[2] * u[1], r[2] * u[0] - r[0] * u[2],
                       r[0] * u[1] - r[1] * u[0]])  # Jᵀ u = (u, r × u)
        K += kk * np.outer(gv, gv)

    fen, fcur = tables.get(("berth", "fenders_table")), tables.get(("berth", "fender_curves_table"))
    lines, lcur, mbl = (tables.get(("mooring", "lines_table")), tables.get(("mooring", "curves_table")),
                        tables.get(("mooring", "mbl_table")))
    fl, bol = tables.get(("ship", "fairleads_table")), tables.get(("berth", "bollards_table"))
    fstiff = slopes(fcur, "type", "deflection_pct", "reaction_pct", 0.01, 0.01) if fcur is not None else {}
    line_data = None
    if all(x is not None for x in (lines, lcur, mbl, fl, bol, fen)):
        lc = slopes(lcur, "curve", "strain", "tension_frac")
        k_frac = max(v[0] for v in lc.values())
        eps_b = max(float(np.interp(1.0, y, x)) if y.max() >= 1.0 else float(x.max()) for _, x, y in lc.values())
        line_data = (k_frac, eps_b, float(mbl["mbl_kN"].max()) * 1e3, fl.set_index("fairlead"),
                     bol.set_index("bollard"), float(fen["face_y_m"].max()) + 0.5 * B)
    # (stiffness, direction, point in ship axes from midship/centreline/baseline or, for
    # fenders, berth x and z above LWL): only the CoG height changes in the scan below
    fen_el, line_el = [], []
    if fen is not None:
        for _, f in fen.iterrows():
            if f["type"] in fstiff and f["height_m"] > 0:
                kf = fstiff[f["type"]][0] * float(f["rated_reaction_kN"]) * 1e3 / float(f["height_m"])
                fen_el.append((max(kf, 0.0), float(f["x_m"]) - x_mid, float(f["z_m"])))
    if line_data is not None:
        k_frac, eps_b, mbl_max, fl_i, bol_i, y_g = line_data
        for _, ln in lines.iterrows():
            if ln["fairlead"] in fl_i.index and ln["bollard"] in bol_i.index:
                f, bo = fl_i.loc[ln["fairlead"]], bol_i.loc[ln["bollard"]]
                line_el.append((np.array([float(f["x_m"]), float(f["y_m"]), float(f["z_m"])]),
                                np.array([float(bo["x_m"]), float(bo["y_m"]), float(bo["z_m"])])))
    best = 0.0
    for sea in (0.0, float(b["tidal_range_m"])):
        # a fairlead's position in E does not depend on the CoG height: the lines'
        # directions and rest lengths are fixed per sea level, their lever arms are not
        taut = []
        for p_s, p_b in line_el:
            d = p_b - np.array([x_mid + p_s[0], y_g + p_s[1], sea - T + p_s[2]])
            L_rest = float(np.linalg.norm(d))
            if L_rest > 0:
                u = d / L_rest
                across = np.linalg.svd(np.eye(3) - np.outer(u, u))[0][:, :2].T
                taut.append((p_s, u, across, k_frac * mbl_max * (1.0 + eps_b) / L_rest, mbl_max / L_rest))
        for z_g in np.linspace(sea - T, sea - T + D, 13):
            K = K0.copy()
            for kf, xf, zf in fen_el:
                element(K, kf, np.array([0.0, 1.0, 0.0]), np.array([xf, 0.0, zf - z_g]))
            for p_s, u, across, k_ax, k_geo in taut:
                r = np.array([p_s[0], p_s[1], sea - T + p_s[2] - z_g])
                element(K, k_ax, u, r)
                for w in across:
                    element(K, k_geo, w, r)
            best = max(best, float(scipy.linalg.eigh(K, M, eigvals_only=True)[-1]))
    return float(np.sqrt(best))


def _nonfinite(node, path=()):
    """(key path, value) of every NaN or infinite number in a configuration mapping."""
    if isinstance(node, Mapping):
        for k, v in node.items():
            yield from _nonfinite(v, (*path, k))
    elif isinstance(node, (list, tuple)):
        for i, v in enumerate(node):
            yield from _nonfinite(v, (*path, i))
    elif isinstance(node, float) and not np.isfinite(node):
        yield path, node


def cell_problems(df: pd.DataFrame, columns, blank_ok=frozenset(), where=None) -> list[tuple[str, str, Any]]:
    """Check that every cell of the numeric ``columns`` of a table holds a finite number.

    ``df`` is modified in place: each of those columns becomes float, an unreadable cell
    NaN.  Returns ``(where, what, value)`` for every cell that is empty or NaN (unless
    its column is in ``blank_ok``), text (``"abc"``, ``"12 m"``) or infinite;
    ``where(i, column)`` names the cell of row ``i`` (default ``"row <i>.<column>"``).
    """
    where = where or (lambda i, c: f"row {i}.{c}")
    out = []
    for col in columns:
        if col not in df.columns:
            continue
        raw = df[col]
        if pd.api.types.is_numeric_dtype(raw) and not pd.api.types.is_bool_dtype(raw):
            num = raw.astype(float)
        else:
            num = pd.to_numeric(raw, errors="coerce").astype(float)
        for i in np.flatnonzero(~np.isfinite(num.to_numpy())):
            v = raw.iloc[i]
            blank = v is None or (isinstance(v, str) and not v.strip()) or (not isinstance(v, str) and pd.isna(v))
            if blank:
                if col in blank_ok:
                    continue
                out.append((where(i, col), "empty cell or NaN: a finite number is required", v))
            elif np.isinf(num.iloc[i]):
                out.append((where(i, col), "not a finite number", v))
            else:
                out.append((where(i, col), "not a number", v))
        df[col] = num
    return out


def hour_problems(df: pd.DataFrame, where: str, add, *, plans=None, events=None, id_col="hour_id",
                  at=None) -> None:
    """Check the values of an hourly forcing table (or the spectral-types table).

    Each problem is reported through ``add(where, what, value)`` naming the row id
    and column: Hm0 < 0, Tp <= 0 for a present partition, directions outside
    [0, 360), spreading outside [0, 90], gamma < 1, unknown spectrum shape, negative
    wind speed, unknown plan or event, an event/plan pair that contradicts
    ``events``, a start time that is not ISO 8601.  The numeric cells must already be
    numbers (:func:`cell_problems`).  ``at(row_id, column)`` names a cell (default
    ``"<where>[<row_id>].<column>"``).
    """
    from mooredsim.campaign.plausibility import parse_start_time  # strict ISO 8601 (lazy: campaign package)

    loc = at or (lambda rid, col: f"{where}[{rid}]" + (f".{col}" if col else ""))
    for _, r in df.iterrows():
        rid = r[id_col]
        present = 0
        for p in (1, 2, 3):
            hm0 = r[f"hm0_{p}_m"]
            if pd.isna(hm0) or hm0 == 0:
                continue
            present += 1
            if hm0 < 0:
                add(loc(rid, f"hm0_{p}_m"), "Hm0 must be >= 0", hm0)
            tp = r[f"tp_{p}_s"]
            if pd.isna(tp) or not tp > 0:
                add(loc(rid, f"tp_{p}_s"), "peak period must be > 0 for a present partition", tp)
            dm = r[f"dm_{p}_deg"]
            if pd.isna(dm) or not 0 <= dm < 360:
                add(loc(rid, f"dm_{p}_deg"), "direction must be in [0, 360) deg (nautical, coming from)", dm)
            sp = r[f"spread_{p}_deg"]
            if pd.isna(sp) or not 0 <= sp <= 90:
                add(loc(rid, f"spread_{p}_deg"), "directional spreading must be in [0, 90] deg", sp)
            ga = r[f"gamma_{p}"]
            if pd.isna(ga) or not ga >= 1:
                add(loc(rid, f"gamma_{p}"), "JONSWAP peak enhancement must be >= 1", ga)
            sh = r[f"shape_{p}"]
            if sh not in SHAPES:
                add(loc(rid, f"shape_{p}"), f"unknown spectrum shape (one of {list(SHAPES)})", sh)
        if present == 0:
            add(loc(rid, None), "no wave partition (all hm0 empty or 0)", None)
        ws, wd = r["wind_speed_ms"], r["wind_dir_deg"]
        if pd.isna(ws) or ws < 0:
            add(loc(rid, "wind_speed_ms"), "must be >= 0", ws)
        if pd.isna(wd) or not 0 <= wd < 360:
            add(loc(rid, "wind_dir_deg"), "direction must be in [0, 360) deg", wd)
        if pd.isna(r["sea_level_m"]):
            add(loc(rid, "sea_level_m"), "missing sea level", r["sea_level_m"])
        if "current_dir_deg" in df.columns and not pd.isna(r["current_dir_deg"]):
            if not 0 <= r["current_dir_deg"] < 360:
                add(loc(rid, "current_dir_deg"), "direction must be in [0, 360) deg", r["current_dir_deg"])
        if "current_speed_ms" in df.columns and not pd.isna(r["current_speed_ms"]):
            if r["current_speed_ms"] < 0:
                add(loc(rid, "current_speed_ms"), "must be >= 0", r["current_speed_ms"])
        if plans is not None:
            if r["plan"] not in plans:
                add(loc(rid, "plan"), f"unknown plan (plans: {sorted(plans)})", r["plan"])
            if events is not None:
                if r["event"] not in events:
                    add(loc(rid, "event"), f"unknown event (events: {sorted(events)})", r["event"])
                elif r["plan"] != events[r["event"]]["plan"]:
                    add(loc(rid, "plan"), f"event {r['event']} uses plan {events[r['event']]['plan']!r}", r["plan"])
            _, why = parse_start_time(r["start_time"], "UTC", declare_in=None)  # strict ISO 8601: no day-first dates
            if why is not None:
                add(loc(rid, "start_time"), why, r["start_time"])


def validate_config(config: Mapping, base_dir) -> dict:
    """Validate a configuration and return it with defaults filled and paths resolved.

    Parameters
    ----------
    config : mapping
        The merged configuration (``config/config.yaml`` plus overlays).
    base_dir : path
        The workflow directory (repository root); relative table and file paths are
        resolved against it to absolute paths.

    Returns
    -------
    dict
        A new dict (``config`` is not modified).

    Raises
    ------
    ConfigError
        With every problem found (``err.problems``), each naming its key path and value.
    """
    if not isinstance(config, Mapping):
        raise ConfigError(f"<top level>: configuration must be a mapping (value {config!r})")
    cfg = copy.deepcopy(dict(config))
    # NaN / inf (YAML .nan, .inf) pass a JSON Schema type check and compare False with
    # everything: refused here, and the schema's messages about the same keys dropped
    nonfinite = {_path_str(p): v for p, v in _nonfinite(cfg)}
    problems = [f"{k}: not a finite number (YAML .nan / .inf) (value {v!r})" for k, v in nonfinite.items()]
    problems += [p for p in _schema_problems(cfg) if p.split(": ", 1)[0] not in nonfinite]
    structure_ok = not problems
    files = {key: get_key(cfg, key) for key in TABLES if isinstance(get_key(cfg, key), str)}
    chk = _Checker(cfg, files)
    try:
        fill_defaults(cfg)
        _resolve_paths(cfg, Path(base_dir))
    except (KeyError, TypeError, AttributeError, ValueError):
        if structure_ok:
            raise
        raise ConfigError(problems) from None
    checks = (chk.ship_and_berth, chk.simulation, chk.load_tables, chk.berth_tables, chk.ship_points,
              chk.time_step, chk.mooring, chk.events_and_hours, chk.catalog, chk.operability, chk.campaign)
    for check in checks:
        try:
            check()
        except (KeyError, TypeError, AttributeError, ValueError, IndexError):
            # a check that trips over a structural problem the schema already reported
            # is skipped, so that every other problem is still listed
            if structure_ok:
                raise
    problems += chk.problems
    if problems:
        raise ConfigError(problems)
    return cfg
