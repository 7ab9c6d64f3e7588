"""The thesis' experiments (chapters 3.6, 3.7 and 4.5) in the Box2D world. Each target runs its
scenarios, writes its data (log CSV, figures JSON), its plots (PNG) and a report.md that puts our
figures beside the thesis' with a sentence on each difference. `short` shrinks every run for the
test suite; the figures are then not the thesis' but the files and the code paths are the same."""
from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path
from typing import Any, Callable

import numpy as np

from .. import _core as core
from . import plots
from .runs import (RunResult, largest_store, load_spec, periods, read_log_csv, rule_label, run_spec, scaled,
                   with_overrides, write_log_csv)
from .runs import measure as runs_measure


@dataclasses.dataclass
class Context:
    out: Path           # the target's folder
    seed: int = 1
    short: bool = False  # a quick setting for tests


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


# ---------------------------------------------------------------- preference experiments (3.6)

def preference_junction(ctx: Context) -> Section:
    spec = _shorten(_spec("preference_tjunction", ctx), ctx, 0.4)
    r = run_spec(spec)
    files = _write_run(r, ctx, "junction")
    files.append(plots.preference_counts(r, ctx.out / "fig3_16_kept_data.png",
                                         "Kept data per behavior at the T-junction (Fig. 3.16)", by_teaching_time=True))
    files.append(plots.belief(r, ctx.out / "belief.png", "Bel(B) at the T-junction"))
    s = r.switches[0]
    trials = len(np.flatnonzero(np.diff(np.asarray(r.log["pose"])[:, 1]) < -1.0))  # the robot put back at the start
    figures = {"switches": _switch_figures(r), "trials": trials, "kept_at_end": float(r.kept[-1])}
    rows = [
        Row("adaptation, counted in junction behavior time", _fmt(s.teaching_s), "6.5 s",
            "Ours needs 12 junction data after 22 kept 'right' (0.6 s at 20 Hz); the thesis does not give its rate or θ "
            "for this run."),
        Row("adaptation from the switch, wall clock", _fmt(s.adaptation_s), "—",
            "Includes driving to the next junction: the user can only show a turn there."),
        Row("kept data at the end", f"{r.kept[-1]:.0f}", "bounded (Fig. 3.16)", ""),
    ]
    text = ("The teacher drives the tail of the T, turns right at the junction and is put back at the start; "
            f"after {s.time_s:.0f} s it turns left. Only the ticks in the junction region are data "
            "(`teaches: junctions`): the way there is not a preference.")
    return Section("preference-junction", "Preference at a T-junction (3.6.1, Fig. 3.16)", rows, figures, files, text,
                   f"preference-junction: adaptation {_fmt(s.teaching_s)} of junction behavior "
                   f"({_fmt(s.adaptation_s)} from the switch)")


def _corridor_like(ctx: Context, builtin: str, name: str, stem: str) -> tuple[RunResult, list[Path]]:
    spec = _shorten(_spec(builtin, ctx), ctx)
    r = run_spec(spec)
    files = _write_run(r, ctx, stem)
    files.append(plots.preference_counts(r, ctx.out / f"{stem}_kept_data.png", f"Kept data per behavior, {name}"))
    files.append(plots.confidence_change(r, ctx.out / f"{stem}_confidence_change.png", f"Change of confidence E, {name}"))
    files.append(plots.belief(r, ctx.out / f"{stem}_belief.png", f"Bel(B) with significance evaluation, {name}"))
    return r, files


