"""What results.md says about the run: the machine and the versions of everything measured."""
from __future__ import annotations

import os
import platform
from importlib import metadata

# (import name, distribution name) of every anchor any bench module may compare against.
ANCHORS = [("numpy", "numpy"), ("scipy", "scipy"), ("mpmath", "mpmath"), ("river", "river"),
           ("matplotlib", "matplotlib"), ("pgmpy", "pgmpy"), ("pyAgrum", "pyAgrum"), ("Box2D", "box2d")]


def cpu_model() -> str:
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def memory_gib() -> str:
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemTotal:"):
                    return f"{int(line.split()[1]) / 2**20:.1f} GiB"
    except OSError:
        pass
    return "unknown"


def load_average() -> str:
    try:
        return " / ".join(f"{v:.2f}" for v in os.getloadavg())
    except OSError:
        return "unknown"


def machine() -> list[tuple[str, str]]:
    usable = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    return [
        ("CPU", cpu_model()),
        ("cores", f"{os.cpu_count()} logical, {usable} usable by this process"),
        ("memory", memory_gib()),
        ("load average at start (1/5/15 min)", load_average()),
        ("OS", platform.platform()),
        ("Python", platform.python_version()),
    ]


def distribution_version(dist: str) -> str:
    try:
        return metadata.version(dist)
    except metadata.PackageNotFoundError:
        return "not installed"


def versions() -> list[tuple[str, str]]:
    try:
        import rapidadapt
        # where it was imported from, without the machine's absolute path
        where = "installed package" if "site-packages" in rapidadapt.__file__ else "source checkout (PYTHONPATH)"
        ours = f"{rapidadapt.__version__} ({where})"
    except ImportError as e:
        ours = f"not importable: {e}"
    return [("rapidadapt", ours)] + [(dist, distribution_version(dist)) for _, dist in ANCHORS]
