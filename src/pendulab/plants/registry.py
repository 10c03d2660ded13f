"""Plant kinds and presets: look-up by name with did-you-mean errors.

Presets are TOML data files under ``presets/<kind>/<name>.toml``; every value carries its
source (seed document table/equation, datasheet, or the reason it was chosen).
"""

from __future__ import annotations

import importlib

from ..errors import ParameterError, unknown
from .base import Plant
from .presets import Preset, get_preset, presets  # noqa: F401 - re-exported

__all__ = ["KINDS", "plant_kinds", "plant_class", "Preset", "presets", "get_preset", "get_plant"]

#: kind -> (module, class)
KINDS: dict[str, tuple[str, str]] = {
    "cartpole": ("cartpole", "CartPole"),
    "two-wheeled": ("two_wheeled", "TwoWheeled"),
    "reaction-wheel": ("reaction_wheel", "ReactionWheel"),
    "crane": ("crane", "Crane"),
    "furuta": ("furuta", "Furuta"),
}


def plant_kinds() -> tuple[str, ...]:
    """Names of the plant kinds."""
    return tuple(KINDS)


def plant_class(kind: str) -> type[Plant]:
    """The :class:`Plant` subclass of a kind."""
    if kind not in KINDS:
        raise unknown("plant", kind, tuple(KINDS))
    mod, cls = KINDS[kind]
    return getattr(importlib.import_module(f"pendulab.plants.{mod}"), cls)


def get_plant(
    kind: str,
    *,
    preset: str | None = None,
    overrides: dict[str, float] | None = None,
    form: str | None = None,
    input: str | None = None,
) -> Plant:
    """Build a plant from its kind, an optional preset and parameter overrides.

    Examples
    --------
    >>> plant = get_plant("furuta", preset="furuta/srv02-high-gear")
    >>> plant.state_names
    ('theta', 'alpha', 'theta_dot', 'alpha_dot')
    """
    cls = plant_class(kind)
    values: dict[str, float] = {}
    if preset is None:
        preset = cls.default_preset
    if preset is not None:
        p = get_preset(preset)
        if p.plant != kind:
            raise ParameterError(f"preset {preset!r} is for plant {p.plant!r}, not {kind!r}")
        values.update(p.values)
        form = form or p.form
    names = cls.params_type.field_names()
    for k in overrides or {}:
        if k not in names:
            raise unknown(f"{kind} parameter", k, names)
    values.update(overrides or {})
    params = cls.params_type(**values)
    return cls(params, form=form, input=input)
