"""The thesis' experiments (chapters 3.6, 3.7 and 4.5) in the Box2D world. Each target runs its
scenarios, writes its data (log CSV, figures JSON), its plots (PNG) and a report.md that puts our
figures beside the thesis' with a sentence on each difference. `short` shrinks every run for the
test suite; the figures are then not the thesis' but the files and the code paths are the same."""
from __future__ import annotations

import dataclasses
import json
import math
import statistics
from pathlib import Path
from typing import Any, Callable, Mapping

import numpy as np

from .. import _core as core
from . import plots
from .runs import (BEHAVIOR_NAMES, Period, RunResult, largest_store, load_spec, measure, periods, preference_counts,
                   read_log_csv, rule_label, run_spec, scaled, unique_argmax, with_overrides, write_log_csv)
from .runs import measure as runs_measure


@dataclasses.dataclass
class Context:
    out: Path           # the target's folder
    seed: int = 1       # the first seed: its run gives the logs, the plots and the sentences
    short: bool = False  # a quick setting for tests
    seeds: int = 5      # seed-dependent figures are median [min, max] over seed, seed + 1, ...

    @property
    def seed_list(self) -> list[int]:
        return [self.seed + k for k in range(max(1, self.seeds))]


@dataclasses.dataclass
class Row:
    """One line of a report table: our figure beside the thesis' and why they differ."""
    measure: str
    ours: str
    thesis: str
    note: str = ""


@dataclasses.dataclass
class Section:
    name: str
    title: str
    rows: list[Row]
    figures: dict[str, Any]      # the numbers, also written as figures.json
    files: list[Path]
    text: str = ""               # a paragraph under the table
    headline: str = ""           # one line for the terminal
    table: str = ""              # a markdown table of its own, instead of rows


def _fmt(seconds: float) -> str:
    return "never" if math.isinf(seconds) else f"{seconds:.2f} s"


def _rapid(r: float) -> str:
    return f"{r:.1f}"


def _mean(values: list[float]) -> float:
    return float(np.mean(values)) if values and all(math.isfinite(v) for v in values) else math.inf


def _spec(name: str, ctx: Context, **overrides: Any) -> dict[str, Any]:
    return with_overrides(load_spec(name), seed=ctx.seed, **overrides)


def _switch_figures(result: RunResult) -> list[dict[str, Any]]:
    return [dataclasses.asdict(s) for s in result.switches]


def _write_run(result: RunResult, ctx: Context, stem: str) -> list[Path]:
    log_path, spec_path = ctx.out / f"{stem}_log.csv", ctx.out / f"{stem}_scenario.json"
    write_log_csv(result.log, log_path)
    spec_path.write_text(json.dumps(result.spec, indent=1) + "\n")
    return [log_path, spec_path]


def _shorten(spec: dict[str, Any], ctx: Context, factor: float = 0.2) -> dict[str, Any]:
    """Short mode: the schedule and duration scaled down (preference schedules are in seconds,
    policy schedules in steps)."""
    return scaled(spec, factor) if ctx.short else spec


# ---------------------------------------------------------------- seeds, stores and replays

WORLD_HAS_NO_EFFECT = (
    "In the preference experiments the learner sees only the demonstrated label: the prior P(B) has no sensor "
    "model (thesis ch. 3), so the world has no effect on the learner's numbers; it decides only when a datum "
    "comes (at the T-junction: when the robot is in the junction).")


def spread(values: list[float]) -> dict[str, Any]:
    """median, min and max over seeds ('never' = inf sorts last; the median of an odd count is a
    value of the list)."""
    v = [int(x) if isinstance(x, (int, np.integer)) and not isinstance(x, bool) else float(x) for x in values]
    return {"median": statistics.median_low(v), "min": min(v), "max": max(v), "per_seed": v}


def _spread_text(values: list[float], fmt: Callable[[float], str] | None = None) -> str:
    fmt = fmt or _fmt
    s = spread(values)
    return f"{fmt(s['median'])} [{fmt(s['min'])}, {fmt(s['max'])}]"


def _secs(x: float) -> str:
    return "never" if math.isinf(x) else "—" if math.isnan(x) else f"{x:.2f}"


def _times(values: list[float]) -> str:
    """median [min, max] of times in seconds: '0.60 s [0.60, 0.60]'."""
    s = spread(values)
    return f"{_fmt(s['median'])} [{_secs(s['min'])}, {_secs(s['max'])}]"


def _rapids(values: list[float]) -> str:
    s = spread(values)
    return f"{_rapid(s['median'])} [{_rapid(s['min'])}, {_rapid(s['max'])}]"


SEED_LOG_COLUMNS = ("time", "demonstrated", "teaching", "prior_kept", "prior")


def _over_seeds(ctx: Context, spec: dict[str, Any], first: RunResult, stem: str | None = None) -> list[RunResult]:
    """The scenario run with every seed of the context (the first, already run, reused). With a
    stem, each seed's preference columns are written to <stem>_seed<N>_log.csv, so that every
    figure over seeds can be recomputed from files (tests/python/test_report_figures.py does)."""
    out = [first] + [run_spec(with_overrides(spec, seed=s)) for s in ctx.seed_list[1:]]
    if stem:
        for seed, r in zip(ctx.seed_list, out):
            write_log_csv({k: r.log[k] for k in SEED_LOG_COLUMNS}, ctx.out / f"{stem}_seed{seed}_log.csv")
    return out


def _field(results: list[RunResult], k: int, name: str) -> list[float]:
    """Switch k's measure `name` in every seed's run (inf if that run had no switch k)."""
    return [getattr(r.switches[k], name) if k < len(r.switches) else math.inf for r in results]


def _seeds_note(ctx: Context) -> str:
    return f"median [min, max] over the {len(ctx.seed_list)} seeds {ctx.seed_list[0]}–{ctx.seed_list[-1]}"


def _same_over_seeds(results: list[RunResult], names: tuple[str, ...] = ("adaptation_s", "settle_s", "p_new_max")) -> bool:
    return all(len({repr([getattr(s, n) for s in r.switches]) for r in results}) == 1 for n in names)


@dataclasses.dataclass
class Replay:
    """A preference run's demonstrations through a fresh learner with another rule."""
    result: RunResult
    guarded: np.ndarray  # per tick: this tick's datum was kept by the liveness guard alone


def replay(result: RunResult, rule: Mapping[str, Any] | None = None, **significance: Any) -> Replay:
    """The log's demonstrated labels, in order, through a fresh PreferenceLearner with `rule` (or the
    run's rule with these significance parameters): what the run would have measured with that
    rule. The preference learner is given nothing else, so this equals a run in the world (tested)."""
    spec = with_overrides(result.spec, rule=rule, **significance)
    m = int(spec["learner"]["behaviors"])
    learner = core.PreferenceLearner(m, core.Scenario.from_json(json.dumps({**spec, "duration_s": 0})).learner.rule)
    start = learner.prior()
    d = np.asarray(result.log["demonstrated"], dtype=np.int32)
    taught = d >= 0
    trace = learner.observe_batch(np.ascontiguousarray(d[taught]))
    index = np.cumsum(taught) - 1
    safe = np.maximum(index, 0)
    prior = np.where((index >= 0)[:, None], np.asarray(trace["prior"])[safe] if taught.any() else start, start)
    kept = np.zeros(len(d), dtype=bool)
    guarded = np.zeros(len(d), dtype=bool)
    change = np.zeros(len(d))
    kept[taught] = np.asarray(trace["kept"], dtype=bool)
    guarded[taught] = np.asarray(trace["guarded"], dtype=bool) & kept[taught]
    change[taught] = np.asarray(trace["change"], dtype=float)
    log = dict(result.log, prior=prior, prior_kept=kept, prior_change=change)
    stored, counts = preference_counts(spec, log)
    return Replay(RunResult(spec, log, stored, counts, measure(spec, log, stored), learner), guarded)


def _store(r: RunResult, tick: int) -> str:
    """The kept data per behavior after `tick`, as 'forward:left:right' counts ('10:12:0')."""
    if tick < 0:
        return ":".join("0" for _ in range(r.counts.shape[1]))
    return ":".join(str(int(round(c))) for c in r.counts[min(tick, len(r.counts) - 1)])


def _names(r: RunResult) -> str:
    return ":".join(BEHAVIOR_NAMES[j] for j in range(r.counts.shape[1]))


def _period(r: RunResult, k: int) -> Period:
    return periods(r.spec, len(r.log["time"]))[k + 1]


def _ticks(seconds: float, rate: float) -> int:
    return -1 if not math.isfinite(seconds) else int(round(seconds * rate))


def _switch_story(r: RunResult, k: int) -> dict[str, Any]:
    """The facts behind switch k of a preference run, from its log: what the store held before the
    switch, at argmax and at settle, how many new data each took, whether a tie came first."""
    rate = float(r.spec["rate_hz"])
    s, p = r.switches[k], _period(r, k)
    new = int(p.label)
    a, st = _ticks(s.adaptation_s, rate), _ticks(s.settle_s, rate)
    d = np.asarray(r.log["demonstrated"])
    choice = unique_argmax(np.asarray(r.log["prior"], dtype=float))
    teaching_before = lambda t: int(np.count_nonzero(d[p.begin:p.begin + t] == new)) if t >= 0 else -1  # noqa: E731
    tie = a > 1 and choice[p.begin + a - 2] == -1
    old = int(np.argmax(r.counts[p.begin - 1])) if p.begin > 0 else 0
    return {"to": s.to, "rate": rate, "before": _store(r, p.begin - 1), "old": BEHAVIOR_NAMES[old],
            "old_kept": int(round(r.counts[p.begin - 1, old])) if p.begin > 0 else 0,
            "argmax_ticks": a, "argmax_data": teaching_before(a), "at_argmax": _store(r, p.begin + a - 1) if a > 0 else "—",
            "tie_before": bool(tie), "at_tie": _store(r, p.begin + a - 2) if tie else "",
            "settle_ticks": st, "settle_data": teaching_before(st), "at_settle": _store(r, p.begin + st - 1) if st > 0 else "—",
            "end": _store(r, p.end - 1), "new_kept_max": int(round(r.counts[p.begin:p.end, new].max())),
            "names": _names(r), "interval_s": (p.end - p.begin) / rate}