def preference_corridor(ctx: Context) -> Section:
    r, files = _corridor_like(ctx, "preference_corridor", "virtual corridor", "corridor")
    adapt = [s.adaptation_s for s in r.switches]
    rap = [s.rapidness for s in r.switches]
    interval = r.switches[0].time_s if r.switches else 0.0
    figures = {"switches": _switch_figures(r), "adaptation_s": adapt, "rapidness": rap, "kept_at_end": float(r.kept[-1])}
    rows = [
        Row("adaptation after forward→left", _fmt(adapt[0]), "3.75 s", ""),
        Row("adaptation after left→right", _fmt(adapt[1]) if len(adapt) > 1 else "—", "3.75 s", ""),
        Row(f"rapidness ({interval:.0f} s between changes)", ", ".join(_rapid(x) for x in rap), "20",
            "Ours adapts after 12 contradicting data (0.6 s at 20 Hz): the `decision` criterion and liveness guard "
            "(DESIGN 4.3) replace the thesis' literal E_j test, which locks out a third behavior. The thesis' 3.75 s "
            "is its Table 3.1 entry for θ = 1e-6, Δ = 0.5; see table-3.1 for ours over that grid."),
        Row("kept data (bounded)", f"{r.kept.max():.0f} at most", "small, flat (Fig. 3.17)", ""),
        Row("time to P(new) ≥ 0.95", _fmt(r.switches[0].reach_95_s), "reached (Fig. 3.19)",
            "The default `mean` estimator caps P at (1+22)/(3+22) = 0.92; the thesis' n_j/Σn (`estimator: ml`) "
            "reaches 1."),
    ]
    text = ("The robot drives the corridor's forced turns, trial after trial; the user states the preference "
            "(forward, then left, then right, 75 s each) on every tick (`teaches: stated`), as in the thesis' second "
            "virtual experiment. Fig. 3.17 → corridor_kept_data.png, Fig. 3.18 → corridor_confidence_change.png, "
            "Fig. 3.19 → corridor_belief.png.")
    return Section("preference-corridor", "Preference while driving the corridor (3.6.1, Figs. 3.17–3.19)", rows, figures,
                   files, text, f"preference-corridor: adaptation {', '.join(_fmt(a) for a in adapt)}, rapidness "
                   f"{', '.join(_rapid(x) for x in rap)} (thesis: 3.75 s, 20)")


def preference_peoplebot(ctx: Context) -> Section:
    r, files = _corridor_like(ctx, "preference_peoplebot", "PeopleBot corridor, 5 Hz", "peoplebot")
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
    adapt = [s.adaptation_s for s in r.switches]
    rap = [s.rapidness for s in r.switches]
    second = unstable.switches[-1]
    figures = {"switches": _switch_figures(r), "unstable_switches": _switch_figures(unstable), "early_s": early}
    rows = [
        Row("adaptation after each change", ", ".join(_fmt(a) for a in adapt), "≈ 4.7 s (75 s / 16)",
            "At 5 Hz the same 12 data take 2.4 s."),
        Row("rapidness", ", ".join(_rapid(x) for x in rap), "16", "See preference-corridor for why ours is faster."),
        Row(f"change again {early:g} s later (before stable): adaptation to the third", _fmt(second.adaptation_s),
            "adapts (Fig. 3.22)", "The half-learned second behavior's data are evicted like any other's."),
    ]
    text = ("The real robot's setting of 3.6.2 in the simulated PeopleBot corridor (8.8, 5, 4 m, 2 m wide): 5 Hz, "
            "90 mm/s, 15 °/s. Fig. 3.20 → peoplebot_kept_data.png, Fig. 3.21 → peoplebot_belief.png, "
            "Fig. 3.22 → fig3_22_unstable_switch.png.")
    return Section("preference-peoplebot", "PeopleBot setting (3.6.2, Figs. 3.20–3.22)", rows, figures, files, text,
                   f"preference-peoplebot: adaptation {', '.join(_fmt(a) for a in adapt)}, rapidness "
                   f"{', '.join(_rapid(x) for x in rap)} (thesis: 16)")


