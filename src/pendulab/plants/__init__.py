"""The plant library: one module per plant, physics derived once from each Lagrangian.

Use :func:`pendulab.plants.registry.get_plant` to build a plant by kind and preset.
"""

from __future__ import annotations

from typing import Any

__all__ = ["get_plant", "plant_kinds"]


def __getattr__(name: str) -> Any:
    if name in __all__:
        from . import registry

        return getattr(registry, name)
    raise AttributeError(name)