def _argmax_note(f: dict[str, Any]) -> str:
    if f["argmax_ticks"] < 0:
        return f"'{f['to']}' never became the unique argmax: the store ends at {f['end']} ({f['names']})."
    tie = (f" The tick before, the store held {f['at_tie']}: a tie, which is not adaptation." if f["tie_before"] else "")
    return (f"'{f['to']}' is the unique argmax once the store holds {f['at_argmax']} ({f['names']}), after "
            f"{f['argmax_data']} '{f['to']}' data at {f['rate']:g} Hz; before the switch it held {f['before']}.{tie}")


def _settle_note(f: dict[str, Any], theta: float) -> str:
    if f["settle_ticks"] < 0:
        return f"No '{f['to']}' datum was kept in the period."
    return (f"'{f['to']}' data are kept until the store holds {f['at_settle']} ({f['names']}): {f['settle_data']} "
            f"data, {f['settle_data'] / f['rate']:.2f} s of demonstration at {f['rate']:g} Hz; from then on every "
            f"'{f['to']}' changes the confidence by less than θ = {theta:g} (region e).")


def _literal_note(lit: RunResult, k: int) -> str:
    """What the thesis' rule to the letter did with the same demonstrations."""
    f = _switch_story(lit, k)
    s = lit.switches[k]
    if math.isfinite(s.adaptation_s):
        return (f"the same: '{f['to']}' is the unique argmax after {f['argmax_data']} data (store {f['at_argmax']}), "
                f"kept until {f['at_settle']}")
    kept = "no" if f["settle_ticks"] < 0 else f"{f['new_kept_max']}"
    return (f"it never adapts: {kept} '{f['to']}' data kept, the store stays at {f['end']} ({f['names']}), "
            f"P('{f['to']}') ≤ {s.p_new_max:.2f}")


def _reach_note(r: RunResult, k: int) -> str:
    s, f = r.switches[k], _switch_story(r, k)
    m = r.counts.shape[1]
    n = f["new_kept_max"]
    if r.spec["learner"]["rule"].get("estimator", "mean") == "mean":
        cap = (1 + n) / (m + n)
        return (f"The `mean` estimator gives P = (1 + n)/({m} + Σn) ≤ (1 + {n})/({m} + {n}) = {cap:.2f} with the "
                f"{n} '{f['to']}' data the store keeps at most: highest P('{f['to']}') {s.p_new_max:.2f}"
                f"{', below 0.95' if s.p_new_max < 0.95 else ''}. The thesis' n_j/Σn (`estimator: ml`) reaches 1.")
    return f"Highest P('{f['to']}') {s.p_new_max:.2f}."


# ---------------------------------------------------------------- preference experiments (3.6)

def preference_junction(ctx: Context) -> Section:
    spec = _shorten(_spec("preference_tjunction", ctx), ctx, 0.4)
    r = run_spec(spec)
    files = _write_run(r, ctx, "junction")
    files.append(plots.preference_counts(r, ctx.out / "fig3_16_kept_data.png",
                                         "Kept data per behavior at the T-junction (Fig. 3.16)", by_teaching_time=True))
    files.append(plots.belief(r, ctx.out / "belief.png", "Bel(B) at the T-junction"))
    allr = _over_seeds(ctx, spec, r, "junction")
    s, f = r.switches[0], _switch_story(r, 0)
    theta = float(spec["learner"]["rule"].get("theta", 1e-6))
    trials = [len(np.flatnonzero(np.diff(np.asarray(x.log["pose"])[:, 1]) < -1.0)) for x in allr]  # put back at the start
    teach, settle_teach = _field(allr, 0, "teaching_s"), _field(allr, 0, "settle_teaching_s")
    wall, settle_wall = _field(allr, 0, "adaptation_s"), _field(allr, 0, "settle_s")
    figures = {"seeds": ctx.seed_list, "switches": _switch_figures(r), "trials": trials[0],
               "kept_at_end": int(round(r.kept[-1])),
               "over_seeds": {"argmax_teaching_s": spread(teach), "settle_teaching_s": spread(settle_teach),
                              "argmax_s": spread(wall), "settle_s": spread(settle_wall), "trials": spread(trials)}}
    same = len(set(teach)) == 1 and len(set(settle_teach)) == 1
    same_wall = len(set(wall)) == 1 and len(set(settle_wall)) == 1
    rows = [
        Row("settle (end of region g), in junction behavior time", _times(settle_teach), "6.5 s",
            _settle_note(f, theta) + " This is the one to compare: the thesis' shaded region of Fig. 3.16 is where the "
            "new behavior's data are kept. It does not give its rate or θ for this run."),
        Row("argmax (unique), in junction behavior time", _times(teach), "—", _argmax_note(f)),
        Row("argmax and settle from the switch, wall clock", f"{_times(wall)}; {_times(settle_wall)}", "—",
            f"Includes driving to the next junction: of the first {s.adaptation_s:.2f} s (seed {ctx.seed}) the user "
            f"demonstrated for {s.teaching_s:.2f} s; a turn can be shown only at the junction."),
        Row("kept data at the end", f"{int(round(r.kept[-1]))}", "bounded (Fig. 3.16)",
            f"The store ends at {f['end']} ({f['names']}): each kept '{f['to']}' evicted the oldest datum of "
            f"another behavior (forget = switch)."),
    ]
    text = ("The teacher drives the tail of the T, turns right at the junction and is put back at the start; "
            f"after {s.time_s:.0f} s it turns left. Only the ticks in the junction region are data "
            f"(`teaches: junctions`): the way there is not a preference. Figures: {_seeds_note(ctx)} "
            f"(trials: {_spread_text(trials, lambda x: f'{x:.0f}')}). {WORLD_HAS_NO_EFFECT} Over these seeds "
            f"the junction behavior times are {'the same' if same else 'not all the same'}, and the wall-clock times "
            f"{'are the same too (the drive to the junction does not change with the seed)' if same_wall else 'differ by the drive to the junction'}.")
    return Section("preference-junction", "Preference at a T-junction (3.6.1, Fig. 3.16)", rows, figures, files, text,
                   f"preference-junction: settle {_times(settle_teach)}, argmax {_times(teach)} of junction behavior "
                   f"(thesis: 6.5 s); over {len(allr)} seeds")


def _corridor_like(ctx: Context, builtin: str, name: str, stem: str) -> tuple[RunResult, list[Path]]:
    spec = _shorten(_spec(builtin, ctx), ctx)
    r = run_spec(spec)
    files = _write_run(r, ctx, stem)
    files.append(plots.preference_counts(r, ctx.out / f"{stem}_kept_data.png", f"Kept data per behavior, {name}"))
    files.append(plots.confidence_change(r, ctx.out / f"{stem}_confidence_change.png", f"Change of confidence, {name}"))
    files.append(plots.belief(r, ctx.out / f"{stem}_belief.png", f"Bel(B) with significance evaluation, {name}"))
    return r, files


def _corridor_rows(ctx: Context, r: RunResult, allr: list[RunResult], thesis_time: str, thesis_rapid: str,
                   kept_fig: str = "Fig. 3.17") -> tuple[list[Row], dict[str, Any]]:
    theta = float(r.spec["learner"]["rule"].get("theta", 1e-6))
    lit = replay(r, criterion="observed", liveness=False).result
    rows, over = [], {}
    for k, s in enumerate(r.switches):
        f = _switch_story(r, k)
        a, st = _field(allr, k, "adaptation_s"), _field(allr, k, "settle_s")
        ra, rs = _field(allr, k, "rapidness"), _field(allr, k, "settle_rapidness")
        over[f"switch_{k + 1}"] = {"to": s.to, "argmax_s": spread(a), "settle_s": spread(st), "rapidness_argmax": spread(ra),
                                   "rapidness_settle": spread(rs), "reach_95_s": spread(_field(allr, k, "reach_95_s")),
                                   "p_new_max": spread(_field(allr, k, "p_new_max"))}
        rows += [
            Row(f"settle after → {s.to} (end of region g)", _times(st), thesis_time, _settle_note(f, theta) +
                " Compared with the thesis: its adaptation time is the length of region g, where the new data are kept."),
            Row(f"argmax after → {s.to} (unique)", _times(a), "—", _argmax_note(f)),
            Row(f"rapidness after → {s.to}, by settle; by argmax", f"{_rapids(rs)}; {_rapids(ra)}", thesis_rapid,
                f"{f['interval_s']:.0f} s between changes / {s.settle_s:.2f} s = {s.settle_rapidness:.1f} by settle, "
                f"/ {s.adaptation_s:.2f} s = {s.rapidness:.1f} by argmax (seed {ctx.seed})."),
            Row(f"the thesis' rule to the letter (observed E_j, no guard), → {s.to}: argmax; settle",
                f"{_fmt(lit.switches[k].adaptation_s)}; {_fmt(lit.switches[k].settle_s)}", "—",
                "The same demonstrations replayed through it: " + _literal_note(lit, k) + "."),
        ]
    kept_max = [int(np.nanmax(x.kept)) for x in allr]
    rows.append(Row("kept data (bounded)", f"{_spread_text(kept_max, lambda x: f'{x:.0f}')} at most", f"small, flat ({kept_fig})",
                    f"Each kept datum of the new behavior evicts the oldest of another (forget = switch); the store "
                    f"ends at {_store(r, len(r.kept) - 1)} ({_names(r)})."))
    reach = _field(allr, 0, "reach_95_s")
    rows.append(Row(f"time to P({r.switches[0].to}) ≥ 0.95", _times(reach), "reached (Fig. 3.19)", _reach_note(r, 0)))
    over["kept_max"] = spread(kept_max)
    return rows, over


