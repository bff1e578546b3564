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
"""

from __future__ import annotations

import dataclasses

from mooredsim import versions
from mooredsim.effects.base import SystemEffect
from mooredsim.effects.mooring_changes import FENDER_HYSTERESIS, apply_fender_friction, apply_fender_hysteresis
from mooredsim.effects.registry import register

__all__ = ["FENDER_COULOMB_FRICTION", "FENDER_HYSTERESIS", "apply_fender_coulomb_friction",
           "apply_fender_hysteresis"]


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
