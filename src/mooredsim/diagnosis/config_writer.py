"""Enable an effect with a one-line change of a YAML config file.

``mooredsim add-effect NAME [--strength S] --config FILE`` calls :func:`add_effect`.
The file is edited as text, so comments and layout survive: the effect becomes one
line ``NAME: {param: value}`` in the block mapping ``simulation.effects`` (replacing
an existing entry of the same name, single- or multi-line).  When the file has no
``simulation.effects`` block (e.g. a fresh overlay for ``snakemake --configfile``,
which merges mappings recursively), the block is added.  The result is parsed back
and must equal the old content with only ``simulation.effects.NAME`` changed, or
nothing is written.
"""

from __future__ import annotations

import copy
import re
from pathlib import Path

import yaml

from mooredsim.io.atomic import atomic_path


class ConfigEditError(ValueError):
    """The file cannot be edited safely (flow-style block, YAML errors…)."""


def _indent(line: str) -> int:
    return len(line) - len(line.lstrip(" "))


def _is_content(line: str) -> bool:
    s = line.strip()
    return bool(s) and not s.startswith("#")


def effect_line(name: str, params: dict | None, indent: int) -> str:
    """``<indent>name: {k: v, …}`` (YAML flow mapping; ``{}`` for defaults)."""
    if not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", name):
        raise ConfigEditError(f"effect name {name!r} is not a plain identifier")
    body = yaml.safe_dump(params or {}, default_flow_style=True, sort_keys=True).strip()
    return " " * indent + f"{name}: {body}\n"


def _block_end(lines: list[str], start: int, indent: int) -> int:
    """Index after the last line belonging to the block whose key is at ``start``."""
    j = start + 1
    while j < len(lines):
        if _is_content(lines[j]) and _indent(lines[j]) <= indent:
            break
        j += 1
    # trailing blank/comment lines belong to what follows
    while j > start + 1 and not _is_content(lines[j - 1]):
        j -= 1
    return j


def add_effect(path, name: str, params: dict | None = None) -> str:
    """Enable effect ``name`` with ``params`` in the YAML file ``path``; return the line.

    Creates the file if it does not exist.  Raises :class:`ConfigEditError` when the
    edit cannot be made on one line of a block mapping.
    """
    path = Path(path)
    text = path.read_text() if path.exists() else ""
    try:
        old = yaml.safe_load(text) if text.strip() else {}
    except yaml.YAMLError as err:
        raise ConfigEditError(f"{path}: not valid YAML ({err})") from None
    old = old or {}
    if not isinstance(old, dict):
        raise ConfigEditError(f"{path}: top level is not a mapping")
    lines = text.splitlines(keepends=True)
    if lines and not lines[-1].endswith("\n"):
        lines[-1] += "\n"
    sim = next((i for i, line in enumerate(lines) if re.match(r"^simulation\s*:\s*(#.*)?$", line)), None)
    if sim is None:
        if "simulation" in old:
            raise ConfigEditError(f"{path}: 'simulation' is not a block mapping; edit it by hand")
        new_line = effect_line(name, params, 4)
        lines += ["simulation:\n", "  effects:\n", new_line]
    else:
        sim_end = _block_end(lines, sim, 0)
        eff = None
        for i in range(sim + 1, sim_end):
            m = re.match(r"^(\s+)effects\s*:(.*)$", lines[i])
            if m and _indent(lines[i]) > 0:
                eff = i
                rest = m.group(2).split("#")[0].strip()
                break
        if eff is None:
            child = next((_indent(line) for line in lines[sim + 1:sim_end] if _is_content(line)), 2)
            new_line = effect_line(name, params, 2 * child)
            lines[sim_end:sim_end] = [" " * child + "effects:\n", new_line]
        else:
            ind = _indent(lines[eff])
            if rest:
                raise ConfigEditError(
                    f"{path}, line {eff + 1}: simulation.effects is written inline ({rest}); "
                    "make it a block mapping (one effect per line) first")
            eff_end = _block_end(lines, eff, ind)
            entries = [i for i in range(eff + 1, eff_end) if _is_content(lines[i])]
            child = _indent(lines[entries[0]]) if entries else ind + 2
            new_line = effect_line(name, params, child)
            existing = next((i for i in entries if _indent(lines[i]) == child and
                             re.match(rf"^\s*{re.escape(name)}\s*:", lines[i])), None)
            if existing is not None:
                end = _block_end(lines, existing, child)
                lines[existing:end] = [new_line]
            else:
                lines[eff_end:eff_end] = [new_line]
    new_text = "".join(lines)
    new = yaml.safe_load(new_text)
    expect = copy.deepcopy(old)
    expect.setdefault("simulation", {})
    if expect["simulation"] is None:
        expect["simulation"] = {}
    effects = expect["simulation"].get("effects") or {}
    effects[name] = dict(params or {})
    expect["simulation"]["effects"] = effects
    got_eff = {k: (v or {}) for k, v in (new.get("simulation", {}).get("effects") or {}).items()}
    exp_eff = {k: (v or {}) for k, v in effects.items()}
    new_cmp = copy.deepcopy(new)
    new_cmp["simulation"]["effects"] = got_eff
    expect["simulation"]["effects"] = exp_eff
    if new_cmp != expect:
        raise ConfigEditError(f"{path}: the edit would change more than simulation.effects.{name}; edit by hand")
    with atomic_path(path) as tmp:
        tmp.write_text(new_text)
    return new_line.strip()