def _corridor_headline(name: str, allr: list[RunResult], thesis: str) -> str:
    parts = [f"→ {s.to} settle {_times(_field(allr, k, 'settle_s'))}, argmax {_times(_field(allr, k, 'adaptation_s'))}"
             for k, s in enumerate(allr[0].switches)]
    rap = ", ".join(_rapids(_field(allr, k, "settle_rapidness")) for k in range(len(allr[0].switches)))
    return f"{name}: {'; '.join(parts)}; rapidness by settle {rap} (thesis: {thesis}); over {len(allr)} seeds"


def preference_corridor(ctx: Context) -> Section:
    r, files = _corridor_like(ctx, "preference_corridor", "virtual corridor", "corridor")
    allr = _over_seeds(ctx, r.spec, r, "corridor")
    rows, over = _corridor_rows(ctx, r, allr, "3.75 s", "20")
    figures = {"seeds": ctx.seed_list, "switches": _switch_figures(r), "adaptation_s": [s.adaptation_s for s in r.switches],
               "settle_s": [s.settle_s for s in r.switches], "rapidness": [s.rapidness for s in r.switches],
               "settle_rapidness": [s.settle_rapidness for s in r.switches], "kept_at_end": int(round(r.kept[-1])),
               "over_seeds": over}
    text = ("The robot drives the corridor's forced turns, trial after trial; the user states the preference "
            "(forward, then left, then right, 75 s each) on every tick (`teaches: stated`), as in the thesis' second "
            "virtual experiment. Fig. 3.17 → corridor_kept_data.png, Fig. 3.18 → corridor_confidence_change.png, "
            f"Fig. 3.19 → corridor_belief.png. 'argmax': until the new behavior is the unique argmax of P(B) for good; "
            f"'settle': until its data stop being kept. Figures: {_seeds_note(ctx)} (the tables' sentences: seed "
            f"{ctx.seed}). {WORLD_HAS_NO_EFFECT} Over these seeds every figure is "
            f"{'the same' if _same_over_seeds(allr) else 'not the same'}.")
    return Section("preference-corridor", "Preference while driving the corridor (3.6.1, Figs. 3.17–3.19)", rows, figures,
                   files, text, _corridor_headline("preference-corridor", allr, "3.75 s, 20"))


def preference_peoplebot(ctx: Context) -> Section:
    r, files = _corridor_like(ctx, "preference_peoplebot", "PeopleBot corridor, 5 Hz", "peoplebot")
    allr = _over_seeds(ctx, r.spec, r, "peoplebot")
    rows, over = _corridor_rows(ctx, r, allr, "≈ 4.7 s (75 s / 16)", "16", "Fig. 3.20")
    # The user changes again before the previous behavior became stable (Fig. 3.22).
    settle = r.switches[0].settle_s if r.switches else 1.0
    early = max(0.4, round(settle / 2, 1))
    base = load_spec("preference_peoplebot")
    t1 = 75.0 if not ctx.short else 15.0
    spec = with_overrides(base, seed=ctx.seed, duration_s=t1 + early + 30.0)
    spec["teacher"] = dict(spec["teacher"], schedule=[[0, "forward"], [t1, "left"], [t1 + early, "right"]])
    unstable = run_spec(spec)
    files += _write_run(unstable, ctx, "peoplebot_unstable")
    files.append(plots.belief(unstable, ctx.out / "fig3_22_unstable_switch.png",
                              f"User changes again {early:g} s after the first change (Fig. 3.22)",
                              xlim=(t1 - 5, t1 + early + 15)))
    un_all = _over_seeds(ctx, spec, unstable, "peoplebot_unstable")
    last = len(unstable.switches) - 1
    fu, f1 = _switch_story(unstable, last), _switch_story(unstable, 0)
    rows.append(Row(f"change again {early:g} s later (before stable): argmax; settle of the third",
                    f"{_times(_field(un_all, last, 'adaptation_s'))}; {_times(_field(un_all, last, 'settle_s'))}",
                    "adapts (Fig. 3.22)",
                    f"When the user changed again the store held {fu['before']} ({fu['names']}): the half-learned "
                    f"'{f1['to']}' data are evicted like any other's. " + _argmax_note(fu)))
    over["unstable_third"] = {"argmax_s": spread(_field(un_all, last, "adaptation_s")),
                              "settle_s": spread(_field(un_all, last, "settle_s"))}
    figures = {"seeds": ctx.seed_list, "switches": _switch_figures(r), "unstable_switches": _switch_figures(unstable),
               "early_s": early, "over_seeds": over}
    text = ("The real robot's setting of 3.6.2 in the simulated PeopleBot corridor (8.8, 5, 4 m, 2 m wide): 5 Hz, "
            "90 mm/s, 15 °/s. Fig. 3.20 → peoplebot_kept_data.png, Fig. 3.21 → peoplebot_belief.png, "
            f"Fig. 3.22 → fig3_22_unstable_switch.png. Figures: {_seeds_note(ctx)} (the sentences: seed {ctx.seed}). "
            f"{WORLD_HAS_NO_EFFECT} Over these seeds every figure is "
            f"{'the same' if _same_over_seeds(allr + [])  and _same_over_seeds(un_all) else 'not the same'}.")
    return Section("preference-peoplebot", "PeopleBot setting (3.6.2, Figs. 3.20–3.22)", rows, figures, files, text,
                   _corridor_headline("preference-peoplebot", allr, "16"))


def no_significance(ctx: Context) -> Section:
    spec = _shorten(_spec("preference_corridor", ctx, rule="keep_all"), ctx)
    r = run_spec(spec)
    files = _write_run(r, ctx, "keep_all")
    files.append(plots.belief(r, ctx.out / "fig3_23_keep_all_belief.png", "Bel(B) without significance evaluation (Fig. 3.23)"))
    allr = _over_seeds(ctx, spec, r, "keep_all")
    rate = float(spec["rate_hz"])
    s = r.switches[0]
    after = min(40.0, s.time_s)
    at40 = int(round(s.time_s * rate + after * rate)) - 1
    p_new = [float(np.asarray(x.log["prior"])[at40, 1]) for x in allr]
    p_old = float(np.asarray(r.log["prior"])[at40, 0])
    figures = {"seeds": ctx.seed_list, "switches": _switch_figures(r), "p_left_40s_after": p_new[0],
               "over_seeds": {"p_left_40s_after": spread(p_new),
                              **{f"switch_{k + 1}": {"argmax_s": spread(_field(allr, k, "adaptation_s")),
                                                     "settle_s": spread(_field(allr, k, "settle_s"))}
                                 for k in range(len(r.switches))}}}
    old_n, new_n = (int(round(c)) for c in r.counts[at40, :2])
    before = _store(r, int(round(s.time_s * rate)) - 1)
    rows = [
        Row(f"argmax after → {x.to}", _times(_field(allr, k, "adaptation_s")), "none within 40 s",
            f"KeepAll counts every datum: the store held {_store(r, _period(r, k).begin - 1)} ({_names(r)}) at the "
            f"change, and ends the period at {_store(r, _period(r, k).end - 1)}.")
        for k, x in enumerate(r.switches)]
    rows.append(Row("settle after each change", ", ".join(_times(_field(allr, k, "settle_s")) for k in range(len(r.switches))),
                    "—", "Every datum is kept, so the new behavior's data are kept to the end of the period: settle is "
                    "the whole period."))
    rows.append(Row(f"P(left) {after:.0f} s after the change", _spread_text(p_new, lambda x: f"{x:.2f}"), "below P(forward)",
                    f"After {after:.0f} s the store holds {new_n} 'left' against {old_n} 'forward' (it held {before} at "
                    f"the change): P(left) = {p_new[0]:.2f} < P(forward) = {p_old:.2f}."))
    rows.append(Row("rapidness", ", ".join(_rapid(x.rapidness) for x in r.switches), "1 (by definition)",
                    "We report 0 for 'did not adapt within the period'; the thesis sets it to 1."))
    text = (f"The preference-corridor run with the `KeepAll()` rule (Eq. 3.4/3.5). Figures: {_seeds_note(ctx)}. "
            + WORLD_HAS_NO_EFFECT)
    return Section("no-significance", "Without significance evaluation (Fig. 3.23)", rows, figures, files, text,
                   "no-significance: argmax " + ", ".join(_times(_field(allr, k, "adaptation_s")) for k in range(len(r.switches)))
                   + f" (thesis: none in 40 s); over {len(allr)} seeds")


TABLE_3_1 = [(1e-2, 0.5, 0.50), (1e-3, 0.5, 1.50), (1e-4, 0.5, 2.25), (1e-5, 0.5, 3.50), (1e-6, 0.5, 3.75),
             (1e-6, 0.4, 5.25), (1e-6, 0.3, 9.50), (1e-6, 0.2, 20.90), (1e-6, 0.1, 75.00)]
