"""Python conveniences on the C++ ControlLoop: run(seconds) with a progress bar, and scenario()."""
from __future__ import annotations

import sys

import numpy as np

from . import _core

_CHUNKS = 50  # progress bar resolution


def run(self: _core.ControlLoop, seconds: float, progress: bool | None = None) -> dict[str, np.ndarray]:
    """Runs `seconds` of simulated time; returns the log of those ticks (one numpy array per field).

    A progress bar (rapidadapt.progress) goes to stderr for long runs on a terminal (or when
    progress=True)."""
    if not (seconds >= 0):
        raise ValueError(f"seconds = {seconds} is not allowed: it must be >= 0")
    ticks = int(round(seconds * self.rate_hz))
    if progress is None:
        progress = sys.stderr.isatty() and (ticks > 1_000_000 or self.pacing == "realtime" and seconds > 5)
    if not progress or ticks < _CHUNKS:
        return self.run_ticks(ticks)
    from .progress import Bar

    parts = []
    done = 0
    with Bar(ticks, "ticks", enabled=True, unit="tick") as bar:
        for k in range(1, _CHUNKS + 1):
            step = ticks * k // _CHUNKS - done
            parts.append(self.run_ticks(step))
            done += step
            bar.set(done)
    return {key: np.concatenate([p[key] for p in parts]) for key in parts[0]}


_core.ControlLoop.run = run


def scenario(name_or_path: str, *, seed: int | None = None, duration_s: float | None = None,
             rate_hz: float | None = None) -> _core.ControlLoop:
    """A ready control loop for a built-in scenario (see scenario_names()) or a JSON scenario file.
    The loop keeps its scenario (world, learner, teacher) alive: loop.world, loop.teacher."""
    return _core.Scenario(name_or_path, seed=seed, duration_s=duration_s, rate_hz=rate_hz).loop