def no_significance(ctx: Context) -> Section:
    spec = _shorten(_spec("preference_corridor", ctx, rule="keep_all"), ctx)
    r = run_spec(spec)
    files = _write_run(r, ctx, "keep_all")
    files.append(plots.belief(r, ctx.out / "fig3_23_keep_all_belief.png", "Bel(B) without significance evaluation (Fig. 3.23)"))
    rate = float(spec["rate_hz"])
    s = r.switches[0]
    at40 = int(round(s.time_s * rate + min(40.0, s.time_s) * rate)) - 1
    p_new = float(np.asarray(r.log["prior"])[at40, 1])
    figures = {"switches": _switch_figures(r), "p_left_40s_after": p_new}
    rows = [
        Row("adaptation after each change", ", ".join(_fmt(x.adaptation_s) for x in r.switches), "none within 40 s",
            "KeepAll counts every datum: after 75 s of 'forward' the new behavior needs as many data again."),
        Row(f"P(left) {min(40.0, s.time_s):.0f} s after the change", f"{p_new:.2f}", "below P(forward)", ""),
        Row("rapidness", ", ".join(_rapid(x.rapidness) for x in r.switches), "1 (by definition)",
            "We report 0 for 'did not adapt within the period'; the thesis sets it to 1."),
    ]
    return Section("no-significance", "Without significance evaluation (Fig. 3.23)", rows, figures, files,
                   "The preference-corridor run with the `KeepAll()` rule (Eq. 3.4/3.5).",
                   f"no-significance: adaptation {', '.join(_fmt(x.adaptation_s) for x in r.switches)} (thesis: none in 40 s)")


TABLE_3_1 = [(1e-2, 0.5, 0.50), (1e-3, 0.5, 1.50), (1e-4, 0.5, 2.25), (1e-5, 0.5, 3.50), (1e-6, 0.5, 3.75),
             (1e-6, 0.4, 5.25), (1e-6, 0.3, 9.50), (1e-6, 0.2, 20.90), (1e-6, 0.1, 75.00)]


def two_behaviors(ctx: Context, period: float) -> dict[str, Any]:
    """Section 3.7's setting: two behaviors (forward, then left), `period` s of the first; the second
    taught for two periods so that slow rules can still adapt within it."""
    base = _spec("preference_corridor", ctx)
    base["learner"] = dict(base["learner"], behaviors=2)
    base["teacher"] = dict(base["teacher"], schedule=[[0, "forward"], [period, "left"]])
    base["duration_s"] = 3 * period
    return base


def table_3_1(ctx: Context) -> Section:
    base = two_behaviors(ctx, 12.0 if ctx.short else 60.0)
    variants = {"decision": {"criterion": "decision"}, "observed": {"criterion": "observed"},
                "literal": {"criterion": "observed", "liveness": False}}
    grid = []
    for theta, u, thesis in TABLE_3_1:
        row = {"theta": theta, "u": u, "thesis_s": thesis}
        for key, options in variants.items():
            r = run_spec(with_overrides(base, theta=theta, u=u, **options))
            row[f"{key}_s"] = r.switches[0].adaptation_s
        grid.append(row)
    path = ctx.out / "table3_1.csv"
    keys = list(grid[0])
    path.write_text(",".join(keys) + "\n" + "".join(",".join(f"{g[k]:g}" for k in keys) + "\n" for g in grid))
    rows = [Row(f"θ = {g['theta']:g}, Δ = {g['u']:g}",
                f"{_fmt(g['decision_s'])}; observed {_fmt(g['observed_s'])}; thesis' rule to the letter {_fmt(g['literal_s'])}",
                f"{g['thesis_s']:.2f} s") for g in grid]
    text = ("Adaptation time at 20 Hz for the θ/Δ grid of Table 3.1, in section 3.7's setting (two behaviors, "
            "one minute of the first, then the second): ours with the default `decision` criterion, with `observed` "
            "(both with the liveness guard, which makes them agree), and with the thesis' rule to the letter "
            "(`observed`, no guard). With three behaviors, or Δ < 0.5, the literal rule never adapts (the lockout of "
            "DESIGN 4.3), so the table uses two behaviors; the thesis' own figures for Δ < 0.5 cannot come from the "
            "rule as printed. Each follows the thesis' trend (smaller θ or Δ: slower); the guard makes ours faster, "
            "because a contradicting datum is always kept.")
    return Section("table-3.1", "Adaptation time over θ and Δ (Table 3.1)", rows, {"grid": grid}, [path], text,
                   "table-3.1: " + ", ".join(f"{g['decision_s']:.2f}" if math.isfinite(g["decision_s"]) else "never"
                                             for g in grid) + " s")