TABLE_VARIANTS = {"decision": {"criterion": "decision"}, "observed": {"criterion": "observed"},
                  "literal": {"criterion": "observed", "liveness": False}}


def two_behaviors(ctx: Context, period: float) -> dict[str, Any]:
    """Section 3.7's setting: two behaviors (forward, then left), `period` s of the first; the second
    taught for two periods so that slow rules can still adapt within it."""
    base = _spec("preference_corridor", ctx)
    base["learner"] = dict(base["learner"], behaviors=2)
    base["teacher"] = dict(base["teacher"], schedule=[[0, "forward"], [period, "left"]])
    base["duration_s"] = 3 * period
    return base


def _cell(rep: Replay) -> dict[str, Any]:
    r = rep.result
    s, p = r.switches[0], _period(r, 0)
    new = np.asarray(r.log["demonstrated"])[p.begin:p.end] == int(p.label)
    kept_new = np.asarray(r.log["prior_kept"], dtype=bool)[p.begin:p.end] & new
    return {"argmax_s": s.adaptation_s, "settle_s": s.settle_s, "p_new_max": s.p_new_max,
            "store_end": _store(r, p.end - 1), "kept_new": int(kept_new.sum()),
            "guarded_new": int((rep.guarded[p.begin:p.end] & new).sum())}


def _table_note(g: dict[str, Any]) -> str:
    d, lit = g["decision"], g["literal"]
    parts = []
    if d["p_new_max"] < 0.75:
        parts.append(f"The store freezes at {d['store_end']} (forward:left): P(left) never exceeds {d['p_new_max']:.2f}. "
                     f"This cell exists only because of the guard: {d['guarded_new']} of the {d['kept_new']} kept 'left' "
                     "data were kept by the guard alone, and the thesis' rule to the letter never adapts.")
    elif (lit["argmax_s"], lit["settle_s"]) == (d["argmax_s"], d["settle_s"]):
        parts.append(f"The rule without the guard gives the same times (the guard kept {d['guarded_new']} data on its "
                     f"own here): ours is faster than the thesis by keeping fewer data ({d['kept_new']} 'left', "
                     f"store {d['store_end']}) than its time implies at 20 Hz ({g['thesis_s'] * 20:.0f}).")
    elif not math.isfinite(lit["argmax_s"]):
        parts.append(f"The rule without the guard never adapts (its store stays at {lit['store_end']}); with it, "
                     f"{d['guarded_new']} of the {d['kept_new']} kept 'left' data were kept by the guard alone.")
    else:
        parts.append(f"Without the guard: argmax {_fmt(lit['argmax_s'])}, settle {_fmt(lit['settle_s'])}; the guard kept "
                     f"{d['guarded_new']} of the {d['kept_new']} kept 'left' data alone.")
    return " ".join(parts)


def table_3_1(ctx: Context) -> Section:
    base = two_behaviors(ctx, 12.0 if ctx.short else 60.0)
    # One run in the world per seed; every cell is that run's demonstrations replayed with the cell's
    # rule (the preference learner sees nothing else: tests check a cell against a run in the world).
    worlds = [run_spec(with_overrides(base, seed=s)) for s in ctx.seed_list]
    for seed, w in zip(ctx.seed_list, worlds):
        write_log_csv({k: w.log[k] for k in SEED_LOG_COLUMNS}, ctx.out / f"table_seed{seed}_log.csv")
    (ctx.out / "table_scenario.json").write_text(json.dumps(worlds[0].spec, indent=1) + "\n")
    grid = []
    for theta, u, thesis in TABLE_3_1:
        cells = {key: [_cell(replay(w, theta=theta, u=u, **options)) for w in worlds] for key, options in TABLE_VARIANTS.items()}
        row = {"theta": theta, "u": u, "thesis_s": thesis, **{k: v[0] for k, v in cells.items()}}
        row["over_seeds"] = {k: {m: spread([c[m] for c in v]) for m in ("argmax_s", "settle_s", "p_new_max")}
                             for k, v in cells.items()}
        grid.append(row)
    path = ctx.out / "table3_1.csv"
    cols = ["argmax_s", "settle_s", "p_new_max"]
    header = ["theta", "u", "thesis_s"] + [f"{k}_{c}" for k in TABLE_VARIANTS for c in cols] + ["decision_store_end"]
    lines = []
    for g in grid:
        vals = [f"{g['theta']:g}", f"{g['u']:g}", f"{g['thesis_s']:g}"]
        vals += [_csv(g["over_seeds"][k][c]["median"]) for k in TABLE_VARIANTS for c in cols]
        lines.append(",".join(vals + [g["decision"]["store_end"]]))
    path.write_text(",".join(header) + "\n" + "\n".join(lines) + "\n")
    rows = []
    for g in grid:
        o = g["over_seeds"]
        ours = "; ".join(f"{k}: settle {_times(o[k]['settle_s']['per_seed'])}, argmax {_times(o[k]['argmax_s']['per_seed'])}, "
                         f"P(left) reached {o[k]['p_new_max']['median']:.2f}" for k in TABLE_VARIANTS)
        rows.append(Row(f"θ = {g['theta']:g}, Δ = {g['u']:g}", ours, f"{g['thesis_s']:.2f} s", _table_note(g)))
    png = plots.table_3_1(grid, ctx.out / "table3_1.png")
    frozen = [g for g in grid if g["decision"]["p_new_max"] < 0.75]
    text = ("Adaptation time at 20 Hz for the θ/Δ grid of Table 3.1, in section 3.7's setting (two behaviors, one "
            "minute of the first, then the second): ours with the default `decision` criterion, with `observed` (both "
            "with the liveness guard), and with the thesis' rule to the letter (`literal`: `observed`, no guard). "
            "'settle' (the new behavior's data stop being kept: the end of region g) is the one to compare with the "
            "thesis' adaptation time; 'argmax' is when the new behavior becomes the unique argmax. Each cell: "
            f"{_seeds_note(ctx)}. {WORLD_HAS_NO_EFFECT} "
            + (f"At Δ = {', '.join(format(g['u'], 'g') for g in frozen)} the store freezes and P(left) stays near 0.5: those "
               "cells exist only because of the guard. " if frozen else "")
            + "Each follows the thesis' trend (smaller θ or Δ: slower), and ours is faster because it keeps fewer data "
            "than the thesis' times imply at 20 Hz.")
    return Section("table-3.1", "Adaptation time over θ and Δ (Table 3.1)", rows, {"seeds": ctx.seed_list, "grid": grid},
                   [path, png], text,
                   "table-3.1: settle " + ", ".join(_secs(g["over_seeds"]["decision"]["settle_s"]["median"]) for g in grid)
                   + " s (thesis: 0.50 … 75 s); median over " + f"{len(worlds)} seeds")


def _csv(x: float) -> str:
    """A number for CSV: empty for never (inf) or not applicable (nan)."""
    return "" if x is None or not math.isfinite(x) else f"{x:g}"


def frequency(ctx: Context) -> Section:
    rates = [1, 2, 5, 10, 20, 50] if ctx.short else [1, 2, 5, 10, 20, 50, 100, 200]
    period = 12.0 if ctx.short else 60.0
    base = two_behaviors(ctx, period)
    per_rate = []
    for rate in rates:
        worlds = [run_spec(with_overrides(base, rate_hz=rate, seed=s)) for s in ctx.seed_list]
        for seed, w in zip(ctx.seed_list, worlds):  # what settle needs, for tests/python/test_report_figures.py
            write_log_csv({k: w.log[k] for k in ("demonstrated", "prior_kept")},
                          ctx.out / f"rate{rate}_seed{seed}_log.csv")
        keep_all = [replay(w, rule={"kind": "keep_all"}).result for w in worlds]
        rap = lambda x: period / x if math.isfinite(x) else 0.0  # noqa: E731
        per_rate.append({
            "rate_hz": rate,
            "argmax": spread([rap(w.switches[0].adaptation_s) for w in worlds]),
            "settle": spread([rap(w.switches[0].settle_s) for w in worlds]),
            "keep_all": spread([rap(w.switches[0].adaptation_s) for w in keep_all]),
            "argmax_data": _ticks(worlds[0].switches[0].adaptation_s, rate),
            "settle_data": _ticks(worlds[0].switches[0].settle_s, rate),
            "keep_all_data": _ticks(keep_all[0].switches[0].adaptation_s, rate),
            "store_before": _store(worlds[0], _period(worlds[0], 0).begin - 1),
            "keep_all_before": _store(keep_all[0], _period(keep_all[0], 0).begin - 1)})
    with_sig = [p["settle"]["median"] for p in per_rate]
    by_argmax = [p["argmax"]["median"] for p in per_rate]
    without = [p["keep_all"]["median"] for p in per_rate]
    delta = [w / s if s > 0 else math.nan for s, w in zip(with_sig, without)]
    path = plots.lines(rates, {"with significance, by settle": with_sig, "with significance, by argmax": by_argmax,
                               "without (KeepAll), by argmax": without}, ctx.out / "fig3_24_frequency.png",
                       "Rapidness against observation frequency (Fig. 3.24)", "observation frequency ν [Hz]", "rapidness",
                       logx=True, logy=True)
    csv = ctx.out / "frequency.csv"
    csv.write_text("rate_hz,rapidness_settle,rapidness_argmax,rapidness_keep_all,delta\n" +
                   "".join(f"{r},{_csv(a)},{_csv(b)},{_csv(c)},{_csv(d)}\n"
                           for r, a, b, c, d in zip(rates, with_sig, by_argmax, without, delta)))
    rows = [Row(f"ν = {p['rate_hz']} Hz", f"{_rapids(p['settle']['per_seed'])} by settle, {_rapids(p['argmax']['per_seed'])} "
                f"by argmax; KeepAll {_rapids(p['keep_all']['per_seed'])} (δ = {d:.3f})", "rises with ν",
                f"The rule keeps {p['settle_data']} 'left' data to settle and needs {p['argmax_data']} to argmax (store "
                f"before the change {p['store_before']}), the same count at every ν, so its time is count/ν; KeepAll holds "
                f"{p['keep_all_before']} (forward:left) at the change and needs {p['keep_all_data']} 'left' data to outnumber "
                "them, a whole period at any ν, so its rapidness stays near 1.")
            for p, d in zip(per_rate, delta)]
    store = largest_store(run_spec(with_overrides(base, rate_hz=rates[0])))
    text = (f"Two behaviors, {period:.0f} s of demonstration each (the second kept on so KeepAll can adapt too), "
            "θ = 1e-6, Δ = 0.5. Rapidness = time between changes / adaptation time (by settle: compared with the "
            "thesis; by argmax beside it); δ = rapidness without / with significance (by settle). "
            f"Figures: {_seeds_note(ctx)}. {WORLD_HAS_NO_EFFECT} The thesis' δ → 1 at low frequency needs a period "
            f"holding fewer data than the rule keeps ({store}): below {store / period:.2f} Hz for {period:.0f} s periods, "
            "outside the loop's 1–1000 Hz.")
    figures = {"seeds": ctx.seed_list, "rate_hz": rates, "rapidness_significance": with_sig,
               "rapidness_significance_argmax": by_argmax, "rapidness_keep_all": without, "delta": delta,
               "per_rate": per_rate}
    return Section("frequency", "Rapidness against observation frequency (3.7, Fig. 3.24)", rows, figures, [path, csv], text,
                   "frequency: rapidness by settle " + ", ".join(f"{r} Hz {a:.0f}" for r, a in zip(rates, with_sig))
                   + f"; median over {len(ctx.seed_list)} seeds")


