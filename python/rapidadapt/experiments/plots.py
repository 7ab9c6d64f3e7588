"""The thesis' figures, drawn from a RunResult (matplotlib, Agg backend: no display needed).
Every function writes one PNG and returns its path."""
from __future__ import annotations

from pathlib import Path
from typing import Any, Sequence

import numpy as np

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:  # the 'plots' extra is not installed: everything but drawing still works

    class _NoMatplotlib:
        def __getattr__(self, name: str) -> Any:
            raise ImportError("drawing plots needs matplotlib: pip install 'rapidadapt[plots]' "
                              "(or use --no-plots where the command has it)")

    plt = _NoMatplotlib()  # type: ignore[assignment]

from .. import _core as core  # noqa: E402
from .runs import BEHAVIOR_NAMES, RunResult, periods  # noqa: E402

COLORS = ("tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple")
STYLES = ("--", "-", ":", "-.")
REGION_COLORS = {"a": "#c6dbef", "e": "#eeeeee", "g": "#fdd0a2"}


def _save(fig: Any, path: Path) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _switch_lines(ax: Any, result: RunResult) -> None:
    rate = float(result.spec["rate_hz"])
    for p in periods(result.spec, len(result.log["time"]))[1:]:
        ax.axvline(p.begin / rate, color="k", lw=0.8, ls=":")


def learning_regions(result: RunResult) -> list[tuple[float, float, str]]:
    """The thesis' bar under Figs. 3.19-3.23: per teaching period, 'a' (first period) or 'g'
    while the new behavior's data are kept, then 'e' (insignificant: nothing kept)."""
    rate = float(result.spec["rate_hz"])
    kept = np.asarray(result.log["prior_kept"], dtype=bool)
    demonstrated = np.asarray(result.log["demonstrated"])
    out = []
    for k, p in enumerate(periods(result.spec, len(kept))):
        label = p.label if isinstance(p.label, int) else -1
        hits = np.flatnonzero(kept[p.begin:p.end] & (demonstrated[p.begin:p.end] == label))
        last = p.begin + (hits[-1] + 1 if hits.size else 0)
        out.append((p.begin / rate, last / rate, "a" if k == 0 else "g"))
        out.append((last / rate, p.end / rate, "e"))
    return [r for r in out if r[1] > r[0]]


def preference_counts(result: RunResult, path: Path, title: str, by_teaching_time: bool = False) -> Path:
    """Kept data per behavior (N_j^sig) over time, or over behavior execution time (Fig. 3.16)."""
    rate = float(result.spec["rate_hz"])
    t = np.asarray(result.log["time"])
    if by_teaching_time:
        t = np.cumsum(np.asarray(result.log["teaching"], dtype=float)) / rate
    fig, ax = plt.subplots(figsize=(7, 3.6))
    for j in range(result.counts.shape[1]):
        ax.plot(t, result.counts[:, j], STYLES[j % 4], color=COLORS[j], label=f"b{j + 1} {BEHAVIOR_NAMES[j]}")
    if not by_teaching_time:
        _switch_lines(ax, result)
    ax.set_xlabel("behavior execution time [s]" if by_teaching_time else "time [s]")
    ax.set_ylabel("kept data $N_j^{sig}$")
    ax.set_title(title)
    ax.legend(loc="best", fontsize=8)
    return _save(fig, path)


def confidence_change(result: RunResult, path: Path, title: str) -> Path:
    """E of every demonstration over time, on a log scale, with θ (Fig. 3.18)."""
    theta = float(result.spec["learner"]["rule"].get("theta", 1e-6))
    t = np.asarray(result.log["time"])
    e = np.asarray(result.log["prior_change"], dtype=float)
    d = np.asarray(result.log["demonstrated"])
    fig, ax = plt.subplots(figsize=(7, 3.6))
    for j in range(int(result.spec["learner"]["behaviors"])):
        mask = (d == j) & np.isfinite(e) & (e > 0)
        ax.semilogy(t[mask], e[mask], ".", ms=2, color=COLORS[j], label=f"$E$ for b{j + 1} {BEHAVIOR_NAMES[j]}")
    ax.axhline(theta, color="k", lw=1, label=f"θ = {theta:g}")
    _switch_lines(ax, result)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("change of confidence $E$")
    ax.set_title(title)
    ax.legend(loc="lower right", fontsize=8)
    return _save(fig, path)


