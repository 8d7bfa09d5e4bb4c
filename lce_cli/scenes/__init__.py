"""Scenes: one module per scene of the paper (geometry, regions, constraints, quantities).

A scene module provides ``build(case) -> Scene`` and ``analyse(scene, case, recorder) ->
SceneResult``.  Adding a scene means one module here, one case in cases/ and one regression
test.
"""

from __future__ import annotations

import importlib
from types import ModuleType

SCENE_MODULES = {
    "cuboid": "lce_cli.scenes.cuboid",
    "microvalve": "lce_cli.scenes.microvalve",
    "wrinkling": "lce_cli.scenes.wrinkling",
    "bilayer": "lce_cli.scenes.bilayer",
    "mesh": "lce_cli.scenes.mesh",
}


def get_scene(name: str) -> ModuleType:
    """The module implementing a scene; a scene not built yet is a clear error."""
    if name not in SCENE_MODULES:
        raise KeyError(f"unknown scene {name!r}; known: {', '.join(SCENE_MODULES)}")
    try:
        return importlib.import_module(SCENE_MODULES[name])
    except ModuleNotFoundError as error:
        if error.name == SCENE_MODULES[name]:
            raise NotImplementedError(f"scene {name!r} is not implemented yet") from error
        raise