# ---------------------------------------------------------------- the choice of θ and Δ (3.5.1, Figs. 3.9-3.11)

def _learning(theta: float, u: float, criterion: str, n: int) -> tuple[int, np.ndarray]:
    """A fresh 3-behavior learner taught one behavior n times: the data it keeps before E < θ
    (the learning time, in data) and P(b1) after each datum."""
    learner = core.PreferenceLearner(3, core.SignificanceConfig(theta=theta, u=u, criterion=criterion))
    trace = learner.observe_batch(np.zeros(n, dtype=np.int32))
    kept = np.flatnonzero(trace["kept"])
    return (int(kept[-1]) + 1 if kept.size else 0), np.asarray(trace["prior"])[:, 0]


SIGNAL_NOTE = ("No world and no seed: a fresh three-behavior learner is taught one behavior at 20 Hz (the learner "
               "alone, as in 3.5.1); the learning time is until the data stop being kept (E < θ), region a.")


def fig_3_9(ctx: Context) -> Section:
    us = [0.05, 0.1, 0.15, 0.2, 0.25, 0.3, 0.35, 0.4, 0.45, 0.5]
    rate, theta = 20.0, 1e-6
    data = {c: [_learning(theta, u, c, 4000)[0] for u in us] for c in ("decision", "observed")}
    secs = {f"{c} criterion": [d / rate for d in v] for c, v in data.items()}
    path = plots.lines(us, secs, ctx.out / "fig3_9_learning_time_vs_u.png",
                       f"Learning time against the integration limit u, θ = {theta:g} (Fig. 3.9)",
                       "integration limit u (area Δ)", "learning time [s] at 20 Hz", logy=True)
    csv = ctx.out / "fig3_9.csv"
    csv.write_text("u,data_decision,data_observed\n" + "".join(f"{u:g},{a},{b}\n" for u, a, b in
                                                               zip(us, data["decision"], data["observed"])))
    d = data["decision"]
    trend = all(a >= b for a, b in zip(d, d[1:]))
    rows = [Row(f"u = {u:g}", f"{a} data ({a / rate:.2f} s); observed {b} data", "fewer data as u grows (a curve)",
                f"{'Fewer' if k and a < d[k - 1] else 'As many'} data than at u = {us[k - 1]:g} ({d[k - 1]})" if k else
                "The smallest area: the confidence needs the most data to stop changing by θ.")
            for k, (u, a, b) in enumerate(zip(us, data["decision"], data["observed"]))]
    same = data["decision"] == data["observed"]
    text = (SIGNAL_NOTE + f" As in the thesis, a larger area needs fewer data ({'monotone' if trend else 'not monotone'} "
            f"here: {d[0]} data at u = {us[0]:g}, {d[-1]} at u = {us[-1]:g}). The `decision` and `observed` criteria "
            f"{'keep the same data here (one behavior taught: the largest change is its own)' if same else 'differ here'}.")
    return Section("fig-3.9", "Learning time against the area of integration (3.5.1, Fig. 3.9)", rows,
                   {"u": us, "theta": theta, "rate_hz": rate, "data": data}, [path, csv], text,
                   f"fig-3.9: learning time {d[0] / rate:.2f} s (u = {us[0]:g}) … {d[-1] / rate:.2f} s (u = {us[-1]:g}), θ = 1e-6")


def fig_3_10(ctx: Context) -> Section:
    thetas = [1e-1, 1e-2, 1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10]
    rate, u = 20.0, 0.5
    data = {c: [_learning(t, u, c, 4000)[0] for t in thetas] for c in ("decision", "observed")}
    secs = {f"{c} criterion": [d / rate for d in v] for c, v in data.items()}
    path = plots.lines(thetas, secs, ctx.out / "fig3_10_learning_time_vs_theta.png",
                       f"Learning time against θ, u = {u:g} (Fig. 3.10)", "threshold θ", "learning time [s] at 20 Hz",
                       logx=True)
    csv = ctx.out / "fig3_10.csv"
    csv.write_text("theta,data_decision,data_observed\n" + "".join(f"{t:g},{a},{b}\n" for t, a, b in
                                                                  zip(thetas, data["decision"], data["observed"])))
    d = data["decision"]
    rows = [Row(f"θ = {t:g}", f"{a} data ({a / rate:.2f} s); observed {b} data", "shorter as θ grows (a curve)",
                (f"{a - d[k - 1]} more data than at θ = {thetas[k - 1]:g}: a smaller θ keeps data longer" if k else
                 "The largest θ: the first data already change the confidence by less."))
            for k, (t, a, b) in enumerate(zip(thetas, data["decision"], data["observed"]))]
    same = data["decision"] == data["observed"]
    text = (SIGNAL_NOTE + f" A higher θ needs fewer data ({d[0]} at θ = {thetas[0]:g}, {d[-1]} at θ = {thetas[-1]:g}). The "
            f"`decision` and `observed` criteria {'keep the same data here' if same else 'differ here'}.")
    return Section("fig-3.10", "Learning time against the threshold θ (3.5.1, Fig. 3.10)", rows,
                   {"theta": thetas, "u": u, "rate_hz": rate, "data": data}, [path, csv], text,
                   f"fig-3.10: learning time {d[0] / rate:.2f} s (θ = {thetas[0]:g}) … {d[-1] / rate:.2f} s (θ = {thetas[-1]:g}), u = 0.5")


def fig_3_11(ctx: Context) -> Section:
    thetas = [1e-2, 1e-4, 1e-6, 1e-8, 1e-10, 1e-12]
    rate, u, n = 20.0, 0.5, 200
    curves = {t: _learning(t, u, "decision", n) for t in thetas}
    t_axis = np.arange(1, n + 1) / rate
    path = plots.probability_over_time(t_axis, {f"θ = {t:g}": c[1] for t, c in curves.items()}, 0.95,
                                       ctx.out / "fig3_11_probability_vs_theta.png",
                                       "P(b1) over time for several θ, against 0.95 (Fig. 3.11)")
    final = {t: float(c[1][-1]) for t, c in curves.items()}
    csv = ctx.out / "fig3_11.csv"
    csv.write_text("theta,kept,p_final,reaches_095\n" + "".join(f"{t:g},{curves[t][0]},{final[t]:.6f},{int(final[t] >= 0.95)}\n"
                                                                for t in thetas))
    rows = [Row(f"θ = {t:g}", f"P(b1) = {final[t]:.3f} after {curves[t][0]} kept data "
                f"({'reaches' if final[t] >= 0.95 else 'below'} 0.95)", "1e-6 reaches 0.95; higher θ fail",
                f"With the `mean` estimator P = (1 + n)/(3 + n) = (1 + {curves[t][0]})/(3 + {curves[t][0]}) once the data "
                f"stop being kept; 0.95 needs n ≥ {math.ceil((3 * 0.95 - 1) / (1 - 0.95) - 1e-9)}.")
            for t in thetas]
    reach = [t for t in thetas if final[t] >= 0.95]
    text = (SIGNAL_NOTE + " As in the thesis a higher θ stops short of 0.95; with our default `mean` estimator "
            f"(1 + n)/(m + Σn) the first θ to reach it is {reach[0]:g}" if reach else SIGNAL_NOTE + " No θ shown reaches 0.95.") + \
        " (the thesis chose 1e-6; its n_j/Σn estimator is 1 from the first datum of a single behavior)."
    return Section("fig-3.11", "Probability of the behavior over time for several θ (3.5.1, Fig. 3.11)", rows,
                   {"theta": thetas, "u": u, "rate_hz": rate, "kept": {f"{t:g}": curves[t][0] for t in thetas},
                    "p_final": {f"{t:g}": final[t] for t in thetas}}, [path, csv], text,
                   "fig-3.11: P(b1) settles at " + ", ".join(f"{final[t]:.3f} (θ = {t:g})" for t in thetas))