def frequency(ctx: Context) -> Section:
    rates = [1, 2, 5, 10, 20, 50] if ctx.short else [1, 2, 5, 10, 20, 50, 100, 200]
    period = 12.0 if ctx.short else 60.0
    base = two_behaviors(ctx, period)
    with_sig, without = [], []
    for rate in rates:
        a = run_spec(with_overrides(base, rate_hz=rate)).switches[0].adaptation_s
        b = run_spec(with_overrides(base, rate_hz=rate, rule="keep_all")).switches[0].adaptation_s
        with_sig.append(period / a if math.isfinite(a) else 0.0)
        without.append(period / b if math.isfinite(b) else 0.0)
    delta = [w / s if s > 0 else math.nan for s, w in zip(with_sig, without)]
    path = plots.lines(rates, {"with significance": with_sig, "without (KeepAll)": without}, ctx.out / "fig3_24_frequency.png",
                       "Rapidness against observation frequency (Fig. 3.24)", "observation frequency ν [Hz]", "rapidness",
                       logx=True, logy=True)
    csv = ctx.out / "frequency.csv"
    csv.write_text("rate_hz,rapidness_significance,rapidness_keep_all,delta\n" +
                   "".join(f"{r},{a},{b},{d}\n" for r, a, b, d in zip(rates, with_sig, without, delta)))
    rows = [Row(f"ν = {r} Hz", f"{a:.1f} with, {b:.2f} without (δ = {d:.3f})", "rises with ν" if k == 0 else "")
            for k, (r, a, b, d) in enumerate(zip(rates, with_sig, without, delta))]
    text = (f"Two behaviors, {period:.0f} s of demonstration each (the second kept on so KeepAll can adapt too), "
            "θ = 1e-6, Δ = 0.5. Rapidness = time between changes / adaptation time; δ = rapidness without / with "
            "significance. As in the thesis the significance rule needs a fixed number of data, so its rapidness grows "
            "with the frequency, while KeepAll's stays about 1. The thesis' δ → 1 at low frequency needs a period "
            "holding fewer data than the rule keeps (22): below 0.4 Hz for 60 s periods, outside the loop's 1–1000 Hz.")
    return Section("frequency", "Rapidness against observation frequency (3.7, Fig. 3.24)", rows,
                   {"rate_hz": rates, "rapidness_significance": with_sig, "rapidness_keep_all": without, "delta": delta},
                   [path, csv], text, "frequency: rapidness " + ", ".join(f"{r} Hz {a:.0f}" for r, a in zip(rates, with_sig)))


# ---------------------------------------------------------------- policy experiments (4.5)

SENSOR_5 = 4  # the thesis counts sensors from 1, left to right: sensor 5 is the one at -10 degrees


def _policy_plots(r: RunResult, ctx: Context, stem: str, name: str) -> list[Path]:
    rate = float(r.spec["rate_hz"])
    files = [plots.cpt_of_sensor(r, SENSOR_5, ctx.out / f"{stem}_cpt_sensor5.png", f"CPT of sensor 5 and its store, {name} (Fig. 4.6)"),
             plots.integrated_belief(r, ctx.out / f"{stem}_behavior_probability.png",
                                     f"Behavior probabilities during policy adaptation, {name} (Figs. 4.7/4.11)"),
             plots.sensor_change(r, SENSOR_5, 0, ctx.out / f"{stem}_change_sensor5_near.png",
                                 f"E of (sensor 5 = near), {name} (Fig. 4.8)")]
    for p in periods(r.spec, len(r.log["time"])):
        files.append(plots.trajectory(r, ctx.out / f"{stem}_trajectory_{p.label}_{p.begin}.png",
                                      f"{name}: {p.label}, {p.begin / rate:.0f}–{p.end / rate:.0f} s (Figs. 4.9/4.10)",
                                      p.begin, p.end))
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


