"""The thesis' figures, drawn from a RunResult (matplotlib, Agg backend: no display needed).
Every function writes one PNG and returns its path."""
from __future__ import annotations

import dataclasses
import math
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
REGION_NAMES = {"a": "learning (data kept)", "g": "adaptation (new behavior's data kept)", "e": "insignificant (nothing kept)"}


def _title(ax: Any, text: str, width: int = 64) -> None:
    """A title wrapped onto as many lines as it needs, so that it is never clipped."""
    import textwrap

    ax.set_title("\n".join(textwrap.wrap(text, width)), fontsize=10)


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
    else:
        # the thesis' shaded region: from the change until the new behavior's data stop being kept
        teaching = np.cumsum(np.asarray(result.log["teaching"], dtype=float)) / rate
        for k, (p, s) in enumerate(zip(periods(result.spec, len(t))[1:], result.switches)):
            start = teaching[p.begin - 1] if p.begin > 0 else 0.0
            if math.isfinite(s.settle_teaching_s):
                ax.axvspan(start, start + s.settle_teaching_s, color=REGION_COLORS["g"], alpha=0.8,
                           label=f"adaptation to {s.to}: its data kept ({s.settle_teaching_s:.2f} s)" if k == 0 else None)
    ax.set_xlabel("behavior execution time [s]" if by_teaching_time else "time [s]")
    ax.set_ylabel("kept data $N_j^{sig}$")
    _title(ax, title)
    ax.legend(loc="best", fontsize=8)
    return _save(fig, path)


def thesis_change(result: RunResult) -> np.ndarray:
    """The thesis' E_j = |C_j[t] - C_j[t-1]| (Eq. 3.14) of every demonstration, j the demonstrated
    behavior, from the kept data before the tick (alpha = 1 + counts); nan where nothing was taught."""
    u = float(result.spec["learner"]["rule"].get("u", 0.5))
    d = np.asarray(result.log["demonstrated"], dtype=np.int32)
    before = np.vstack([np.zeros((1, result.counts.shape[1])), result.counts[:-1]])
    out = np.full(len(d), np.nan)
    taught = np.flatnonzero(d >= 0)
    if taught.size:
        change = core.confidence_change(np.ascontiguousarray(1.0 + np.round(before[taught])), np.ascontiguousarray(d[taught]), u)
        out[taught] = np.abs(change[np.arange(taught.size), d[taught]])
    return out


def confidence_change(result: RunResult, path: Path, title: str) -> Path:
    """The change of confidence of every demonstration over time, on a log scale, with θ (Fig. 3.18):
    the E the rule tests (criterion 'decision': max_k |ΔC_k|; 'observed': the thesis' |ΔC_j|) and
    the thesis' E_j beside it."""
    rule = result.spec["learner"]["rule"]
    theta = float(rule.get("theta", 1e-6))
    criterion = rule.get("criterion", "decision")
    t = np.asarray(result.log["time"])
    e = np.asarray(result.log["prior_change"], dtype=float)
    ej = thesis_change(result)
    d = np.asarray(result.log["demonstrated"])
    fig, ax = plt.subplots(figsize=(8.5, 3.8))
    for j in range(int(result.spec["learner"]["behaviors"])):
        mask = (d == j) & np.isfinite(e) & (e > 0)
        label = "max$_k$|ΔC$_k$|" if criterion == "decision" else "|ΔC$_j$|"
        ax.semilogy(t[mask], e[mask], ".", ms=2.5, color=COLORS[j], label=f"E = {label}, b{j + 1} {BEHAVIOR_NAMES[j]} taught")
        if criterion == "decision":
            mj = (d == j) & np.isfinite(ej) & (ej > 0)
            ax.semilogy(t[mj], ej[mj], "x", ms=2.5, mew=0.6, color=COLORS[j], alpha=0.6,
                        label=f"thesis' E$_j$ = |ΔC$_j$|, b{j + 1}")
    ax.axhline(theta, color="k", lw=1.2, label=f"θ = {theta:g}")
    _switch_lines(ax, result)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("change of confidence")
    _title(ax, title + f" (criterion '{criterion}')")
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=7)
    return _save(fig, path)


def belief(result: RunResult, path: Path, title: str, xlim: Sequence[float] | None = None) -> Path:
    """Bel(B) over time with the a/e/g regions as a bar beneath (Figs. 3.19, 3.21-3.23)."""
    t = np.asarray(result.log["time"])
    prior = np.asarray(result.log["prior"])
    fig, (ax, bar) = plt.subplots(2, 1, figsize=(9, 4), sharex=True, gridspec_kw={"height_ratios": [8, 1]})
    for j in range(prior.shape[1]):
        ax.plot(t, prior[:, j], STYLES[j % 4], color=COLORS[j], label=f"Bel(B=b{j + 1}) {BEHAVIOR_NAMES[j]}")
    _switch_lines(ax, result)
    ax.set_ylim(0, 1)
    ax.set_ylabel("probability")
    _title(ax, title)
    from matplotlib.patches import Patch

    handles, _ = ax.get_legend_handles_labels()
    handles += [Patch(color=REGION_COLORS[k], label=f"bar {k}: {REGION_NAMES[k]}") for k in ("a", "g", "e")]
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=7)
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
    _title(ax, title)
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
    _title(ax, title)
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
    criterion = result.spec["learner"]["rule"].get("criterion", "decision")
    what = "max$_k$|ΔC$_k$|" if criterion == "decision" else "|ΔC$_j$|"
    ax.set_ylabel(f"E = {what} of (s{sensor + 1} = near)")
    _title(ax, title)
    ax.legend(loc="best", fontsize=8)
    return _save(fig, path)