# ---------------------------------------------------------------- policy experiments (4.5)

SENSOR_5 = 4  # the thesis counts sensors from 1, left to right: sensor 5 is the one at -10 degrees


def _policy_plots(r: RunResult, ctx: Context, stem: str, name: str) -> list[Path]:
    rate = float(r.spec["rate_hz"])
    files = [plots.cpt_of_sensor(r, SENSOR_5, ctx.out / f"{stem}_cpt_sensor5.png", f"CPT of sensor 5 and its store, {name} (Fig. 4.6)"),
             plots.integrated_belief(r, ctx.out / f"{stem}_behavior_probability.png",
                                     f"Behavior probabilities during policy adaptation, {name} (Figs. 4.7/4.11)"),
             plots.sensor_change(r, SENSOR_5, 0, ctx.out / f"{stem}_change_sensor5_near.png",
                                 f"E of (sensor 5 = near), {name} (Fig. 4.8)")]
    ps = periods(r.spec, len(r.log["time"]))
    # the world as it was at the end of each period (wanderers and robot there), replayed once
    snapshots = plots.world_at(r, [t for p in ps for t in (p.begin, p.end)])
    for k, p in enumerate(ps):
        files.append(plots.trajectory(r, ctx.out / f"{stem}_trajectory_{p.label}_{p.begin}.png",
                                      f"{name}: {p.label}, {p.begin / rate:.0f}–{p.end / rate:.0f} s (Figs. 4.9/4.10)",
                                      p.begin, p.end, snapshot=snapshots[2 * k + 1]))
    return files


def _own_actions(spec: dict[str, Any], ctx: Context) -> dict[str, float]:
    """The same scenario with the user letting go half of the time (duty 20 s / 10 s on): how often
    the robot's own actions, after the switch, are what the new policy wants."""
    period = 8.0 if ctx.short else 20.0
    handover = dict(spec, teacher=dict(spec["teacher"], duty=[period, period / 2]))
    r = run_spec(handover)
    log = r.log
    switch = int(spec["teacher"]["schedule"][-1][0])
    own = ~np.asarray(log["teaching"], dtype=bool)
    own[:switch] = False
    intended, alternative, action = (np.asarray(log[k]) for k in ("intended", "alternative", "action"))
    informative = own & (intended != alternative) & (intended >= 0) & (alternative >= 0)
    return {"own_ticks": int(own.sum()), "own_agree": float(np.mean(action[own] == intended[own])) if own.any() else math.nan,
            "informative_ticks": int(informative.sum()),
            "informative_agree": float(np.mean(action[informative] == intended[informative])) if informative.any() else math.nan,
            "informative_agree_previous": float(np.mean(action[informative] == alternative[informative])) if informative.any() else math.nan}


