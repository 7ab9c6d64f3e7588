"""Issue 7 item 6 (signal level): adaptation quality of the significance rule against KeepAll,
Window(n), Forgetting(decay) and an ADWIN-reset naive Bayes, on the switching scenario.

Every rule learns the same demonstrations. Window's n is the significance rule's peak store and
Forgetting's decay is searched so that its adaptation time equals ours, both on the reference case
(60 s intervals, clean teacher), then held fixed everywhere else. A *stable period* is a teaching
period minus its first STABLE_AFTER_S seconds; a *wrong action* is a tick there whose choice
(argmax prior) differs from the teacher's true preference.
"""
from __future__ import annotations

import math
import shutil
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import adaptation_streams as streams  # noqa: E402
from adwin_baseline import adwin_trace  # noqa: E402
from protocol import fmt, median, parse_args, ratio, row, write_rows  # noqa: E402

import rapidadapt as ra  # noqa: E402

RATE_HZ = 20.0
STABLE_AFTER_S = 2.0
TARGET_ADAPTATION_S = 0.6
TARGET_RAPIDNESS = 100.0
OURS = "significance"
ADWIN = "ADWIN-reset naive Bayes"
TEACHERS = {"clean teacher": 0.0, "5 % noisy teacher": 0.05, "20 % noisy teacher": 0.20}


def traces(rules: dict, shown: np.ndarray) -> dict[str, dict]:
    out = {}
    for name, rule in rules.items():
        out[name] = adwin_trace(shown, streams.M) if isinstance(rule, str) else \
            ra.PreferenceLearner(streams.M, rule).observe_batch(shown)
    return out


def seconds(ticks: int) -> float:
    return math.inf if ticks < 0 else ticks / RATE_HZ


def switch_measures(trace: dict, truth: np.ndarray, periods) -> dict[str, list[float]]:
    """Per switch: adaptation time, time to P >= 0.95; per period: kept data at its end and wrong
    actions in its stable part."""
    out = {"adaptation": [], "reach": [], "stored": [], "wrong": []}
    stable_from = int(STABLE_AFTER_S * RATE_HZ)
    for k, (begin, end) in enumerate(periods):
        label = int(truth[begin])
        if k > 0:
            out["adaptation"].append(seconds(ra.adaptation_ticks(trace["choice"], begin, end, label)))
            out["reach"].append(seconds(ra.ticks_to_reach(trace["prior"][:, label], begin, end, 0.95)))
        out["stored"].append(float(trace["stored"][end - 1]))
        stable = slice(begin + stable_from, end)
        out["wrong"].append(float(np.count_nonzero(trace["choice"][stable] != truth[stable])))
    return out


def tune_baselines(quick: bool) -> dict:
    """Window(n) with n = our peak store, and the largest decay whose median adaptation time is at
    most ours, both on the reference case (60 s, clean)."""
    truth, periods = streams.switching(60.0, 4 if quick else 6, RATE_HZ)
    ours = ra.PreferenceLearner(streams.M, ra.SignificanceConfig()).observe_batch(truth)
    ours_adapt = median(switch_measures(ours, truth, periods)["adaptation"])
    n = max(2, int(round(ours["stored"].max())))
    lo, hi = 0.5, 0.99999  # adaptation time grows with decay; lo adapts at least as fast as ours
    for _ in range(40):
        mid = 0.5 * (lo + hi)
        t = ra.PreferenceLearner(streams.M, ra.Forgetting(mid)).observe_batch(truth)
        if median(switch_measures(t, truth, periods)["adaptation"]) <= ours_adapt:
            lo = mid
        else:
            hi = mid
    return {OURS: ra.SignificanceConfig(), "KeepAll": ra.KeepAll(), f"Window({n})": ra.Window(n),
            f"Forgetting({lo:.4f})": ra.Forgetting(lo), ADWIN: ADWIN}


