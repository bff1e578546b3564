"""Validation of a mooredsim configuration: structure (JSON Schema) and meaning.

:func:`validate_config` checks the structure, types and unknown keys of the merged
configuration against ``schema.yaml`` (JSON Schema draft 2020-12,
``additionalProperties: false`` everywhere), fills the schema's defaults, resolves
every table/file path against the workflow directory, and then checks what a schema
cannot: cross references between the tables (a line on a bollard or fairlead that
does not exist, a plan naming an unknown line), the catalog multiplying out to its
``size``, the contents of the hourly forcing table, the time step, the ship's
hydrostatic consistency.  All problems are collected and raised together in one
:class:`ConfigError`, each naming its key path (or table and row) and the value.
"""

from __future__ import annotations

import copy
import os
from functools import lru_cache
from pathlib import Path
from typing import Any, Mapping

import jsonschema
import numpy as np
import pandas as pd
import yaml

from mooredsim.config.errors import ConfigError
from mooredsim.config.tables import TABLES, get_key, key_name, read_csv
from mooredsim.conventions import HOUR_COLUMNS

SCHEMA_PATH = Path(__file__).with_name("schema.yaml")
LINE_ROLES = ("head", "fore_spring", "aft_spring", "aft_breast", "stern", "breast")
FENDER_TYPES = ("spc", "cylindrical")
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
    def __init__(self, cfg: dict):
        self.cfg = cfg
        self.problems: list[str] = []
        self.tables: dict[tuple[str, ...], pd.DataFrame] = {}

    def add(self, where: str, what: str, value: Any = None, *, show_value: bool = True):
        self.problems.append(f"{where}: {what}" + (f" (value {value!r})" if show_value else ""))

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
            if id_col is not None:
                dup = df[id_col][df[id_col].duplicated()].tolist()
                if dup:
                    self.add(f"{name}.{id_col}", "duplicate id(s)", dup)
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

    def berth_tables(self):
        bol, fen, cur, cai = (self.t("berth", "bollards_table"), self.t("berth", "fenders_table"),
                              self.t("berth", "fender_curves_table"), self.t("berth", "pier", "caissons_table"))
        caissons = set(cai["caisson"]) if cai is not None else None
        if cai is not None:
            for _, r in cai.iterrows():
                if not r["x_start_m"] < r["x_end_m"]:
                    self.add(f"berth.pier.caissons_table[{r['caisson']}].x_end_m",
                             f"not after x_start_m = {r['x_start_m']}", r["x_end_m"])
        if bol is not None:
            for _, r in bol.iterrows():
                if caissons is not None and r["caisson"] not in caissons:
                    self.add(f"berth.bollards_table[{r['bollard']}].caisson", "unknown caisson", r["caisson"])
                if not r["swl_kN"] > 0:
                    self.add(f"berth.bollards_table[{r['bollard']}].swl_kN", "must be positive", r["swl_kN"])
        curve_types = set()
        if cur is not None:
            for typ, g in cur.groupby("type"):
                curve_types.add(typ)
                d, r = g["deflection_pct"].to_numpy(float), g["reaction_pct"].to_numpy(float)
                where = f"berth.fender_curves_table[{typ}]"
                if d[0] != 0 or r[0] != 0:
                    self.add(where, "curve must start at deflection 0, reaction 0", (d[0], r[0]))
                if np.any(np.diff(d) <= 0):
                    self.add(f"{where}.deflection_pct", "must increase strictly", d.tolist())
                if np.any(r < 0):
                    self.add(f"{where}.reaction_pct", "negative reaction", r.tolist())
            for typ in FENDER_TYPES:
                if typ not in curve_types:
                    self.add("berth.fender_curves_table.type", f"no curve for fender type {typ!r}", sorted(curve_types))
        if fen is not None:
            bollards = set(bol["bollard"]) if bol is not None else set()
            for _, r in fen.iterrows():
                w = f"berth.fenders_table[{r['fender']}]"
                if r["type"] not in FENDER_TYPES:
                    self.add(f"{w}.type", f"unknown fender type (one of {list(FENDER_TYPES)})", r["type"])
                if caissons is not None and r["caisson"] not in caissons:
                    self.add(f"{w}.caisson", "unknown caisson", r["caisson"])
                if r["hung_from"] and bol is not None and r["hung_from"] not in bollards:
                    self.add(f"{w}.hung_from", "unknown bollard", r["hung_from"])
                for col in ("height_m", "rated_reaction_kN"):
                    if not r[col] > 0:
                        self.add(f"{w}.{col}", "must be positive", r[col])
                if not r["friction_mu"] >= 0:
                    self.add(f"{w}.friction_mu", "must be >= 0", r["friction_mu"])

    def mooring(self):
        m = self.cfg["mooring"]
        lines, fl, bol = self.t("mooring", "lines_table"), self.t("ship", "fairleads_table"), self.t("berth", "bollards_table")
        if lines is not None:
            fairleads = set(fl["fairlead"]) if fl is not None else None
            bollards = set(bol["bollard"]) if bol is not None else None
            for _, r in lines.iterrows():
                w = f"mooring.lines_table[{r['line']}]"
                if r["role"] not in LINE_ROLES:
                    self.add(f"{w}.role", f"unknown role (one of {list(LINE_ROLES)})", r["role"])
                if fairleads is not None and r["fairlead"] not in fairleads:
                    self.add(f"{w}.fairlead", "no such fairlead in ship.fairleads_table", r["fairlead"])
                if bollards is not None and r["bollard"] not in bollards:
                    self.add(f"{w}.bollard", "no such bollard in berth.bollards_table", r["bollard"])
            names = set(lines["line"])
            for plan, members in m["plans"].items():
                for ln in members:
                    if ln not in names:
                        self.add(f"mooring.plans.{plan}", "names an unknown line (not in mooring.lines_table)", ln)
        cur = self.t("mooring", "curves_table")
        if cur is not None:
            for name, g in cur.groupby("curve"):
                e, f = g["strain"].to_numpy(float), g["tension_frac"].to_numpy(float)
                w = f"mooring.curves_table[{name}]"
                if e[0] != 0 or f[0] != 0:
                    self.add(w, "curve must start at strain 0, tension 0", (e[0], f[0]))
                if np.any(np.diff(e) <= 0) or np.any(np.diff(f) <= 0):
                    self.add(w, "strain and tension must increase strictly", None, show_value=False)
                if f.max() < 1.0:
                    self.add(f"{w}.tension_frac", "curve must reach the MBL (tension_frac >= 1)", f.max())
        mbl = self.t("mooring", "mbl_table")
        if mbl is not None:
            for _, r in mbl.iterrows():
                if not r["mbl_kN"] > 0:
                    self.add(f"mooring.mbl_table[{r['diameter_mm']}].mbl_kN", "must be positive", r["mbl_kN"])

    def events_and_hours(self):
        c = self.cfg
        plans = c["mooring"]["plans"]
        for ev, e in c["events"].items():
            if e["plan"] not in plans:
                self.add(f"events.{ev}.plan", f"unknown plan (plans: {sorted(plans)})", e["plan"])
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
        hour_problems(hours, "hours_table", self.add, plans=set(plans), events=c["events"])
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
            idx = sorted(hidx.dropna().astype(int).tolist()) if not hidx.isna().any() else None
            if idx != list(range(len(hours))):
                self.add("hours_table.hour_index", "must be 0..n-1, each once", idx)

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
                    elif col == "z_offset_m" and abs(v) > 5.0:
                        self.add(vw, "z offset larger than 5 m", v)
        if not ok or n != cat["size"]:
            return
        df = build_catalog(self.cfg, line_names=line_names, fender_names=fender_names)
        value_cols = [c for c in df.columns if c != "config_id" and not c.endswith("_level")]
        ndup = int(df.duplicated(subset=value_cols).sum())
        if ndup:
            self.add("catalog.factors", f"{ndup} configurations repeat another one (levels with equal values)", ndup)
        for cid in cat.get("subset") or []:
            if cid >= n:
                self.add("catalog.subset", f"config_id outside 0..{n - 1}", cid)
        for name, spec in (cat.get("reference") or {}).items():
            try:
                find_config(df, spec)
            except (KeyError, LookupError) as err:
                self.add(f"catalog.reference.{name}", str(err), None, show_value=False)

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
            hour_problems(st, "operability.spectral_types_table", self.add, id_col="st")
            if (st["prob_occurrence_pct"] < 0).any() or st["prob_occurrence_pct"].sum() > 100:
                self.add("operability.spectral_types_table.prob_occurrence_pct",
                         "must be >= 0 and sum to <= 100", st["prob_occurrence_pct"].tolist())

    def campaign(self):
        src = self.cfg["campaign"]["source"]
        if src != "synthetic" and not os.path.isdir(src):
            self.add("campaign.source", "neither 'synthetic' nor an existing folder", src)