def late_agreement(r: RunResult) -> list[float]:
    """Per switch: how often the robot's choice was the new policy's on the informative ticks of
    the last third of the period (how far it got, adapted or not)."""
    log = r.log
    predicted, intended, alternative = (np.asarray(log[k]) for k in ("predicted", "intended", "alternative"))
    out = []
    for p in periods(r.spec, len(predicted))[1:]:
        late = slice(p.end - (p.end - p.begin) // 3, p.end)
        informative = (intended[late] != alternative[late]) & (alternative[late] >= 0)
        out.append(float(np.mean(predicted[late][informative] == intended[late][informative])) if informative.any() else math.nan)
    return out


def representation_check(r: RunResult) -> dict[str, float]:
    """Can a rule hold the last policy at all? A fresh learner per rule is given only the
    demonstrations of the last policy's periods (no switch to follow); then its choice is compared
    with that policy on the last period's informative ticks. 1.0: the naive-Bayes network holds
    the policy exactly; less: the rule's stores lose what the policy needs."""
    log, spec = r.log, r.spec
    ps = periods(spec, len(log["time"]))
    last = ps[-1]
    mask = np.zeros(len(log["time"]), dtype=bool)
    for p in ps:
        if p.label == last.label:
            mask[p.begin:p.end] = True
    states = np.ascontiguousarray(np.asarray(log["states"], dtype=np.int32))
    taught = np.asarray(log["demonstrated"], dtype=np.int32)
    mask &= taught >= 0
    intended, alternative = np.asarray(log["intended"]), np.asarray(log["alternative"])
    informative = np.zeros_like(mask)
    informative[last.begin:last.end] = True
    informative &= (intended != alternative) & (alternative >= 0)
    out = {}
    if not informative.any():
        return out
    sig = spec["learner"]["rule"]
    for rule in [sig, {"kind": "significance", "forget": "none"}] + baseline_rules(spec, r):
        learner = core.Scenario.from_json(json.dumps(with_overrides(spec, rule=rule, duration_s=0))).learner
        learner.observe_batch(states[mask], np.ascontiguousarray(taught[mask]))
        choice = learner.posterior_batch(states[informative]).argmax(axis=1)
        out[rule_label(rule)] = float(np.mean(choice == intended[informative]))
    return out


def _pct(values: list[float]) -> str:
    """median [min, max] of shares as percentages (NaN: no such ticks in a seed, left out)."""
    v = [x for x in values if not math.isnan(x)]
    return _spread_text(v, lambda x: f"{100 * x:.0f}") + " %" if v else "-"


def _policy_target(ctx: Context, builtin: str, name: str, title: str, key: str) -> Section:
    """The old design (the thesis' near/far policies, the per-proposition learner): every figure
    over the context's seeds, median [min, max]."""
    spec = _shorten(_spec(builtin, ctx), ctx, 0.5)
    r = run_spec(spec)
    files = _write_run(r, ctx, key) + _policy_plots(r, ctx, key, name)
    allr = _over_seeds(ctx, spec, r)
    seeded = [with_overrides(spec, seed=seed) for seed in ctx.seed_list]
    nones = [run_spec(with_overrides(x, forget="none")) for x in seeded]
    owns = [_own_actions(x, ctx) for x in seeded]
    helds = [representation_check(x) for x in allr]
    lates, lates_none = [late_agreement(x) for x in allr], [late_agreement(x) for x in nones]
    n = len(r.switches)
    over = {f"switch_{k + 1}": {"to": s.to, "adaptation_s": spread(_field(allr, k, "adaptation_s")),
                                "rapidness": spread(_field(allr, k, "rapidness"))} for k, s in enumerate(r.switches)}
    figures = {"seeds": ctx.seed_list, "over_seeds": over, "switches": _switch_figures(r),
               "forget_none_switches": _switch_figures(nones[0]), "own_actions": owns[0], "own_actions_per_seed": owns,
               "representation_check": helds[0], "representation_check_per_seed": helds,
               "late_agreement": lates[0], "late_agreement_per_seed": lates, "late_agreement_forget_none_per_seed": lates_none,
               "forget_none_adaptation_s": [spread(_field(nones, k, "adaptation_s")) for k in range(len(nones[0].switches))],
               "collisions": int(np.asarray(r.log["collisions"])[-1])}
    rows = [
        Row(f"policy adaptation after {s.to} ({_seeds_note(ctx)})", _times(_field(allr, k, "adaptation_s")), "a few trials",
            "Measured on the informative ticks only (where the new and the previous policy disagree), ≥ 95 % agreement "
            "in every later window of 20.") for k, s in enumerate(r.switches)]
    rows.append(Row("rapidness (median [min, max] over seeds)",
                    ", ".join(_rapids(_field(allr, k, "rapidness")) for k in range(n)), "0.66",
                    "The thesis' 0.66 means adaptation took 1.5 switch intervals; ours switches after 60 s."))
    rows.append(Row("agreement with the new policy, informative ticks of each period's last third",
                    ", ".join(_pct([x[k] for x in lates]) for k in range(n)) + " (forget='none': " +
                    ", ".join(_pct([x[k] for x in lates_none if k < len(x)]) for k in range(n)) + ")", "—",
                    f"How far the robot got, adapted or not; {_seeds_note(ctx)}."))
    rows.append(Row("with forget='none' in the proposition stores", ", ".join(_times(_field(nones, k, "adaptation_s")) for k in range(n)),
                    "—", "design.md §4.6's open question: eviction on a switch is what makes the policy stores adapt fast."))
    rows.append(Row("robot's own actions after the switch (user lets go half the time)",
                    f"{_pct([o['informative_agree'] for o in owns])} of the informative ticks follow the new policy "
                    f"({_pct([o['own_agree'] for o in owns])} of all own ticks)", "follows the new policy",
                    f"The rest, {_pct([o['informative_agree_previous'] for o in owns])} of the informative ticks, follow the "
                    f"previous policy or neither: what the learner does when the user lets go; {_seeds_note(ctx)}."))
    if helds[0]:
        rows.append(Row(f"representation check: the last policy ({r.switches[-1].to if r.switches else '-'}) taught alone, "
                        "agreement on its informative ticks",
                        "; ".join(f"{k} {_pct([h[k] for h in helds])}" for k in helds[0]), "—",
                        "Below 100 %, the rule's stores cannot hold the policy even without a switch: a proposition "
                        "store such as (sensor i, far) sees a mixed policy (mostly forward, now and then a turn), and "
                        f"any bounded or recency-weighted store there forgets the turns' share, which the CPT needs; "
                        f"{_seeds_note(ctx)}."))
    text = ("The teacher's policies are functions of the discretized state (PolicyTeacher); switches after "
            f"{', '.join(str(w) for w, _ in spec['teacher']['schedule'][1:])} steps at 20 Hz (the thesis switched after "
            "200 steps; at our 0.3 m/s a 10 s phase rarely meets the obstacle). Sensor 5 is the one at −10°.")
    return Section(key.replace("_", "-"), title, rows, figures, files, text,
                   f"{key.replace('_', '-')}: policy adaptation "
                   f"{', '.join(_times(_field(allr, k, 'adaptation_s')) for k in range(n))}, rapidness "
                   f"{', '.join(_rapids(_field(allr, k, 'rapidness')) for k in range(n))} (thesis: 0.66); "
                   f"over {len(allr)} seeds")


def _wrong_choices_row(measure: str, entry: dict[str, Any], where: str) -> Row:
    """A policy period's (or the autonomy's) wrong choices on informative ticks and how many came
    in states the current mode had not been taught, over the seeds (policy.py's summary entry)."""
    from . import policy

    def fmt(key: str) -> str:
        return policy.fmt_range(entry[key]["per_seed"], digits=0)

    return Row(f"{measure} on informative ticks / of them in states the policy was not taught",
               f"{fmt('wrong')} / {fmt('wrong_untaught')}", "—",
               f"of {fmt('informative_ticks')} informative ticks; {sum(entry['wrong_untaught']['per_seed'])} of "
               f"{sum(entry['wrong']['per_seed'])} over the seeds {where}")


def _policy_levels(ctx: Context, builtin: str, title: str, old: Section) -> Section:
    """The policy experiment of design.md §9.3 over five seeds (policy.py), with the old design's
    section (the thesis' near/far policies and the per-proposition learner) beside it."""
    from . import policy

    dynamic = "dynamic" in builtin
    seeds = tuple(range(ctx.seed, ctx.seed + 5))
    res = policy.experiment(builtin, ctx.out, seeds=seeds, short=ctx.short)
    first = json.loads((ctx.out / f"{builtin}_scenario.json").read_text())
    switches = runs_measure(first, read_log_csv(ctx.out / f"{builtin}_log.csv"))  # the scenario's learner, first seed
    rows = []
    for crit, figure, met in policy.done_when(res, dynamic):
        rows.append(Row(f"done-when: {crit}", figure, "—", "met" if met else "NOT met"))
    for learner, label in policy.LEARNERS.items():
        s = res["learners"][learner]["summary"]
        for k, p in enumerate(s["periods"]):
            name = f"{label}, period {k + 1} ({p['policy']})"
            if k > 0:
                rows.append(Row(f"{name}: adaptation (5 seeds, median [min, max])",
                                policy.fmt_range(p["adaptation_s"]["per_seed"], " s") + f", adapted on {p['adapted_on']}/5",
                                "a few trials" if k == 1 else "—", "first informative tick from which every later window of "
                                "20 agrees ≥ 95 %"))
            late = p["last_third_agreement"]["per_seed"]
            rows.append(Row(f"{name}: agreement, last third", policy.fmt_range(late, pct=True), "—",
                            f"the thesis gives no per-period agreement; the learner's choice before each datum against "
                            f"the teacher's on the period's last third of informative ticks: "
                            f"{sum(1 for v in late if v is not None and v >= 0.95)} of {len(late)} seeds ≥ 95 %"))
            if "wrong_untaught" in p:
                rows.append(_wrong_choices_row(f"{name}: wrong choices", p, "were guesses in a state the current mode "
                                               "held nothing for (the generalizer, §4.11), the rest its own store"))
            if learner == "state":
                rows.append(Row(f"teacher's run, period {k + 1} ({p['policy']}): moving / informative states / top state",
                                f"{policy.fmt_range(p['moving']['per_seed'], pct=True)} / "
                                f"{policy.fmt_range(p['informative_states']['per_seed'], digits=0)} / "
                                f"{policy.fmt_range(p['top_state_share']['per_seed'], pct=True)}",
                                "—", "issue 12 item 1: ≥ 90 %, ≥ 10, ≤ 40 %"))
        a = s["autonomy"]
        if a:
            task = (f"collisions/min {policy.fmt_range(a['collisions_per_min']['per_seed'], digits=1)}" if a["policy"] == "avoid"
                    else f"within 1 m of an obstacle {policy.fmt_range(a['within_1m']['per_seed'], pct=True)}")
            rows.append(Row(f"{label}, autonomy ({a['policy']}, 60 s after the handover): own actions = policy, "
                            "informative ticks", policy.fmt_range(a["agreement"]["per_seed"], pct=True) + "; " + task,
                            "follows the new policy",
                            f"the teacher lets go and the robot drives by argmax Bel; "
                            f"{sum(1 for v in a['agreement']['per_seed'] if v is not None and v >= 0.95)} of "
                            f"{len(a['agreement']['per_seed'])} seeds agree ≥ 95 % with the {a['policy']} policy"))
            if "wrong_untaught" in a:
                rows.append(_wrong_choices_row(f"{label}, autonomy: wrong own actions", a,
                                               "in states the robot met on its own and was never taught"))
    rows += [Row(f"old design: {r.measure}", r.ours, r.thesis, r.note) for r in old.rows]
    figures = {"seeds": list(seeds), "switches": [dataclasses.asdict(x) for x in switches],
               "levels": {k: v for k, v in res.items() if k != "files"}, "old_design": old.figures}
    files = [Path(f) for f in res["files"]] + old.files
    text = (f"New design (design.md §5.3, §6.3, §4.11): `{builtin}`, the `levels` avoid / approach pair over near (< 1 m), "
            "mid (< 2.5 m) and far, turns as arcs (0.15 m/s), a start pose drawn per seed, 60 s per policy, then 60 s "
            f"of autonomy; seeds {seeds[0]}–{seeds[-1]}, median [min, max], every figure from the written logs (policy.py). "
            "Beside it the old design (the thesis' near/far policies, the per-proposition PolicyLearner): "
            f"`{builtin}_thesis`, {_seeds_note(ctx)}. " + old.text)
    st = res["learners"]["state"]["summary"]
    adapt = [policy.fmt_range(p["adaptation_s"]["per_seed"], " s") for p in st["periods"][1:]]
    head = (f"{builtin.replace('_', '-')}: StateLearner adaptation {', '.join(adapt)}; autonomy "
            f"{policy.fmt_range(st['autonomy']['agreement']['per_seed'], pct=True) if st['autonomy'] else '-'} (5 seeds)")
    return Section(builtin.replace("_", "-"), title, rows, figures, files, text, head)


def policy_static(ctx: Context) -> Section:
    old = _policy_target(ctx, "policy_static_thesis", "static obstacle", "Avoid → approach, static obstacle (4.5, Figs. 4.6–4.10)",
                         "policy_static_thesis")
    return _policy_levels(ctx, "policy_static", "Avoid → approach, static obstacle (4.5, Figs. 4.6–4.10)", old)


def policy_dynamic(ctx: Context) -> Section:
    old = _policy_target(ctx, "policy_dynamic_thesis", "dynamic obstacles",
                         "Avoid → approach → avoid among wandering robots (4.5, Fig. 4.11)", "policy_dynamic_thesis")
    return _policy_levels(ctx, "policy_dynamic", "Avoid → approach → avoid among wandering robots (4.5, Fig. 4.11)", old)


# ---------------------------------------------------------------- baselines

BASELINE_SCENARIOS = ("preference_tjunction", "preference_corridor", "preference_peoplebot", "policy_static", "policy_dynamic")


def baseline_rules(spec: dict[str, Any], significance: RunResult) -> list[dict[str, Any]]:
    """KeepAll; Window(n) holding as much as the significance rule's largest store; Forgetting with
    the matching memory 1 - 1/n."""
    n = largest_store(significance)
    return [{"kind": "keep_all"}, {"kind": "window", "n": n}, {"kind": "forgetting", "decay": round(1 - 1 / n, 4)}]


def baselines(ctx: Context) -> Section:
    table = []
    for name in BASELINE_SCENARIOS:
        spec = _shorten(_spec(name, ctx), ctx, 0.5 if name.startswith("policy") else 0.4 if "tjunction" in name else 0.2)
        sig = run_spec(spec)
        rules = [spec["learner"]["rule"]] + baseline_rules(spec, sig)  # the baselines sized on the first seed's run
        for rule in rules:
            first = sig if rule is rules[0] else run_spec(with_overrides(spec, rule=rule))
            allr = _over_seeds(ctx, with_overrides(spec, rule=rule), first)
            n = len(first.switches)
            table.append({"scenario": name, "rule": rule_label(rule),
                          "adaptation_s": [s.adaptation_s for s in first.switches],
                          "adaptation_median_s": [spread(_field(allr, k, "adaptation_s"))["median"] for k in range(n)],
                          "over_seeds": {"adaptation_s": [spread(_field(allr, k, "adaptation_s")) for k in range(n)],
                                         "rapidness": [spread(_field(allr, k, "rapidness")) for k in range(n)],
                                         "wrong_stable": spread([sum(s.wrong_stable for s in x.switches) for x in allr]),
                                         "kept_max": spread([float(np.nanmax(x.kept)) for x in allr])},
                          "rapidness": [s.rapidness for s in first.switches],
                          "wrong_stable": int(sum(s.wrong_stable for s in first.switches)),
                          "kept": float(np.nanmax(first.kept))})
    path = ctx.out / "baselines.csv"
    with open(path, "w") as f:
        f.write("scenario,rule,switch,adaptation_s_median,adaptation_s_min,adaptation_s_max,rapidness_median,"
                "wrong_stable_total_median,kept_max_median\n")
        for t in table:
            o = t["over_seeds"]
            for k, (a, rp) in enumerate(zip(o["adaptation_s"], o["rapidness"])):
                f.write(f"{t['scenario']},\"{t['rule']}\",{k + 1},{_csv(a['median'])},{_csv(a['min'])},{_csv(a['max'])},"
                        f"{_csv(rp['median'])},{int(o['wrong_stable']['median'])},{_csv(o['kept_max']['median'])}\n")
    png = plots.baselines(table, ctx.out / "baselines.png")
    md = ["| scenario | rule | adaptation after each switch (argmax) | rapidness | wrong choices in stable halves | "
          "kept data (max) |", "|---|---|---|---|---|---|"]
    md += [f"| {t['scenario']} | {t['rule']} | {', '.join(_times(a['per_seed']) for a in t['over_seeds']['adaptation_s'])} | "
           f"{', '.join(_rapids(r['per_seed']) for r in t['over_seeds']['rapidness'])} | "
           f"{_spread_text(t['over_seeds']['wrong_stable']['per_seed'], lambda x: f'{x:.0f}')} | "
           f"{_spread_text(t['over_seeds']['kept_max']['per_seed'], lambda x: f'{x:.0f}')} |" for t in table]
    text = ("Every scenario with the significance rule and the baselines of design.md §4.7 in the same learner, the same "
            "world and seeds. Window(n) holds as much as the significance rule's largest store (first seed), "
            "Forgetting has the same memory (decay 1 − 1/n). 'Wrong in stable halves' counts ticks in the second half "
            "of each teaching period where the learner's choice (preferences: the unique argmax of the prior; "
            "policies: argmax Bel) is not what the user wants. Every cell: "
            f"{_seeds_note(ctx)}. In the preference scenarios the world has no effect on the learner's numbers (the "
            "learner sees only the demonstrated label).")
    sig_rows = [t for t in table if t["rule"].startswith("significance")]
    adapted = sum(all(math.isfinite(a) for a in t["adaptation_median_s"]) for t in sig_rows)
    return Section("baselines", "Baselines side by side", [], {"seeds": ctx.seed_list, "table": table}, [path, png], text,
                   f"baselines: {len(table)} settings over {len(ctx.seed_list)} seeds; significance adapted (median) in "
                   f"{adapted}/{len(sig_rows)} scenarios", "\n".join(md))


TARGETS: dict[str, Callable[[Context], Section]] = {
    "fig-3.9": fig_3_9,
    "fig-3.10": fig_3_10,
    "fig-3.11": fig_3_11,
    "preference-junction": preference_junction,
    "preference-corridor": preference_corridor,
    "preference-peoplebot": preference_peoplebot,
    "no-significance": no_significance,
    "table-3.1": table_3_1,
    "frequency": frequency,
    "policy-static": policy_static,
    "policy-dynamic": policy_dynamic,
    "baselines": baselines,
}


def interactive(ctx: Context) -> Section:
    """The robot that asks (design.md §4.12): experiments/interactive.py. Not part of `all`, so the
    thesis' targets' outputs stay as they were; run it by name."""
    from . import interactive as experiment

    seeds = list(range(ctx.seed, ctx.seed + (2 if ctx.short else 5)))
    figures = experiment.experiment(ctx.out, seeds=seeds, short=ctx.short)
    files = [ctx.out / f for f in figures["files"]] + experiment.write_outputs(figures, ctx.out)
    checks = figures["done_when"]
    table = ("### Done-when (issue 15), medians over the seeds\n\n" + experiment.done_markdown(checks) +
             "\n\n### Every gate, per user change: median [min, max] over the seeds\n\n" + experiment.table_markdown(figures))
    text = (f"Seeds {seeds[0]}–{seeds[-1]}. The user answers only when the robot asks (`teacher.answers: asked`), except "
            "`always` (the user teaches every tick, as in the other targets). Gates: `thesis` (ours: unfamiliar, ambiguous "
            "with τ set online as a quantile for a 1 % budget, contradicted), `cba` (Chernova & Veloso: max Bel < 0.8 or "
            "an undemonstrated state), `cba (matched …)` (its threshold chosen from a grid so its demonstrations come "
            "closest to ours), `thrifty` (ThriftyDAgger-style: doubt 1 − max Bel above its online 99 % quantile). "
            "Demonstrations: ticks with a datum; requests: ticks on which the robot asked; wrong choices: the robot's own "
            "choice (argmax Bel before the tick's datum) against what the user wants, on informative ticks (policies: "
            "where the two policies disagree; preferences: every tick). *First visits*: on the always-teach runs, the "
            "share of the last third's ticks on which the robot meets a state new to the current policy (not met in "
            "that policy's periods before); asking once at each such state would ask that often.")
    crowded = [(c["scenario"], c["first_visits_late_max_median"]) for c in checks
               if c["first_visits_late_max_median"] > experiment.LATE_ASK_LIMIT]
    if crowded:
        text += (" Where that share is above the 2 % criterion, meeting the criterion means leaving at least part of "
                 "those states to the learner's generalizer, unasked: " +
                 ", ".join(f"{name}: {100 * v:.2f} % of the ticks, so at least {100 * (1 - experiment.LATE_ASK_LIMIT / v):.0f} % of them"
                           for name, v in crowded) + ".")
    return Section("interactive", "The robot that asks (thesis 5.3.1, issue 15)", [], figures, files, text,
                   "interactive: " + "; ".join(f"{c['scenario']} demos {100 * c['demo_ratio']:.1f} % of always-teach, "
                                               f"adapted {', '.join(c['adapted'])}" for c in checks), table)


# Targets run by name only (not by `all`, whose outputs stay as they were).
EXTRA_TARGETS: dict[str, Callable[[Context], Section]] = {"interactive": interactive}


def section_markdown(section: Section) -> str:
    lines = [f"## {section.title}", "", f"`rapidadapt reproduce {section.name}`", ""]
    if section.text:
        lines += [section.text, ""]
    if section.table:
        lines.append(section.table)
    else:
        lines += ["| measure | ours | thesis | why they differ |", "|---|---|---|---|"]
        lines += [f"| {r.measure} | {r.ours} | {r.thesis} | {r.note} |" for r in section.rows]
    images = [f for f in section.files if f.suffix == ".png"]
    if images:
        lines += [""] + [f"![{f.stem}]({f.name})" for f in images]
    return "\n".join(lines) + "\n"


COUNT_KEYS = {"kept", "kept_at_end", "kept_max", "trials", "wrong_stable", "own_ticks", "informative_ticks", "collisions",
              "kept_new", "guarded_new", "argmax_data", "settle_data", "keep_all_data"}


def strict_json(value: Any, key: str = "") -> Any:
    """A value strict JSON can hold: a time that never came (inf) or a figure that does not apply
    (nan) becomes null; numpy numbers become Python ones; counts (COUNT_KEYS) become integers."""
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        value = dataclasses.asdict(value)
    if isinstance(value, dict):
        return {str(k): strict_json(v, str(k)) for k, v in value.items()}
    if isinstance(value, (list, tuple, np.ndarray)):
        return [strict_json(v, key) for v in value]
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        x = float(value)
        if not math.isfinite(x):
            return None
        return int(x) if key in COUNT_KEYS and x == int(x) else x
    return value


def reproduce(name: str, out: Path, seed: int = 1, short: bool = False, seeds: int = 5) -> Section:
    """Runs one target into out/<name>/ and writes its figures.json and report.md. Seed-dependent
    figures are median [min, max] over `seeds` seeds from `seed` on."""
    if name not in TARGETS and name not in EXTRA_TARGETS:
        raise ValueError(f"unknown experiment '{name}': allowed are {', '.join([*TARGETS, *EXTRA_TARGETS])}, all")
    folder = out / name
    folder.mkdir(parents=True, exist_ok=True)
    section = {**TARGETS, **EXTRA_TARGETS}[name](Context(folder, seed, short, seeds))
    missing = [r.measure for r in section.rows if not r.note.strip()]
    if missing:
        raise AssertionError(f"{name}: rows without a reason: {missing}")
    figures = folder / "figures.json"
    figures.write_text(json.dumps(strict_json({"target": name, "seed": seed, "short": short, **section.figures}), indent=1,
                                  allow_nan=False) + "\n")
    report = folder / "report.md"
    report.write_text(f"# {section.title}\n\n" + section_markdown(section).split("\n", 1)[1])
    section.files += [figures, report]
    return section


def write_index(sections: list[Section], out: Path, seed: int, short: bool, seeds: int = 5) -> Path:
    """out/report.md: every target's table, with links to its folder."""
    parts = ["# rapidadapt: the thesis' experiments reproduced", "",
             f"Seeds {seed}–{seed + seeds - 1}: seed-dependent figures are median [min, max] over them; logs, plots and "
             f"the sentences that quote one run are seed {seed}'s{' (short setting, not the thesis figures)' if short else ''}. "
             "Each section's data, plots and report are in its folder.", ""]
    for s in sections:
        md = section_markdown(s).replace("](", f"]({s.name}/")
        parts.append(md)
    path = out / "report.md"
    path.write_text("\n".join(parts))
    return path

