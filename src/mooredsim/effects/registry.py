"""The registry of physical effects (see :mod:`mooredsim.effects.base`).

Built-in effects live in the modules listed in :data:`BUILTIN_MODULES`; each module
calls :func:`register` at import.  A user's own module is named in the config
(``simulation.user_effect_modules``) and imported by :func:`load_modules`; it
registers its effects the same way.  The solver asks the registry for the effects
named in ``simulation.effects``; it never imports an effect directly.
"""

from __future__ import annotations

import importlib

import jsonschema

from .base import Effect

BUILTIN_MODULES = (
    "mooredsim.effects.first_order_waves",
    "mooredsim.effects.slow_drift",
    "mooredsim.effects.wind",
    "mooredsim.effects.long_waves",
    "mooredsim.effects.roll_damping",
    "mooredsim.effects.current",
    "mooredsim.effects.mooring_changes",
    "mooredsim.diagnosis.effects",
)

_REGISTRY: dict[str, Effect] = {}
_loaded_builtins = False


class EffectError(ValueError):
    """An unknown effect, or effect parameters that do not match its schema."""


def register(effect: Effect, *, replace: bool = False) -> Effect:
    """Register ``effect`` under ``effect.name``; refuse a silent redefinition."""
    if effect.name in _REGISTRY and not replace and _REGISTRY[effect.name] is not effect:
        raise EffectError(f"effect {effect.name!r} is already registered")
    _REGISTRY[effect.name] = effect
    return effect


def _load_builtins() -> None:
    global _loaded_builtins
    if _loaded_builtins:
        return
    for mod in BUILTIN_MODULES:
        try:
            importlib.import_module(mod)
        except ModuleNotFoundError as err:
            if err.name != mod:
                raise
    _loaded_builtins = True


def load_modules(names) -> None:
    """Import user effect modules by dotted name; each registers its effects."""
    for name in names or ():
        try:
            importlib.import_module(name)
        except ModuleNotFoundError as err:
            raise EffectError(
                f"simulation.user_effect_modules: cannot import {name!r} ({err})"
            ) from None


def get(name: str) -> Effect:
    _load_builtins()
    try:
        return _REGISTRY[name]
    except KeyError:
        raise EffectError(
            f"simulation.effects: unknown effect {name!r}; available: {', '.join(sorted(_REGISTRY))}"
        ) from None


def available() -> list[str]:
    _load_builtins()
    return sorted(_REGISTRY)


def resolve(effects_cfg: dict, user_modules=()) -> list[tuple[Effect, dict]]:
    """Effects named in the config with validated, default-filled parameters.

    ``effects_cfg`` maps an effect name to its parameter mapping (``{}`` or ``None``
    for defaults).  Raises :class:`EffectError` naming the effect and the parameter.
    """
    load_modules(user_modules)
    out = []
    for name, params in (effects_cfg or {}).items():
        eff = get(name)
        p = eff.resolve(params)
        try:
            jsonschema.validate(p, eff.schema)
        except jsonschema.ValidationError as err:
            where = ".".join(str(x) for x in err.absolute_path) or "(parameters)"
            raise EffectError(
                f"simulation.effects.{name}.{where}: {err.message}"
            ) from None
        out.append((eff, p))
    return out