def hour_problems(df: pd.DataFrame, where: str, add, *, plans=None, events=None, id_col="hour_id") -> None:
    """Check the values of an hourly forcing table (or the spectral-types table).

    Each problem is reported through ``add(where, what, value)`` naming the row id
    and column: Hm0 < 0, Tp <= 0 for a present partition, directions outside
    [0, 360), spreading outside [0, 90], gamma < 1, unknown spectrum shape, negative
    wind speed, unknown plan or event, an event/plan pair that contradicts
    ``events``, a start time that is not ISO 8601.
    """
    for _, r in df.iterrows():
        rid = r[id_col]
        w = f"{where}[{rid}]"
        present = 0
        for p in (1, 2, 3):
            hm0 = r[f"hm0_{p}_m"]
            if pd.isna(hm0) or hm0 == 0:
                continue
            present += 1
            if hm0 < 0:
                add(f"{w}.hm0_{p}_m", "Hm0 must be >= 0", hm0)
            tp = r[f"tp_{p}_s"]
            if pd.isna(tp) or not tp > 0:
                add(f"{w}.tp_{p}_s", "peak period must be > 0 for a present partition", tp)
            dm = r[f"dm_{p}_deg"]
            if pd.isna(dm) or not 0 <= dm < 360:
                add(f"{w}.dm_{p}_deg", "direction must be in [0, 360) deg (nautical, coming from)", dm)
            sp = r[f"spread_{p}_deg"]
            if pd.isna(sp) or not 0 <= sp <= 90:
                add(f"{w}.spread_{p}_deg", "directional spreading must be in [0, 90] deg", sp)
            ga = r[f"gamma_{p}"]
            if pd.isna(ga) or not ga >= 1:
                add(f"{w}.gamma_{p}", "JONSWAP peak enhancement must be >= 1", ga)
            sh = r[f"shape_{p}"]
            if sh not in SHAPES:
                add(f"{w}.shape_{p}", f"unknown spectrum shape (one of {list(SHAPES)})", sh)
        if present == 0:
            add(w, "no wave partition (all hm0 empty or 0)", None)
        ws, wd = r["wind_speed_ms"], r["wind_dir_deg"]
        if pd.isna(ws) or ws < 0:
            add(f"{w}.wind_speed_ms", "must be >= 0", ws)
        if pd.isna(wd) or not 0 <= wd < 360:
            add(f"{w}.wind_dir_deg", "direction must be in [0, 360) deg", wd)
        if pd.isna(r["sea_level_m"]):
            add(f"{w}.sea_level_m", "missing sea level", r["sea_level_m"])
        if "current_dir_deg" in df.columns and not pd.isna(r["current_dir_deg"]):
            if not 0 <= r["current_dir_deg"] < 360:
                add(f"{w}.current_dir_deg", "direction must be in [0, 360) deg", r["current_dir_deg"])
        if plans is not None:
            if r["plan"] not in plans:
                add(f"{w}.plan", f"unknown plan (plans: {sorted(plans)})", r["plan"])
            if events is not None:
                if r["event"] not in events:
                    add(f"{w}.event", f"unknown event (events: {sorted(events)})", r["event"])
                elif r["plan"] != events[r["event"]]["plan"]:
                    add(f"{w}.plan", f"event {r['event']} uses plan {events[r['event']]['plan']!r}", r["plan"])
            try:
                pd.Timestamp(r["start_time"])
            except (ValueError, TypeError):
                add(f"{w}.start_time", "not an ISO 8601 time", r["start_time"])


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
    problems = _schema_problems(cfg)
    structure_ok = not problems
    chk = _Checker(cfg)
    try:
        fill_defaults(cfg)
        _resolve_paths(cfg, Path(base_dir))
    except (KeyError, TypeError, AttributeError, ValueError):
        if structure_ok:
            raise
        raise ConfigError(problems) from None
    checks = (chk.ship_and_berth, chk.simulation, chk.load_tables, chk.berth_tables, chk.mooring,
              chk.events_and_hours, chk.catalog, chk.operability, chk.campaign)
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