@dataclasses.dataclass
class WorldAt:
    """The world of a run at one tick, replayed: its rendering and the wanderers' tracks before it."""
    tick: int
    image: np.ndarray
    wanderer_tracks: np.ndarray  # (samples, k, 3) x, y, heading since the previous snapshot
    pose: tuple[float, float, float]


def world_at(result: RunResult, ticks: Sequence[int], scale: float = 60.0, margin: int = 8,
             every: int = 4) -> list[WorldAt]:
    """Replays the run's scenario (same spec and seed: the same ticks, tested) and renders its world
    at each of `ticks` (ascending), with the wanderers' positions every `every` ticks in between."""
    import json

    scenario = core.Scenario.from_json(json.dumps(result.spec), str(result.spec.get("name", "<spec>")))
    loop, world = scenario.loop, scenario.world
    out, done = [], 0
    for tick in ticks:
        track = []
        while done < tick:
            step = min(every, tick - done)
            loop.run_ticks(step)
            done += step
            track.append(world.wanderers())
        image = world.render(scale=scale, margin=margin, rays=False, trail=False, regions=True)
        out.append(WorldAt(tick, image, np.asarray(track) if track else np.zeros((0, 0, 3)), world.pose()))
    return out


def trajectory(result: RunResult, path: Path, title: str, begin: int = 0, end: int | None = None,
               scale: float = 60.0, margin: int = 8, snapshot: WorldAt | None = None) -> Path:
    """The robot's path over ticks [begin, end) on the arena as the world renders it at `end` (the
    robot and the wanderers where they are then; `snapshot` if already replayed), the wanderers'
    tracks over the same ticks, and the route regions labelled (Figs. 4.9, 4.10)."""
    import json

    n = len(result.log["time"])
    end = n if end is None else min(end, n)
    if snapshot is None:
        # the tracks cover [begin, end): replay to begin, then to end
        snapshot = world_at(result, [begin, end], scale, margin)[-1]
    world = core.Scenario.from_json(json.dumps({**result.spec, "duration_s": 0.0})).world
    x0, y0, x1, y1 = world.arena.bounds
    pad = margin / scale
    pose = np.asarray(result.log["pose"], dtype=float)[begin:end]
    t = np.asarray(result.log["time"], dtype=float)[begin:end]
    fig, ax = plt.subplots(figsize=(7, 6.5 * (y1 - y0 + 2 * pad) / (x1 - x0 + 2 * pad) + 0.9))
    ax.imshow(snapshot.image, extent=(x0 - pad, x1 + pad, y0 - pad, y1 + pad), origin="upper")
    for region in world.arena.regions:
        cx, cy = region.center
        ax.text(cx, cy, f"{region.name}\n({region.kind})", ha="center", va="center", fontsize=7, color="#444444",
                bbox=dict(boxstyle="round,pad=0.2", fc="white", ec="none", alpha=0.6))
    tracks = snapshot.wanderer_tracks
    if tracks.size:
        for k in range(tracks.shape[1]):
            ax.plot(tracks[:, k, 0], tracks[:, k, 1], color="tab:red", lw=0.8, alpha=0.6,
                    label="wanderers' tracks (drawn where they are at the end)" if k == 0 else None)
    if len(pose):
        # a restart (trial over) puts the robot back: break the line there
        jumps = np.flatnonzero(np.hypot(np.diff(pose[:, 0]), np.diff(pose[:, 1])) > 0.5) + 1
        for seg in np.split(np.arange(len(pose)), jumps):
            ax.plot(pose[seg, 0], pose[seg, 1], color="tab:blue", lw=0.6, alpha=0.5)
        dots = ax.scatter(pose[:, 0], pose[:, 1], c=t, s=1.5, cmap="viridis")
        ax.plot(pose[0, 0], pose[0, 1], "go", ms=6, label="start of this segment")
        ax.plot(pose[-1, 0], pose[-1, 1], "rs", ms=6, label=f"end ({t[-1]:.0f} s; robot drawn there)")
        fig.colorbar(dots, ax=ax, label="time [s]", shrink=0.8)
    ax.legend(loc="upper left", bbox_to_anchor=(0.0, -0.12), fontsize=7, ncol=2)
    ax.set_xlim(x0 - pad, x1 + pad)
    ax.set_ylim(y0 - pad, y1 + pad)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    _title(ax, title)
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
    _title(ax, title)
    ax.legend(loc="best", fontsize=8)
    return _save(fig, path)


