"""silodem: a deterministic DEM simulator of granular silo discharge, from Python.

Driving (the Rust runner itself, through the extension module ``silodem._native``):

* ``Scene(x)`` / ``scene(x)``: a scene from a file, a preset name (``"tiny"``,
  ``"default"``, ``"paper"``), a TOML text or a dict, parsed and validated as
  ``silodem run`` does; a bad scene raises ``SceneError`` with the CLI's message
  (field, value, allowed range, line).
* ``run(scene, out, on_sample=None, ...)``: what ``silodem run SCENE --out OUT`` does
  (the same files, the same ``state_hash`` and ``run_hash``); returns the summary.
* ``resume(dir, ...)``: ``silodem resume DIR``.
* ``Simulation(scene)``: a run stepped from Python (``step(n)``, ``positions()``, ...).

Reading (pure Python: csv, json, numpy; pandas DataFrames when pandas is importable):
``read_run``, ``read_sweep``, ``read_fields``, ``read_dump``.
"""

from ._native import (
    WALL_KEY,
    RunError,
    Scene,
    SceneError,
    Simulation,
    __version__,
    preset_source,
    resume,
    run,
)
from .readers import RunData, Fields, read_dump, read_fields, read_run, read_sweep, read_table

__all__ = [
    "WALL_KEY",
    "RunError",
    "Scene",
    "SceneError",
    "Simulation",
    "__version__",
    "preset_source",
    "resume",
    "run",
    "scene",
    "RunData",
    "Fields",
    "read_dump",
    "read_fields",
    "read_run",
    "read_sweep",
    "read_table",
]


def scene(source):
    """A validated ``Scene`` from a path, a preset name, a TOML text or a dict."""
    return Scene(source)
