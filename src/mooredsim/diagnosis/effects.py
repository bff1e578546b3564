"""System effects of the diagnosis library.

* ``fender_hysteresis`` lives with the other mooring changes in
  :mod:`mooredsim.effects.mooring_changes`; it is re-exported here for the diagnosis
  code that imports it from this module.
* ``fender_coulomb_friction`` — the smoothed Coulomb law of the fender faces with both
  of its parameters: the friction coefficient ``mu`` (as ``fender_friction``) and the
  regularisation speed ``v_reg_ms`` of ``F_t = −μ R tanh(|v_t| / v_reg) v_t/|v_t|``
  (:mod:`mooredsim.mooring.fenders`; the berth default is ``berth.fender_v_reg_ms``).
  ``v_reg`` sets how "dry" the law is: for |v_t| ≫ v_reg it is Coulomb's constant
  μR, for |v_t| ≪ v_reg a viscous damper μR/v_reg that lets the ship creep instead of
  sticking (Olsson et al. 1998, "Friction models and friction compensation", Eur. J.
  Control 4(3), §3).  It is the calibratable form of the ``fender_friction`` candidate:
  a stick–slip (Stribeck) friction in the data is approached by a higher μ and a
  smaller v_reg.  The same ``v_reg`` regularises the fenders' loading/unloading
  switch of the hysteresis.
* ``fender_stick_slip`` — a friction law that can *stick*: Stribeck friction with
  stiction at each fender face (StateEffect; Olsson, Åström, Canudas de Wit, Gäfvert &
  Lischinsky 1998, "Friction models and friction compensation", Eur. J. Control 4(3),
  §2.3 and Eq. 7, the Gaussian Stribeck curve; van der Molen, Ligteringen, van der
  Lem & de Waal 2016 / fender friction of moored ships limiting surge).  Per fender i
  and tangential direction (x along the hull, z vertical) of the contact point's
  velocity v: ``F = −w_i F_d [1 + (r − 1) exp(−(v/v_s)²)] tanh(v/v_reg)``, with
  ``F_d = μ_d N`` the total dynamic friction force (N, the strength), ``r = μ_s/μ_d``
  the stiction ratio, ``v_s`` the Stribeck speed (m/s) and ``v_reg`` a small
  regularisation speed (m/s) below which the face sticks (a stiff viscous branch).  The
  force is shared among the fenders of ``berth.fenders_table`` in proportion to their
  rated reactions ``w_i`` (Σ w_i = 1), at their contact points on the starboard
  side (``y_B = −B/2``), x and z from the CoG (``ship.midship_x_m`` and the
  database's ``cog_ship_frame``, z above LWL at the draught ``ship.draught_m``); each
  adds the moment r_i × F_i.  The normal force is constant (the mean reaction; the
  reaction's slow variation is neglected).
"""

from __future__ import annotations

import dataclasses

import numba
import numpy as np

from mooredsim import versions
from mooredsim.effects.base import StateEffect, SystemEffect
from mooredsim.effects.mooring_changes import FENDER_HYSTERESIS, apply_fender_friction, apply_fender_hysteresis
from mooredsim.effects.registry import register

__all__ = ["FENDER_COULOMB_FRICTION", "FENDER_HYSTERESIS", "FENDER_STICK_SLIP", "apply_fender_coulomb_friction",
           "apply_fender_hysteresis", "fender_stick_slip_force"]


def apply_fender_coulomb_friction(system, ctx, params):
    """Set μ of the fender faces (all, or per fender) and the regularisation speed (m/s)."""
    p = dict(params)
    v_reg = p.pop("v_reg_ms", None)
    out = apply_fender_friction(system, ctx, p)
    if v_reg is not None:
        if not float(v_reg) > 0.0:
            raise ValueError(f"simulation.effects.fender_coulomb_friction.v_reg_ms must be > 0 m/s, got {v_reg}")
        out = dataclasses.replace(out, fender_v_reg=float(v_reg))
    meta = dict(out.meta)
    if meta.get("system_effects"):
        last = dict(meta["system_effects"][-1])
        last.update(effect="fender_coulomb_friction", **({"v_reg_ms": float(v_reg)} if v_reg is not None else {}))
        meta["system_effects"] = list(meta["system_effects"][:-1]) + [last]
        out = dataclasses.replace(out, meta=meta)
    return out


FENDER_COULOMB_FRICTION = register(SystemEffect(
    name="fender_coulomb_friction", version=f"diagnosis{versions.DIAGNOSIS}-1",
    description="smoothed Coulomb friction of the fender faces: coefficient and regularisation speed",
    schema={"type": "object", "properties": {
        "mu": {"type": ["number", "null"], "minimum": 0, "maximum": 1.5},
        "v_reg_ms": {"type": ["number", "null"], "exclusiveMinimum": 0, "maximum": 1.0},
        "per_fender": {"type": "object", "additionalProperties": {"type": "number", "minimum": 0, "maximum": 1.5}}},
        "additionalProperties": False},
    defaults={"mu": 0.2, "v_reg_ms": None, "per_fender": {}}, apply=apply_fender_coulomb_friction), replace=True)


