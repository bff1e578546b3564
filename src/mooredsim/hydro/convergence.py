"""Mesh convergence of the radiation coefficients (docs/hydro.md).

Compares the diagonal added mass and damping of Sway, Heave, Roll and Pitch of the
configured mesh with a finer one at a few wave periods, by the relative difference
``|c − c_fine| / max_T |c_fine|`` (the scale of each coefficient over the band, so that a
coefficient crossing zero does not blow up the ratio).
"""

from __future__ import annotations

import copy
import time

import numpy as np

from mooredsim.hydro.hull import build_ship_body
from mooredsim.hydro.sweep import solve_sweep

DOFS = ("Sway", "Heave", "Roll", "Pitch")


def radiation_at_periods(cfg: dict, panels_length: int, panels_girth: int, periods_s, spacing: str | None = None) -> dict:
    """Added mass and damping (diagonal, DOFS) of the hull meshed at the given resolution.

    Solved as the sweep solves them (lid above ``hydro.lid_omega_fraction`` × the first
    irregular frequency, deep water above ``hydro.deep_water_kh``), radiation only, one
    frequency at a time.  ``spacing`` overrides ``hydro.mesh.spacing``.
    """
    from mooredsim.hydro.database import sweep_options

    c = copy.deepcopy(cfg)
    c["hydro"]["mesh"] = {**c["hydro"]["mesh"], "panels_length": panels_length, "panels_girth": panels_girth}
    if spacing is not None:
        c["hydro"]["mesh"]["spacing"] = spacing
    sb = build_ship_body(c["ship"], c["hydro"], c["constants"])
    om = np.sort(2 * np.pi / np.asarray(periods_s, float))
    depth = float(c["berth"]["depth_lwl_m"]) + float(c["hydro"]["sea_level_m"])
    g = float(c["constants"]["g_m_s2"])
    omega_lid, deep_kh = sweep_options(c["hydro"], sb, g)
    t0, c0 = time.perf_counter(), time.process_time()
    ds = solve_sweep(sb.body.with_only_dofs(list(DOFS)), om, [0.0], water_depth=depth,
                     rho=c["constants"]["rho_kg_m3"], g=g, kochin=False, diffraction=False,
                     body_no_lid=sb.body_no_lid.with_only_dofs(list(DOFS)), omega_lid=omega_lid,
                     deep_water_kh=deep_kh)
    ds = ds.squeeze()
    out = {"n_panels": sb.n_panels, "n_lid_panels": sb.n_lid_panels, "omega": om,
           "run_time_s": time.perf_counter() - t0, "cpu_time_s": time.process_time() - c0}
    for d in DOFS:
        out[f"A_{d}"] = ds["added_mass"].sel(radiating_dof=d, influenced_dof=d).values
        out[f"B_{d}"] = ds["radiation_damping"].sel(radiating_dof=d, influenced_dof=d).values
    return out


def relative_differences(base: dict, ref: dict) -> dict:
    """``{dof: (max ΔA / max |A_ref|, max ΔB / max |B_ref|)}`` over the periods (fractions)."""
    out = {}
    for d in DOFS:
        ea = np.max(np.abs(base[f"A_{d}"] - ref[f"A_{d}"])) / np.max(np.abs(ref[f"A_{d}"]))
        eb = np.max(np.abs(base[f"B_{d}"] - ref[f"B_{d}"])) / np.max(np.abs(ref[f"B_{d}"]))
        out[d] = (float(ea), float(eb))
    return out


def convergence_table(cfg: dict, fine: tuple[int, int], periods_s=(5.0, 7.0, 10.0, 14.0, 20.0)) -> str:
    """Markdown table: largest relative difference default vs ``fine`` (panels_length, panels_girth)."""
    m = cfg["hydro"]["mesh"]
    base = radiation_at_periods(cfg, int(m["panels_length"]), int(m["panels_girth"]), periods_s)
    ref = radiation_at_periods(cfg, fine[0], fine[1], periods_s)
    lines = [f"default {m['panels_length']}×{m['panels_girth']}: {base['n_panels']} + {base['n_lid_panels']} lid panels "
             f"({base['cpu_time_s']:.0f} s CPU); fine {fine[0]}×{fine[1]}: {ref['n_panels']} + {ref['n_lid_panels']} "
             f"({ref['cpu_time_s']:.0f} s CPU); periods {', '.join(f'{p:g}' for p in periods_s)} s", "",
             "| dof | max ΔA / max A_fine | max ΔB / max B_fine |", "|---|---|---|"]
    for d, (ea, eb) in relative_differences(base, ref).items():
        lines.append(f"| {d} | {100 * ea:.2f} % | {100 * eb:.2f} % |")
    return "\n".join(lines)