def belief(result: RunResult, path: Path, title: str, xlim: Sequence[float] | None = None) -> Path:
    """Bel(B) over time with the a/e/g regions as a bar beneath (Figs. 3.19, 3.21-3.23)."""
    t = np.asarray(result.log["time"])
    prior = np.asarray(result.log["prior"])
    fig, (ax, bar) = plt.subplots(2, 1, figsize=(7, 4), sharex=True, gridspec_kw={"height_ratios": [8, 1]})
    for j in range(prior.shape[1]):
        ax.plot(t, prior[:, j], STYLES[j % 4], color=COLORS[j], label=f"Bel(B=b{j + 1}) {BEHAVIOR_NAMES[j]}")
    _switch_lines(ax, result)
    ax.set_ylim(0, 1)
    ax.set_ylabel("probability")
    ax.set_title(title)
    ax.legend(loc="center right", fontsize=8)
    for start, end, kind in learning_regions(result):
        bar.axvspan(start, end, color=REGION_COLORS[kind])
        if xlim is None or (start < xlim[1] and end > xlim[0]):
            mid = (max(start, xlim[0]) + min(end, xlim[1])) / 2 if xlim else (start + end) / 2
            bar.text(mid, 0.5, kind, ha="center", va="center", fontsize=9)
    bar.set_yticks([])
    bar.set_xlabel("time [s]")
    if xlim:
        bar.set_xlim(*xlim)
    return _save(fig, path)


def cpt_of_sensor(result: RunResult, sensor: int, path: Path, title: str) -> Path:
    """P(S_i = near | B) over time and the kept data of the sensor's near store (Fig. 4.6)."""
    fig, (ax, cnt) = plt.subplots(2, 1, figsize=(7, 5), sharex=True)
    for j in range(result.cpts.shape[2]):
        ax.plot(result.cpt_times, result.cpts[:, sensor, j, 0], STYLES[j % 4], color=COLORS[j],
                label=f"P(s{sensor + 1}=near | {BEHAVIOR_NAMES[j]})")
        cnt.plot(result.cpt_times, result.store_counts[:, sensor, 0, j], STYLES[j % 4], color=COLORS[j],
                 label=f"kept '{BEHAVIOR_NAMES[j]}' in (s{sensor + 1}, near)")
    for a in (ax, cnt):
        _switch_lines(a, result)
        a.legend(loc="best", fontsize=7)
    ax.set_ylim(0, 1)
    ax.set_ylabel("CPT entry")
    ax.set_title(title)
    cnt.set_ylabel("data in the store")
    cnt.set_xlabel("time [s]")
    return _save(fig, path)


def integrated_belief(result: RunResult, path: Path, title: str, window_s: float = 2.0) -> Path:
    """Bel(B | sensors) averaged over a sliding window: the behavior probabilities the robot acts
    on, integrated over the states it visits (Figs. 4.7, 4.11)."""
    rate = float(result.spec["rate_hz"])
    t = np.asarray(result.log["time"])
    b = np.asarray(result.log["belief"])
    w = max(1, int(round(window_s * rate)))
    kernel = np.ones(w) / w
    fig, ax = plt.subplots(figsize=(7, 3.6))
    for j in range(b.shape[1]):
        ax.plot(t, np.convolve(b[:, j], kernel, mode="same"), STYLES[j % 4], color=COLORS[j],
                label=f"Bel(B={BEHAVIOR_NAMES[j]})")
    _switch_lines(ax, result)
    ax.set_ylim(0, 1)
    ax.set_xlabel("time [s]")
    ax.set_ylabel(f"probability ({window_s:g} s average)")
    ax.set_title(title)
    ax.legend(loc="best", fontsize=8)
    return _save(fig, path)


