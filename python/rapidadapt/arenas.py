"""Where the built-in arena files live.

Installed, they sit in the package (``rapidadapt/arenas/*.json``); run from a source checkout with
``PYTHONPATH=python`` they are the repository's top-level ``arenas/`` folder. ``World("t_junction")``
looks here first.
"""
from __future__ import annotations

from pathlib import Path
from typing import List

_HERE = Path(__file__).resolve().parent


def directory() -> Path:
    """The folder holding the built-in arenas' JSON files."""
    installed = _HERE / "arenas"
    if installed.is_dir():
        return installed
    source = _HERE.parents[1] / "arenas"
    if source.is_dir():
        return source
    return installed


def path(name: str) -> Path:
    """The JSON file of a built-in arena, e.g. ``path("t_junction")``."""
    return directory() / f"{name}.json"


def names() -> List[str]:
    """Names of the built-in arenas."""
    from . import _core

    return list(_core.arena_names())