def _policy_target(ctx: Context, builtin: str, name: str, title: str, key: str) -> Section:
    spec = _shorten(_spec(builtin, ctx), ctx, 0.5)
    r = run_spec(spec)
    files = _write_run(r, ctx, key) + _policy_plots(r, ctx, key, name)
    none = run_spec(with_overrides(spec, forget="none"))
    own = _own_actions(spec, ctx)
    held = representation_check(r)
    late, late_none = late_agreement(r), late_agreement(none)
    adapt = [s.adaptation_s for s in r.switches]
    figures = {"switches": _switch_figures(r), "forget_none_switches": _switch_figures(none), "own_actions": own,
               "representation_check": held, "late_agreement": late, "late_agreement_forget_none": late_none,
               "collisions": int(np.asarray(r.log["collisions"])[-1])}
    rows = [
        Row(f"policy adaptation after {s.to}", _fmt(s.adaptation_s), "a few trials",
            "Measured on the informative ticks only (where the new and the previous policy disagree), ≥ 95 % agreement "
            "in every later window of 20.") for s in r.switches]
    rows.append(Row("rapidness", ", ".join(_rapid(s.rapidness) for s in r.switches), "0.66",
                    "The thesis' 0.66 means adaptation took 1.5 switch intervals; ours switches after 60 s."))
    rows.append(Row("agreement with the new policy, informative ticks of each period's last third",
                    ", ".join(f"{100 * a:.0f} %" for a in late) + " (forget='none': " +
                    ", ".join(f"{100 * a:.0f} %" for a in late_none) + ")", "—",
                    "How far the robot got, adapted or not."))
    rows.append(Row("with forget='none' in the proposition stores", ", ".join(_fmt(s.adaptation_s) for s in none.switches),
                    "—", "DESIGN 4.6's open question: eviction on a switch is what makes the policy stores adapt fast."))
    rows.append(Row("robot's own actions after the switch (user lets go half the time)",
                    f"{100 * own['informative_agree']:.0f} % of {own['informative_ticks']} informative ticks follow the new "
                    f"policy ({100 * own['own_agree']:.0f} % of all {own['own_ticks']} own ticks)", "follows the new policy", ""))
    if held:
        rows.append(Row(f"representation check: the last policy ({r.switches[-1].to if r.switches else '-'}) taught alone, "
                        "agreement on its informative ticks",
                        "; ".join(f"{k} {100 * v:.0f} %" for k, v in held.items()), "—",
                        "Below 100 %, the rule's stores cannot hold the policy even without a switch: a proposition "
                        "store such as (sensor i, far) sees a mixed policy (mostly forward, now and then a turn), and "
                        "any bounded or recency-weighted store there forgets the turns' share, which the CPT needs."))
    text = ("The teacher's policies are functions of the discretized state (PolicyTeacher); switches after "
            f"{', '.join(str(w) for w, _ in spec['teacher']['schedule'][1:])} steps at 20 Hz (the thesis switched after "
            "200 steps; at our 0.3 m/s a 10 s phase rarely meets the obstacle). Sensor 5 is the one at −10°.")
    return Section(key.replace("_", "-"), title, rows, figures, files, text,
                   f"{key.replace('_', '-')}: policy adaptation {', '.join(_fmt(a) for a in adapt)}, rapidness "
                   f"{', '.join(_rapid(s.rapidness) for s in r.switches)} (thesis: 0.66)")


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
            rows.append(Row(f"{name}: agreement, last third", policy.fmt_range(p["last_third_agreement"]["per_seed"], pct=True),
                            "—", ""))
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
                            "follows the new policy", ""))
    rows += [Row(f"old design: {r.measure}", r.ours, r.thesis, r.note) for r in old.rows]
    figures = {"seeds": list(seeds), "switches": [dataclasses.asdict(x) for x in switches],
               "levels": {k: v for k, v in res.items() if k != "files"}, "old_design": old.figures}
    files = [Path(f) for f in res["files"]] + old.files
    text = (f"New design (design.md §5.3, §6.3, §4.11): `{builtin}`, the `levels` avoid / approach pair over near (< 1 m), "
            "mid (< 2.5 m) and far, turns as arcs (0.15 m/s), a start pose drawn per seed, 60 s per policy, then 60 s "
            f"of autonomy; seeds {seeds[0]}–{seeds[-1]}, median [min, max], every figure from the written logs (policy.py). "
            "Beside it the old design (the thesis' near/far policies, the per-proposition PolicyLearner): "
            f"`{builtin}_thesis`, seed {ctx.seed}. " + old.text)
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
        results = [(spec["learner"]["rule"], sig)] + [(rule, run_spec(with_overrides(spec, rule=rule)))
                                                      for rule in baseline_rules(spec, sig)]
        for rule, r in results:
            table.append({"scenario": name, "rule": rule_label(rule),
                          "adaptation_s": [s.adaptation_s for s in r.switches],
                          "rapidness": [s.rapidness for s in r.switches],
                          "wrong_stable": int(sum(s.wrong_stable for s in r.switches)),
                          "kept": float(np.nanmax(r.kept))})
    path = ctx.out / "baselines.csv"
    with open(path, "w") as f:
        f.write("scenario,rule,switch,adaptation_s,rapidness,wrong_stable_total,kept_max\n")
        for t in table:
            for k, (a, rp) in enumerate(zip(t["adaptation_s"], t["rapidness"])):
                f.write(f"{t['scenario']},\"{t['rule']}\",{k + 1},{a},{rp},{t['wrong_stable']},{t['kept']}\n")
    md = ["| scenario | rule | adaptation after each switch | rapidness | wrong choices in stable halves | kept data (max) |",
          "|---|---|---|---|---|---|"]
    md += [f"| {t['scenario']} | {t['rule']} | {', '.join(_fmt(a) for a in t['adaptation_s'])} | "
           f"{', '.join(_rapid(x) for x in t['rapidness'])} | {t['wrong_stable']} | {t['kept']:.0f} |" for t in table]
    text = ("Every scenario with the significance rule and the baselines of DESIGN 4.7 in the same learner, the same "
            "world and seed. Window(n) holds as much as the significance rule's largest store, Forgetting has the "
            "same memory (decay 1 − 1/n). 'Wrong in stable halves' counts ticks in the second half of each teaching "
            "period where the learner's choice (preferences: argmax prior; policies: argmax Bel) is not what the user "
            "wants.")
    sig_rows = [t for t in table if t["rule"].startswith("significance")]
    return Section("baselines", "Baselines side by side", [], {"table": table}, [path], text,
                   f"baselines: {len(table)} runs; significance adapted in "
                   f"{sum(all(math.isfinite(a) for a in t['adaptation_s']) for t in sig_rows)}/{len(sig_rows)} scenarios",
                   "\n".join(md))