def switching_rows(rules: dict, intervals: dict, teachers: dict) -> list[dict]:
    rows = []
    for teacher, noise in teachers.items():
        results = {}
        for interval, periods in intervals.items():
            truth, bounds = streams.switching(interval, periods, RATE_HZ)
            shown = streams.demonstrations(truth, noise, seed=int(interval) + 1)
            results[interval] = {name: switch_measures(t, truth, bounds) for name, t in traces(rules, shown).items()}
        rows += adaptation_table(results, teacher, noisy=noise > 0)
        rows += wrong_action_table(results, teacher, noisy=noise > 0)
        if noise <= 0.05:
            rows += secondary_tables(results, teacher)
    return rows


def adaptation_table(results: dict, teacher: str, noisy: bool) -> list[dict]:
    bench = f"adaptation time after a switch, {teacher}"
    rows = []
    for interval, by_rule in results.items():
        ours = by_rule[OURS]["adaptation"]
        for name, m in by_rule.items():
            a = m["adaptation"]
            is_ours = name == OURS
            rows.append(row(bench, f"{name}, {interval:g} s intervals", "s", a, ratio(median(a), median(ours)),
                            f"<= {TARGET_ADAPTATION_S:g} s after every switch" if is_ours else None,
                            max(a) <= TARGET_ADAPTATION_S + 1e-9 if is_ours else None,
                            f"per switch: {fmt(a)}"))
        if interval == 60.0:
            for name, m in by_rule.items():
                r = [interval / a if a > 0 and math.isfinite(a) else 0.0 for a in m["adaptation"]]
                is_ours = name == OURS
                rows.append(row(f"rapidness at 60 s intervals, {teacher}", name, "", r,
                                ratio(median(r), median([interval / a for a in ours if math.isfinite(a)] or [0])),
                                f">= {TARGET_RAPIDNESS:g} (every switch)" if is_ours else None,
                                min(r) >= TARGET_RAPIDNESS if is_ours else None,
                                "interval / adaptation time, per switch (thesis: 20); 0 = never adapted"))
    return rows


def wrong_action_table(results: dict, teacher: str, noisy: bool) -> list[dict]:
    """Target (noisy teachers only, where a wrong action can happen at all): ours has fewer than
    every baseline whose median adaptation time is equal or shorter."""
    bench = f"wrong actions in stable periods, {teacher}"
    rows = []
    for interval, by_rule in results.items():
        ours_adapt = median(by_rule[OURS]["adaptation"])
        ours_wrong = sum(by_rule[OURS]["wrong"])
        rivals = {n: sum(m["wrong"]) for n, m in by_rule.items()
                  if n != OURS and median(m["adaptation"]) <= ours_adapt + 1e-9}
        meets = all(ours_wrong < w for w in rivals.values())
        for name, m in by_rule.items():
            total = sum(m["wrong"])
            is_ours = name == OURS
            note = f"total {total:g} over {len(m['wrong'])} periods"
            if is_ours and noisy:
                note += ("; baselines as fast or faster: " + (", ".join(f"{n} ({w:g})" for n, w in rivals.items()) or "none"))
            rows.append(row(bench, f"{name}, {interval:g} s intervals", "ticks/period", m["wrong"],
                            ratio(total, ours_wrong),
                            "fewer than every baseline with equal or faster adaptation" if is_ours and noisy else None,
                            meets if is_ours and noisy else None, note))
    return rows


def secondary_tables(results: dict, teacher: str) -> list[dict]:
    notes = {
        ("reach", OURS): "never: 22 stored data under the mean estimator give at most 23/25 = 0.92",
        ("stored", "Forgetting"): "the sum of the decayed counts",
        ("stored", "ADWIN"): "counts since the last reset",
    }
    rows = []
    for key, title, unit in (("reach", "time to P(new) >= 0.95", "s"),
                             ("stored", "kept data at the end of each period", "data")):
        for interval, by_rule in results.items():
            ours = median(by_rule[OURS][key])
            for name, m in by_rule.items():
                note = next((v for (k, prefix), v in notes.items() if k == key and name.startswith(prefix)), "")
                if key == "reach":
                    note = "; ".join(filter(None, [f"per switch: {fmt(m[key])}", note]))
                rows.append(row(f"{title}, {teacher}", f"{name}, {interval:g} s intervals", unit, m[key],
                                ratio(median(m[key]), ours), None, None, note))
    return rows