def probability_over_time(t: np.ndarray, series: dict[str, np.ndarray], level: float, path: Path, title: str) -> Path:
    """P of the taught behavior over time for several settings, against a level (Fig. 3.11)."""
    fig, ax = plt.subplots(figsize=(7, 3.8))
    for k, (name, ys) in enumerate(series.items()):
        ax.plot(t, ys, STYLES[k % 4], color=COLORS[k % len(COLORS)], label=f"{name}: {ys[-1]:.3f}")
    ax.axhline(level, color="k", lw=1, ls=":", label=f"{level:g}")
    ax.set_ylim(0.3, 1.0)
    ax.set_xlabel("time [s] at 20 Hz")
    ax.set_ylabel("P(b1)")
    _title(ax, title)
    ax.legend(loc="lower right", fontsize=8)
    return _save(fig, path)


def _never_top(values: Sequence[float], top: float) -> np.ndarray:
    return np.array([v if math.isfinite(v) else top for v in values], dtype=float)


def table_3_1(grid: Sequence[dict[str, Any]], path: Path) -> Path:
    """Table 3.1: the thesis' adaptation time beside ours (settle and argmax; median over seeds) per
    θ/Δ cell, on a log scale; 'never' drawn at the top; P(new) reached below."""
    labels = [f"θ={g['theta']:g}\nΔ={g['u']:g}" for g in grid]
    x = np.arange(len(grid))
    series = {"thesis": [g["thesis_s"] for g in grid]}
    for key in ("decision", "literal"):
        for m in ("settle_s", "argmax_s"):
            series[f"{key}, {m[:-2]}"] = [g["over_seeds"][key][m]["median"] for g in grid]
    finite = [v for ys in series.values() for v in ys if math.isfinite(v)]
    top = max(finite) * 3
    fig, (ax, pax) = plt.subplots(2, 1, figsize=(9, 6), sharex=True, gridspec_kw={"height_ratios": [3, 1.3]})
    markers = ("*", "o", "s", "^", "v")
    for k, (name, ys) in enumerate(series.items()):
        ax.semilogy(x, _never_top(ys, top), markers[k] + "-" if k == 0 else markers[k] + STYLES[k % 4], color="k" if k == 0
                    else COLORS[(k - 1) % len(COLORS)], ms=7 if k == 0 else 5, lw=1, label=name)
    ax.axhline(top, color="grey", lw=0.5)
    ax.text(len(grid) - 0.5, top, "never", va="bottom", ha="right", fontsize=8, color="grey")
    ax.set_ylabel("adaptation time [s]")
    _title(ax, "Table 3.1: adaptation time over θ and Δ, 20 Hz, two behaviors (ours: median over seeds)")
    ax.legend(loc="upper left", fontsize=7)
    for k, key in enumerate(("decision", "literal")):
        pax.plot(x, [g["over_seeds"][key]["p_new_max"]["median"] for g in grid], markers[k + 1] + STYLES[k + 1],
                 color=COLORS[k * 2], label=f"{key}: P(new) reached")
    pax.axhline(0.95, color="k", ls=":", lw=0.8)
    pax.set_ylim(0, 1)
    pax.set_ylabel("P(new) reached")
    pax.legend(loc="lower left", fontsize=7)
    pax.set_xticks(x)
    pax.set_xticklabels(labels, fontsize=7)
    return _save(fig, path)


def baselines(table: Sequence[dict[str, Any]], path: Path) -> Path:
    """Per scenario and rule, the adaptation time of each switch (median over seeds; 'never' at the top)."""
    scenarios = list(dict.fromkeys(t["scenario"] for t in table))
    rules = list(dict.fromkeys(t["rule"].split("(")[0] for t in table))
    values = [a for t in table for a in t["adaptation_median_s"] if math.isfinite(a)]
    top = (max(values) if values else 1.0) * 3
    fig, ax = plt.subplots(figsize=(10, 4.2))
    width = 0.8 / len(rules)
    for i, t in enumerate(table):
        s, r = scenarios.index(t["scenario"]), rules.index(t["rule"].split("(")[0])
        for k, a in enumerate(t["adaptation_median_s"]):
            xpos = s + (r - (len(rules) - 1) / 2) * width + (k - (len(t["adaptation_median_s"]) - 1) / 2) * width / 3
            ax.semilogy([xpos], [a if math.isfinite(a) else top], "o" if math.isfinite(a) else "x",
                        color=COLORS[r % len(COLORS)], ms=5, label=t["rule"].split("(")[0] if s == 0 and k == 0 else None)
    ax.axhline(top, color="grey", lw=0.5)
    ax.text(len(scenarios) - 0.5, top, "never", va="bottom", ha="right", fontsize=8, color="grey")
    ax.set_xticks(range(len(scenarios)))
    ax.set_xticklabels(scenarios, fontsize=8)
    ax.set_ylabel("adaptation time (argmax) [s]")
    _title(ax, "Baselines: adaptation after each switch, per scenario and rule (median over seeds; x: never)", 90)
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8)
    return _save(fig, path)