TARGETS: dict[str, Callable[[Context], Section]] = {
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


def _json_default(value: Any) -> Any:
    if isinstance(value, (np.integer,)):
        return int(value)
    if isinstance(value, (np.floating,)):
        return float(value)
    raise TypeError(f"not JSON serialisable: {type(value)}")


def reproduce(name: str, out: Path, seed: int = 1, short: bool = False) -> Section:
    """Runs one target into out/<name>/ and writes its figures.json and report.md."""
    if name not in TARGETS:
        raise ValueError(f"unknown experiment '{name}': allowed are {', '.join(TARGETS)}, all")
    folder = out / name
    folder.mkdir(parents=True, exist_ok=True)
    section = TARGETS[name](Context(folder, seed, short))
    figures = folder / "figures.json"
    figures.write_text(json.dumps({"target": name, "seed": seed, "short": short, **section.figures}, indent=1,
                                  default=_json_default, allow_nan=True) + "\n")
    report = folder / "report.md"
    report.write_text(f"# {section.title}\n\n" + section_markdown(section).split("\n", 1)[1])
    section.files += [figures, report]
    return section


def write_index(sections: list[Section], out: Path, seed: int, short: bool) -> Path:
    """out/report.md: every target's table, with links to its folder."""
    parts = ["# rapidadapt: the thesis' experiments reproduced", "",
             f"Seed {seed}{' (short setting, not the thesis figures)' if short else ''}. Each section's data, plots "
             "and report are in its folder.", ""]
    for s in sections:
        md = section_markdown(s).replace("](", f"]({s.name}/")
        parts.append(md)
    path = out / "report.md"
    path.write_text("\n".join(parts))
    return path