def sensor_change(result: RunResult, sensor: int, state: int, path: Path, title: str) -> Path:
    """E of the proposition (sensor, state) at every demonstration that visited it (Fig. 4.8)."""
    theta = float(result.spec["learner"]["rule"].get("theta", 1e-6))
    t = np.asarray(result.log["time"])
    e = np.asarray(result.log["change"])[:, sensor]
    visited = np.asarray(result.log["states"])[:, sensor] == state
    d = np.asarray(result.log["demonstrated"])
    fig, ax = plt.subplots(figsize=(7, 3.6))
    for j in range(int(result.spec["learner"]["behaviors"])):
        mask = visited & (d == j) & np.isfinite(e) & (e > 0)
        ax.semilogy(t[mask], e[mask], ".", ms=3, color=COLORS[j], label=f"{BEHAVIOR_NAMES[j]} demonstrated")
    ax.axhline(theta, color="k", lw=1, label=f"θ = {theta:g}")
    _switch_lines(ax, result)
    ax.set_xlabel("time [s]")
    ax.set_ylabel(f"E of (s{sensor + 1} = near)")
    ax.set_title(title)
    ax.legend(loc="best", fontsize=8)
    return _save(fig, path)


def trajectory(result: RunResult, path: Path, title: str, begin: int = 0, end: int | None = None,
               scale: float = 60.0, margin: int = 8) -> Path:
    """The robot's path over ticks [begin, end) on the arena as the world renders it (Figs. 4.9, 4.10)."""
    import json

    world = core.Scenario.from_json(json.dumps({**result.spec, "duration_s": 0.0})).world
    background = world.render(scale=scale, margin=margin, rays=False, trail=False, regions=True)
    x0, y0, x1, y1 = world.arena.bounds
    pad = margin / scale
    pose = np.asarray(result.log["pose"], dtype=float)[begin:end]
    t = np.asarray(result.log["time"], dtype=float)[begin:end]
    fig, ax = plt.subplots(figsize=(6.5, 6.5 * (y1 - y0 + 2 * pad) / (x1 - x0 + 2 * pad) + 0.5))
    ax.imshow(background, extent=(x0 - pad, x1 + pad, y0 - pad, y1 + pad), origin="upper")
    if len(pose):
        # a restart (trial over) puts the robot back: break the line there
        jumps = np.flatnonzero(np.hypot(np.diff(pose[:, 0]), np.diff(pose[:, 1])) > 0.5) + 1
        for seg in np.split(np.arange(len(pose)), jumps):
            ax.plot(pose[seg, 0], pose[seg, 1], color="tab:blue", lw=0.6, alpha=0.5)
        dots = ax.scatter(pose[:, 0], pose[:, 1], c=t, s=1.5, cmap="viridis")
        ax.plot(pose[0, 0], pose[0, 1], "go", ms=6, label="start")
        ax.plot(pose[-1, 0], pose[-1, 1], "rs", ms=6, label="end")
        fig.colorbar(dots, ax=ax, label="time [s]", shrink=0.8)
        ax.legend(loc="upper right", fontsize=8)
    ax.set_xlim(x0 - pad, x1 + pad)
    ax.set_ylim(y0 - pad, y1 + pad)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(title)
    return _save(fig, path)


def lines(xs: Sequence[float], series: dict[str, Sequence[float]], path: Path, title: str, xlabel: str, ylabel: str,
          logx: bool = False, logy: bool = False) -> Path:
    """A plain line plot (rapidness against frequency, Fig. 3.24)."""
    fig, ax = plt.subplots(figsize=(6, 3.6))
    for k, (name, ys) in enumerate(series.items()):
        ax.plot(xs, ys, "o" + STYLES[k % 4], color=COLORS[k % len(COLORS)], label=name)
    if logx:
        ax.set_xscale("log")
    if logy:
        ax.set_yscale("log")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.legend(loc="best", fontsize=8)
    return _save(fig, path)