#: defaults of ``fender_stick_slip`` (the candidate's, chosen from the friction
#: literature, not from any synthetic truth): dynamic friction force F_d (N), stiction
#: ratio μ_s/μ_d (1.5: rubber on wet steel, static 0.3–0.45 against dynamic 0.2–0.3),
#: Stribeck speed 1 cm/s, regularisation 2 mm/s (the library's stability bound at
#: dt = 0.2 s, signatures.LIBRARY note)
FENDER_STICK_SLIP_DEFAULTS = {"dynamic_force_N": 5.0e4, "stiction_ratio": 1.5, "stribeck_velocity_ms": 0.01,
                              "v_reg_ms": 0.002}


def _stick_slip_pack(ctx, params):
    """p = (F_d, r, v_s, v_reg, b, n, x_1..x_n, z_1..z_n, w_1..w_n), lengths in m from the CoG."""
    from mooredsim.config.tables import table

    p = {**FENDER_STICK_SLIP_DEFAULTS, **(params or {})}
    for k in ("stiction_ratio",):
        if not float(p[k]) >= 1.0:
            raise ValueError(f"simulation.effects.fender_stick_slip.{k} must be >= 1, got {p[k]}")
    cfg = ctx.config
    ship = cfg["ship"]
    fend = table(cfg, "berth", "fenders_table")
    cog = np.asarray(ctx.hydro.attrs.get("cog_ship_frame", [0.0, 0.0, float(ship["draught_m"])]), float)
    x_g = float(ship.get("midship_x_m", 0.0)) + float(cog[0])
    z_g = float(cog[2]) - float(ship["draught_m"])  # CoG above the still water at the draught (as mooring.layout)
    x = fend["x_m"].to_numpy(float) - x_g
    z = fend["z_m"].to_numpy(float) - z_g
    w = fend["rated_reaction_kN"].to_numpy(float)
    w = w / w.sum()
    head = [p["dynamic_force_N"], p["stiction_ratio"], p["stribeck_velocity_ms"], p["v_reg_ms"],
            0.5 * float(ship["beam_m"]), float(len(x))]
    return np.concatenate([np.array(head, float), x, z, w])


@numba.njit(cache=True)
def fender_stick_slip_force(t, pos, vel, p, out):
    """Stribeck friction with stiction at each fender contact (module docstring).

    Contact point i is r_i = (x_i, −b, z_i) from the CoG; its tangential velocities are
    ``v_x + z_i θ̇ + b ψ̇`` and ``v_z − b φ̇ − x_i θ̇`` (ω × r, small angles); the force
    F_i = (F_x, 0, F_z) adds the moments r_i × F_i = (−b F_z, z_i F_x − x_i F_z, b F_x).
    """
    fd = p[0]
    r = p[1]
    vs = p[2]
    vreg = p[3]
    b = p[4]
    n = int(p[5])
    for i in range(n):
        a = p[6 + i]
        c = p[6 + n + i]
        w = p[6 + 2 * n + i]
        vx = vel[0] + c * vel[4] + b * vel[5]
        vz = vel[2] - b * vel[3] - a * vel[4]
        fx = -w * fd * (1.0 + (r - 1.0) * np.exp(-(vx / vs) ** 2)) * np.tanh(vx / vreg)
        fz = -w * fd * (1.0 + (r - 1.0) * np.exp(-(vz / vs) ** 2)) * np.tanh(vz / vreg)
        out[0] += fx
        out[2] += fz
        out[3] += -b * fz
        out[4] += c * fx - a * fz
        out[5] += b * fx


FENDER_STICK_SLIP = register(StateEffect(
    name="fender_stick_slip", version=f"diagnosis{versions.DIAGNOSIS}-1",
    description="Stribeck friction with stiction at each fender face (stick-slip), shared by rated reaction",
    schema={"type": "object", "properties": {
        "dynamic_force_N": {"type": "number", "minimum": 0},
        "stiction_ratio": {"type": "number", "minimum": 1, "maximum": 5},
        "stribeck_velocity_ms": {"type": "number", "exclusiveMinimum": 0, "maximum": 1.0},
        "v_reg_ms": {"type": "number", "exclusiveMinimum": 0, "maximum": 0.1}}, "additionalProperties": False},
    defaults=dict(FENDER_STICK_SLIP_DEFAULTS), force_func=fender_stick_slip_force, pack=_stick_slip_pack),
    replace=True)
