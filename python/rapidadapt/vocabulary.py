"""One name per experiment across every command (design.md §7, README "Control loop, scenarios and
the embedded executable").

Names are lowercase words joined by '_': the built-in scenarios (``policy_static``,
``preference_tjunction``, ...) and the reproduce targets, which take the name of the scenario they
run (``rapidadapt reproduce policy_static`` runs the ``policy_static`` scenario's experiment).
Every name is also accepted with '-' for '_' (``policy-static``), and old names stay accepted as
aliases (``preference-junction``); --help and --list show only the canonical names. A misspelt
name is refused with the closest canonical name ("did you mean ...?", the edit distance of
``rapidadapt-run``, ``_core.closest_name``).

The results folders keep their names: ``rapidadapt reproduce policy_static`` writes
``results/policy-static/`` as before (:func:`reproduce_folder`).
"""
from __future__ import annotations

from . import _core as core

# Reproduce targets whose canonical name is not their folder name with '_' for '-': the target
# runs a scenario of another name.
_RENAMED_TARGETS = {"preference-junction": "preference_tjunction"}


def underscored(name: str) -> str:
    """The '_' spelling of a name: ``policy-static`` -> ``policy_static``."""
    return name.replace("-", "_")


def suggestion(word: str, candidates: list[str]) -> str:
    """`` (did you mean 'NAME'?)`` for the candidate closest to `word`, or '' when none is close."""
    best = core.closest_name(underscored(word), candidates)
    return f" (did you mean '{best}'?)" if best else ""


def _folders() -> dict[str, str]:
    """Canonical reproduce target -> its results folder (the experiments' own target name), in the
    order of the experiments (the targets of 'all' first, then those run by name only)."""
    from .experiments import reproduce

    return {_RENAMED_TARGETS.get(folder, underscored(folder)): folder
            for folder in [*reproduce.TARGETS, *reproduce.EXTRA_TARGETS]}


def reproduce_targets(include_extra: bool = True) -> list[str]:
    """The canonical reproduce target names (without the by-name-only ones unless include_extra)."""
    from .experiments import reproduce

    folders = _folders()
    return [name for name, folder in folders.items() if include_extra or folder in reproduce.TARGETS]


def reproduce_aliases() -> dict[str, str]:
    """Old reproduce target names still accepted -> their canonical names (besides every name's '-'
    spelling, which is always accepted)."""
    return {underscored(old): new for old, new in _RENAMED_TARGETS.items()}


def reproduce_target(name: str) -> str:
    """The canonical reproduce target `name` stands for (itself, its '-' spelling, an alias or the
    target's folder name); ValueError naming the allowed targets (and the closest one) otherwise."""
    folders = _folders()
    key = underscored(name)
    if key in folders:
        return key
    aliases = reproduce_aliases()
    if key in aliases:
        return aliases[key]
    candidates = [*folders, *aliases]
    best = core.closest_name(key, candidates)
    hint = f" (did you mean '{aliases.get(best, best)}'?)" if best else ""
    raise ValueError(f"unknown experiment '{name}'{hint}: allowed are {', '.join(folders)}, all")


def reproduce_folder(target: str) -> str:
    """The results folder name of a reproduce target (canonical or any accepted spelling):
    ``policy_static`` -> ``policy-static`` (OUT/policy-static/, as the folders have always been)."""
    return _folders()[reproduce_target(target)]


def scenario_name(name: str) -> str:
    """The built-in scenario `name` stands for (itself, its '-' spelling or an alias); ValueError
    naming the built-in scenarios (and the closest one) otherwise. Files are not looked at: for a
    name or a file, pass it to the functions taking a scenario (ra.scenario, Scenario, Run)."""
    canonical = core.canonical_scenario_name(name)
    if canonical:
        return canonical
    best = core.closest_scenario_name(name)
    hint = f" (did you mean '{best}'?)" if best else ""
    raise ValueError(f"unknown scenario '{name}'{hint}: allowed are {', '.join(core.scenario_names())}")