def duration_rows(rules: dict, durations: dict, new_s: float, teachers: dict):
    """Adaptation after one switch as a function of how long the previous behavior was taught.
    The new behavior is taught for the previous duration + new_s, so KeepAll can adapt at all."""
    rows, curves = [], {}
    for teacher, noise in teachers.items():
        by_rule = {name: [] for name in rules}
        for label, previous in durations.items():
            truth, bounds = streams.after_previous(previous, previous + new_s, RATE_HZ)
            shown = streams.demonstrations(truth, noise, seed=11)
            for name, t in traces(rules, shown).items():
                by_rule[name].append(switch_measures(t, truth, bounds)["adaptation"][0])
        curves[teacher] = by_rule
        bench = f"adaptation time vs previous-behavior duration ({', '.join(durations)}), {teacher}"
        for name, a in by_rule.items():
            is_ours = name == OURS
            rows.append(row(bench, name, "s", a, ratio(median(a), median(by_rule[OURS])),
                            f"<= {TARGET_ADAPTATION_S:g} s, independent of the duration" if is_ours else None,
                            (max(a) <= TARGET_ADAPTATION_S + 1e-9 and max(a) == min(a)) if is_ours else None,
                            "after " + ", ".join(f"{d}: {'never' if math.isinf(v) else f'{v:g} s'}"
                                                 for d, v in zip(durations, a))))
    return rows, curves


def plot(curves: dict, durations: dict, path: Path) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    x = np.array(list(durations.values()))
    fig, ax = plt.subplots(figsize=(7, 4.2))
    styles = {"clean teacher": "-", "5 % noisy teacher": "--"}
    for teacher, by_rule in curves.items():
        if teacher not in styles:
            continue
        # Window and Forgetting coincide with ours when clean: distinct markers keep all visible,
        # and ours is drawn on top.
        markers = "osv^D"
        for i, (name, a) in enumerate(by_rule.items()):
            y = np.array([v if math.isfinite(v) else np.nan for v in a])
            ours = name == OURS
            ax.plot(x, y, styles[teacher], marker=markers[i % len(markers)], color=f"C{i}", lw=2.4 if ours else 1.2,
                    ms=11 if ours else 6, mfc="none" if ours else f"C{i}", zorder=3 if ours else 2,
                    label=name if teacher == "clean teacher" else None)
    ax.axhline(TARGET_ADAPTATION_S, color="0.5", lw=0.8, ls=":")
    ax.text(x[0] * 1.6, TARGET_ADAPTATION_S * 0.82, "target 0.6 s", fontsize=7, color="0.4")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xticks(x, list(durations))
    ax.set_xlabel("how long the previous behavior was taught (20 Hz)")
    ax.set_ylabel("adaptation time after the switch [s]")
    ax.set_title("Adaptation time vs previous-behavior duration (solid: clean, dashed: 5 % noisy teacher)",
                 fontsize=9)
    ax.legend(fontsize=8, loc="upper left")
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main() -> None:
    args = parse_args(__doc__.splitlines()[0])
    if args.quick:
        intervals = {10.0: 4, 60.0: 4}
        teachers = {k: TEACHERS[k] for k in ("clean teacher", "5 % noisy teacher")}
        durations = {"10 s": 10.0, "1 min": 60.0}
    else:
        intervals = {10.0: 9, 60.0: 6, 600.0: 4}
        teachers = TEACHERS
        durations = {"10 s": 10.0, "1 min": 60.0, "10 min": 600.0, "1 h": 3600.0}
    rules = tune_baselines(args.quick)
    rows = switching_rows(rules, intervals, teachers)
    more, curves = duration_rows(rules, durations, 60.0, {k: teachers[k] for k in list(teachers)[:2]})
    rows += more
    png = args.json.parent / "adaptation_vs_duration.png"
    plot(curves, durations, png)
    if not args.quick:  # the copy the README shows
        shutil.copyfile(png, Path(__file__).resolve().parent / "adaptation_vs_duration.png")
    write_rows(rows, args.json)


if __name__ == "__main__":
    main()
