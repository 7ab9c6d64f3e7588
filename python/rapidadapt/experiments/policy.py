"""The policy experiments of design.md §5.3/§6.3/§9.3 (issue 12): the `levels` avoid / approach
pair, taught and then handed over, over several seeds, measured from the written logs.

Per seed and learner one run of the scenario (`policy_static` or `policy_dynamic`): the teacher
teaches through its schedule (60 s per policy), then lets go (teacher.duty) and the robot drives on
its own choices for the rest of the run. Every tick the wanderers' poses are recorded beside the
log (`<stem>_wanderers.csv`), so distances to the obstacles and the trajectory plots use where
they were at that time. All figures come from the log by `measure_log`; tests recompute them from
the CSV files with code of their own.

Measures (design.md §9.3), per seed:
* informative tick: the current policy and the other one of the pair want different behaviors
  in the logged state (the other is computed from the state: both policies are functions of it);
* learning: per switch, adaptation = the first informative tick of the period from which every
  later window of 20 informative ticks has the learner's choice before the demonstration
  (`predicted`) agree >= 95 % with the teacher (`intended`); agreement in the last third of each
  period, on informative ticks;
* autonomy: on the ticks after the handover, the robot's own action against the current policy on
  informative ticks; collisions per minute (avoid), share of ticks within 1 m of an obstacle
  surface (approach);
* non-degeneracy, per teaching period: share of ticks the robot moves (pose change > 1 mm or
  1 mrad), distinct informative states, the largest share one state holds of the informative ticks.
"""
from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from .. import _core as core
from .runs import handover_tick, load_spec, with_overrides, write_log_csv

POLICIES = ("avoid", "approach")
SEEDS = (1, 2, 3, 4, 5)
WINDOW, LEVEL = 20, 0.95
MOVE_M, MOVE_RAD = 1e-3, 1e-3
NEAR_M = 1.0


@dataclasses.dataclass
class PolicyRun:
    spec: dict[str, Any]
    log: dict[str, np.ndarray]
    wanderers: np.ndarray  # ticks x k x 3 (x, y, heading) after each tick
    changes: list[float]   # seconds at which the state learner declared a change ([] for others)
    sources: np.ndarray    # per tick, who answered before it (StateLearner.source: 0 the mode's own store); -1 others


def run(spec: dict[str, Any]) -> PolicyRun:
    """Runs `spec` tick by tick, recording the wanderers' poses after every tick."""
    scenario = core.Scenario.from_json(json.dumps(spec), str(spec.get("name", "<spec>")))
    rate = float(spec["rate_hz"])
    ticks = int(round(float(spec["duration_s"]) * rate))
    parts, wanderers, sources = [], [], []
    k = len(scenario.world.arena.wanderers)
    learner = scenario.learner
    source = getattr(learner, "source", None)
    for _ in range(ticks):
        sources.append(source(scenario.world.states()) if source else -1)  # the state this tick answers in
        parts.append(scenario.loop.run_ticks(1))
        wanderers.append(scenario.world.wanderers() if k else np.zeros((0, 3)))
    log = {key: np.concatenate([p[key] for p in parts]) for key in parts[0]}
    changes = [c / rate for c in learner.changes] if hasattr(learner, "changes") else []
    return PolicyRun(dict(spec), log, np.asarray(wanderers, dtype=float).reshape(ticks, k, 3), changes,
                     np.asarray(sources, dtype=np.int64))


def write_wanderers_csv(wanderers: np.ndarray, path: Path) -> None:
    k = wanderers.shape[1]
    names = [f"w{j}_{c}" for j in range(k) for c in ("x", "y", "theta")]
    np.savetxt(path, wanderers.reshape(len(wanderers), 3 * k), delimiter=",", header=",".join(names), comments="",
               fmt="%.17g")


def write_sources_csv(sources: np.ndarray, path: Path) -> None:
    """One column `source`: who answered before each tick (StateLearner.source; -1: another learner)."""
    np.savetxt(path, sources.reshape(-1, 1), delimiter=",", header="source", comments="", fmt="%d")


def read_wanderers_csv(path: Path) -> np.ndarray:
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    return data.reshape(len(data), -1, 3)


# ---------------------------------------------------------------- schedule

@dataclasses.dataclass
class Phase:
    policy: str
    begin: int
    end: int


def phases(spec: dict[str, Any], ticks: int) -> tuple[list[Phase], Phase | None]:
    """The teaching periods (one per schedule entry, the last ending at the handover) and the
    autonomy phase after the handover (None when the teacher never lets go)."""
    handover = handover_tick(spec, ticks)
    sched = spec["teacher"]["schedule"]
    teach = []
    for k, (step, policy) in enumerate(sched):
        begin = int(step)
        end = int(sched[k + 1][0]) if k + 1 < len(sched) else handover
        teach.append(Phase(policy, begin, min(end, handover)))
    auto = Phase(sched[-1][1], handover, ticks) if handover < ticks else None
    return teach, auto


def other_policy(policy: str) -> str:
    return POLICIES[1 - POLICIES.index(policy)]


def policy_actions(states: np.ndarray, policy: str) -> np.ndarray:
    return np.array([core.PolicyTeacher.act_levels(policy, s) for s in states.astype(np.int64)], dtype=np.int64)


# ---------------------------------------------------------------- measures

def obstacle_distance(arena: Any, pose: np.ndarray, wanderers: np.ndarray) -> np.ndarray:
    """Per tick: the distance from the robot's centre to the nearest obstacle surface (boxes by
    their bounding box, wanderers as discs of their radius)."""
    d = np.full(len(pose), np.inf)
    for outline in arena.obstacles:
        o = np.asarray(outline, dtype=float)
        lo, hi = o.min(axis=0), o.max(axis=0)
        dx = np.maximum.reduce([lo[0] - pose[:, 0], np.zeros(len(pose)), pose[:, 0] - hi[0]])
        dy = np.maximum.reduce([lo[1] - pose[:, 1], np.zeros(len(pose)), pose[:, 1] - hi[1]])
        d = np.minimum(d, np.hypot(dx, dy))
    radii = [w["radius"] for w in arena.wanderers]
    for j, r in enumerate(radii):
        d = np.minimum(d, np.hypot(wanderers[:, j, 0] - pose[:, 0], wanderers[:, j, 1] - pose[:, 1]) - r)
    return d


def adaptation_tick(agree: np.ndarray) -> int:
    """Index into the informative ticks of a period from which every later window of WINDOW
    agrees >= LEVEL (-1: never). Fewer than WINDOW informative ticks left count as one window."""
    n = len(agree)
    if n == 0:
        return -1
    need = LEVEL * WINDOW
    ok_from = n  # smallest i such that every window starting at >= i is fine
    if n < WINDOW:
        return 0 if agree.mean() >= LEVEL else -1
    sums = np.convolve(agree.astype(float), np.ones(WINDOW), "valid")  # window starting at i
    bad = np.flatnonzero(sums < need - 1e-9)
    ok_from = 0 if len(bad) == 0 else int(bad[-1]) + 1
    return ok_from if ok_from <= n - WINDOW else -1


def measure_log(spec: dict[str, Any], log: dict[str, np.ndarray], wanderers: np.ndarray,
                sources: np.ndarray | None = None) -> dict[str, Any]:
    rate = float(spec["rate_hz"])
    n = len(log["time"])
    teach, auto = phases(spec, n)
    states = np.asarray(log["states"], dtype=np.int64)
    intended = np.asarray(log["intended"], dtype=np.int64)
    predicted = np.asarray(log["predicted"], dtype=np.int64)
    action = np.asarray(log["action"], dtype=np.int64)
    pose = np.asarray(log["pose"], dtype=float)
    collisions = np.asarray(log["collisions"], dtype=np.int64)
    step = np.zeros(n, dtype=bool)
    dpos = np.hypot(np.diff(pose[:, 0]), np.diff(pose[:, 1]))
    dth = np.abs((np.diff(pose[:, 2]) + math.pi) % (2 * math.pi) - math.pi)
    step[1:] = (dpos > MOVE_M) | (dth > MOVE_RAD)
    step[0] = True
    keys = np.zeros(n, dtype=np.int64)
    for i in range(states.shape[1]):
        keys = keys * 3 + np.minimum(states[:, i], 2)
    arena = core.Scenario.from_json(json.dumps({**spec, "duration_s": 0.0})).world.arena
    dist = obstacle_distance(arena, pose, wanderers)

    def informative(ph: Phase) -> np.ndarray:
        sl = slice(ph.begin, ph.end)
        other = policy_actions(states[sl], other_policy(ph.policy))
        return np.flatnonzero(intended[sl] != other) + ph.begin

    periods = []
    for k, ph in enumerate(teach):
        inf = informative(ph)
        agree = predicted[inf] == intended[inf]
        counts = np.unique(keys[inf], return_counts=True)[1] if len(inf) else np.zeros(0)
        last = inf[inf >= ph.end - (ph.end - ph.begin) // 3]
        a = adaptation_tick(agree) if k > 0 else -1
        periods.append({
            "policy": ph.policy, "begin_s": ph.begin / rate, "end_s": ph.end / rate,
            "informative_ticks": int(len(inf)),
            **wrong_choices(inf[~agree], sources),
            "adaptation_s": (float(inf[a] - ph.begin) / rate if a >= 0 else math.inf) if k > 0 else None,
            "last_third_agreement": float(np.mean(predicted[last] == intended[last])) if len(last) else math.nan,
            "moving": float(step[ph.begin:ph.end].mean()),
            "informative_states": int(len(counts)),
            "top_state_share": float(counts.max() / len(inf)) if len(inf) else math.nan,
            "within_1m": float(np.mean(dist[ph.begin:ph.end] <= NEAR_M)),
            "collisions_per_min": float(collisions[ph.end - 1] - (collisions[ph.begin - 1] if ph.begin > 0 else 0)) /
            ((ph.end - ph.begin) / rate / 60.0),
        })
    autonomy = None
    if auto is not None:
        inf = informative(auto)
        minutes = (auto.end - auto.begin) / rate / 60.0
        autonomy = {
            "policy": auto.policy, "begin_s": auto.begin / rate, "end_s": auto.end / rate,
            "informative_ticks": int(len(inf)),
            **wrong_choices(inf[action[inf] != intended[inf]], sources),
            "agreement": float(np.mean(action[inf] == intended[inf])) if len(inf) else math.nan,
            "agreement_all": float(np.mean(action[auto.begin:auto.end] == intended[auto.begin:auto.end])),
            "collisions_per_min": float(collisions[auto.end - 1] - collisions[auto.begin - 1]) / minutes,
            "within_1m": float(np.mean(dist[auto.begin:auto.end] <= NEAR_M)),
            "moving": float(step[auto.begin:auto.end].mean()),
        }
    return {"periods": periods, "autonomy": autonomy}


def wrong_choices(wrong: np.ndarray, sources: np.ndarray | None) -> dict[str, int]:
    """The wrong choices on informative ticks (tick indices), and how many of them the learner gave
    in a state its current policy had not been taught (source != 0: a generalizer, the previous
    mode or uniform), when the sources were recorded."""
    out = {"wrong": int(len(wrong))}
    if sources is not None and len(sources) and sources[0] >= 0:
        out["wrong_untaught"] = int(np.sum(sources[wrong] != 0))
    return out


# ---------------------------------------------------------------- summary over seeds

def median_range(values: Sequence[float]) -> tuple[float, float, float]:
    v = np.asarray([x for x in values if x is not None], dtype=float)
    if len(v) == 0:
        return math.nan, math.nan, math.nan
    return float(np.median(v)), float(np.min(v)), float(np.max(v))


def pct_down(share: float) -> str:
    """A share as a percentage rounded down to 0.1 (0.9497 is 94.9 %, not a 95 % it did not reach);
    NaN (no informative tick to count) as "n/a"."""
    return "n/a" if math.isnan(share) else f"{math.floor(1000 * share) / 10:.1f} %"


def fmt_range(values: Sequence[float], unit: str = "", digits: int = 2, pct: bool = False) -> str:
    med, lo, hi = median_range(values)
    if pct:
        return f"{100 * med:.0f} % [{100 * lo:.0f}, {100 * hi:.0f}]"
    f = (lambda x: "never" if math.isinf(x) else f"{x:.{digits}f}")
    return f"{f(med)} [{f(lo)}, {f(hi)}]{unit}"


def summarize(per_seed: dict[int, dict[str, Any]]) -> dict[str, Any]:
    seeds = sorted(per_seed)
    first = per_seed[seeds[0]]
    n_periods = len(first["periods"])
    out: dict[str, Any] = {"seeds": seeds, "periods": [], "autonomy": None}
    for k in range(n_periods):
        col = [per_seed[s]["periods"][k] for s in seeds]
        entry = {"policy": col[0]["policy"]}
        for key in ("adaptation_s", "last_third_agreement", "moving", "informative_states", "top_state_share", "within_1m",
                    "collisions_per_min", "informative_ticks", "wrong", "wrong_untaught"):
            if key not in col[0]:
                continue
            vals = [c[key] for c in col]
            entry[key] = {"per_seed": vals, "median_min_max": median_range(vals) if vals[0] is not None else None}
        entry["adapted_on"] = sum(math.isfinite(c["adaptation_s"]) for c in col) if k > 0 else None
        out["periods"].append(entry)
    if first["autonomy"] is not None:
        col = [per_seed[s]["autonomy"] for s in seeds]
        out["autonomy"] = {"policy": col[0]["policy"]}
        for key in ("agreement", "agreement_all", "collisions_per_min", "within_1m", "moving", "informative_ticks", "wrong",
                    "wrong_untaught"):
            if key not in col[0]:
                continue
            vals = [c[key] for c in col]
            out["autonomy"][key] = {"per_seed": vals, "median_min_max": median_range(vals)}
    return out


def degenerate_checks(summary: dict[str, Any]) -> dict[str, bool]:
    """Issue 12 item 1 on every teaching period and seed."""
    ok_moving = all(v >= 0.9 for p in summary["periods"] for v in p["moving"]["per_seed"])
    ok_states = all(v >= 10 for p in summary["periods"] for v in p["informative_states"]["per_seed"])
    ok_top = all(v <= 0.4 for p in summary["periods"] for v in p["top_state_share"]["per_seed"])
    return {"moving_ge_90pct": ok_moving, "informative_states_ge_10": ok_states, "top_state_le_40pct": ok_top}


# ---------------------------------------------------------------- plots

def trajectories(runs: dict[int, PolicyRun], path: Path, title: str) -> Path:
    """One panel per seed and teaching period / autonomy: the robot's path coloured by policy
    phase, the box, and the wanderers' paths over the same ticks, with the wanderers and the
    robot drawn where they were at the end of the phase."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    seeds = sorted(runs)
    any_run = runs[seeds[0]]
    teach, auto = phases(any_run.spec, len(any_run.log["time"]))
    cols = teach + ([auto] if auto else [])
    arena = core.Scenario.from_json(json.dumps({**any_run.spec, "duration_s": 0.0})).world.arena
    x0, y0, x1, y1 = arena.bounds
    fig, axes = plt.subplots(len(seeds), len(cols), figsize=(2.6 * len(cols), 2.6 * len(seeds)), squeeze=False)
    for r, seed in enumerate(seeds):
        pr = runs[seed]
        pose = np.asarray(pr.log["pose"], dtype=float)
        for c, ph in enumerate(cols):
            ax = axes[r][c]
            for outline in arena.obstacles:
                o = np.asarray(outline)
                ax.fill(o[:, 0], o[:, 1], color="0.3")
            sl = slice(ph.begin, ph.end)
            for j, w in enumerate(arena.wanderers):
                wp = pr.wanderers[sl, j]
                if len(wp):
                    ax.plot(wp[:, 0], wp[:, 1], color="tab:orange", lw=0.6, alpha=0.6)
                    ax.add_patch(plt.Circle((wp[-1, 0], wp[-1, 1]), w["radius"], color="tab:orange"))
            colour = "tab:blue" if ph.policy == "avoid" else "tab:red"
            ax.plot(pose[sl, 0], pose[sl, 1], color=colour, lw=0.8)
            if ph.end > ph.begin:
                ax.plot(pose[ph.begin, 0], pose[ph.begin, 1], "go", ms=3)
                ax.plot(pose[ph.end - 1, 0], pose[ph.end - 1, 1], "ks", ms=3)
            ax.plot([x0, x1, x1, x0, x0], [y0, y0, y1, y1, y0], "k-", lw=1)
            ax.set_xlim(x0 - 0.1, x1 + 0.1)
            ax.set_ylim(y0 - 0.1, y1 + 0.1)
            ax.set_aspect("equal")
            ax.set_xticks([])
            ax.set_yticks([])
            kind = "autonomy" if auto is not None and ph is auto else "taught"
            ax.set_title(f"seed {seed}: {ph.policy} ({kind}) {ph.begin / 20:.0f}-{ph.end / 20:.0f} s", fontsize=7)
    fig.suptitle(title, fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    plt.close(fig)
    return path


def agreement_plot(runs: dict[str, dict[int, PolicyRun]], path: Path, title: str) -> Path:
    """Per learner: the share of informative ticks (moving window of 20) on which the learner's
    choice (taught phases: predicted; autonomy: action) is the current policy's, seed 1..5."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(len(runs), 1, figsize=(8, 2.2 * len(runs)), squeeze=False)
    for ax, (name, by_seed) in zip(axes[:, 0], runs.items()):
        for seed, pr in sorted(by_seed.items()):
            log = pr.log
            n = len(log["time"])
            teach, auto = phases(pr.spec, n)
            states = np.asarray(log["states"], dtype=np.int64)
            intended = np.asarray(log["intended"])
            choice = np.asarray(log["predicted"]).copy()
            if auto is not None:
                choice[auto.begin:] = np.asarray(log["action"])[auto.begin:]
            times, values = [], []
            for ph in teach + ([auto] if auto else []):
                sl = slice(ph.begin, ph.end)
                inf = np.flatnonzero(intended[sl] != policy_actions(states[sl], other_policy(ph.policy))) + ph.begin
                if len(inf) >= WINDOW:
                    agree = np.convolve((choice[inf] == intended[inf]).astype(float), np.ones(WINDOW) / WINDOW, "valid")
                    times.append(np.asarray(log["time"])[inf[WINDOW - 1:]])
                    values.append(agree)
            if times:
                ax.plot(np.concatenate(times), np.concatenate(values), lw=0.7, label=f"seed {seed}")
        for ph in phases(next(iter(by_seed.values())).spec, len(next(iter(by_seed.values())).log["time"]))[0][1:]:
            ax.axvline(ph.begin / 20.0, color="k", lw=0.6, ls="--")
        _, auto = phases(next(iter(by_seed.values())).spec, len(next(iter(by_seed.values())).log["time"]))
        if auto is not None:
            ax.axvspan(auto.begin / 20.0, auto.end / 20.0, color="0.9")
        ax.set_ylim(-0.05, 1.05)
        ax.set_ylabel("agreement")
        ax.set_title(f"{name}: agreement with the current policy, informative ticks (window {WINDOW}; grey: autonomy)",
                     fontsize=8)
        ax.legend(fontsize=6, ncol=5, loc="lower right")
    axes[-1][0].set_xlabel("time [s]")
    fig.suptitle(title, fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    plt.close(fig)
    return path


# ---------------------------------------------------------------- the experiment

LEARNERS = {"state": "StateLearner (§4.11)", "policy": "PolicyLearner (thesis, per proposition)"}


def experiment(builtin: str, out: Path, seeds: Sequence[int] = SEEDS, short: bool = False,
               learners: Sequence[str] = tuple(LEARNERS), state_options: dict[str, Any] | None = None,
               plots: bool = True) -> dict[str, Any]:
    """Runs the scenario for every seed with both learners; writes the logs (seed 1: <key>_log.csv,
    every seed: <key>_<learner>_seed<S>_log.csv and _wanderers.csv), the plots and returns the
    figures."""
    base = load_spec(builtin)
    if short:
        base = short_spec(base)
    key = builtin
    results: dict[str, Any] = {"scenario": base, "learners": {}}
    runs: dict[str, dict[int, PolicyRun]] = {}
    files: list[Path] = []
    for learner in learners:
        runs[learner] = {}
        per_seed = {}
        for seed in seeds:
            spec = with_overrides(base, seed=seed)
            own = spec["learner"]
            if learner == "state":  # the scenario's own state learner, then the caller's options
                spec["learner"] = {**own, "kind": "state", **(state_options or {})}
            else:
                spec["learner"] = {"kind": learner, "behaviors": own["behaviors"], "rule": own["rule"]}
            spec = load_spec_dict(spec)
            pr = run(spec)
            runs[learner][seed] = pr
            stem = f"{key}_{learner}_seed{seed}"
            write_log_csv(pr.log, out / f"{stem}_log.csv")
            write_wanderers_csv(pr.wanderers, out / f"{stem}_wanderers.csv")
            write_sources_csv(pr.sources, out / f"{stem}_sources.csv")
            (out / f"{stem}_scenario.json").write_text(json.dumps(spec, indent=1) + "\n")
            files += [out / f"{stem}_log.csv", out / f"{stem}_wanderers.csv", out / f"{stem}_sources.csv",
                      out / f"{stem}_scenario.json"]
            if learner == "state" and seed == seeds[0]:  # the scenario's own learner, first seed: <key>_log.csv
                write_log_csv(pr.log, out / f"{key}_log.csv")
                (out / f"{key}_scenario.json").write_text(json.dumps(spec, indent=1) + "\n")
                files += [out / f"{key}_log.csv", out / f"{key}_scenario.json"]
            m = measure_log(spec, pr.log, pr.wanderers, pr.sources)
            m["changes_s"] = pr.changes
            per_seed[seed] = m
        summary = summarize(per_seed)
        results["learners"][learner] = {"per_seed": per_seed, "summary": summary, "checks": degenerate_checks(summary)}
    if not plots:
        results["files"] = [str(f) for f in files]
        return results
    files.append(trajectories(runs["state"], out / f"{key}_trajectories.png",
                              f"{builtin}: trajectories per seed (blue avoid, red approach; orange: wanderers, drawn at "
                              "the phase's end)"))
    files.append(agreement_plot(runs, out / f"{key}_agreement.png", f"{builtin}: learning and autonomy, 5 seeds"))
    results["files"] = [str(f) for f in files]
    return results


def load_spec_dict(spec: dict[str, Any]) -> dict[str, Any]:
    """The spec with every field filled in (as the library serialises it)."""
    return json.loads(core.Scenario.from_json(json.dumps(spec)).to_json())


def short_spec(spec: dict[str, Any]) -> dict[str, Any]:
    """Test setting: 15 s per policy and 10 s of autonomy."""
    out = json.loads(json.dumps(spec))
    sched = out["teacher"]["schedule"]
    per = 300
    out["teacher"]["schedule"] = [[per * k, what] for k, (_, what) in enumerate(sched)]
    teach_s = per * len(sched) / float(out["rate_hz"])
    out["teacher"]["duty"] = [teach_s + 10.0, teach_s]
    out["duration_s"] = teach_s + 10.0
    return out


def done_when(results: dict[str, Any], dynamic: bool) -> list[tuple[str, str, bool]]:
    """Issue 12's criteria against the state learner's summary: (criterion, figure, met)."""
    s = results["learners"]["state"]["summary"]
    rows = []
    ps = s["periods"]
    for k, p in enumerate(ps[1:], start=1):
        vals = p["adaptation_s"]["per_seed"]
        adapted = all(math.isfinite(v) for v in vals)
        rows.append((f"switch {k} (to {p['policy']}) adapts on every seed", f"{p['adapted_on']}/{len(vals)}", adapted))
        limit = 20.0 if dynamic and k == len(ps) - 1 else 5.0 if not dynamic else math.inf
        if math.isfinite(limit):
            med = p["adaptation_s"]["median_min_max"][0]
            rows.append((f"switch {k} median adaptation ≤ {limit:.0f} s", fmt_range(vals, " s"), med <= limit))
    worst = [min(p["last_third_agreement"]["per_seed"]) for p in ps]
    rows.append(("last third of every period ≥ 95 %", ", ".join(pct_down(w) for w in worst) + " (worst seed per period)",
                 all(w >= 0.95 for w in worst)))
    if s["autonomy"]:
        a = s["autonomy"]["agreement"]["per_seed"]
        rows.append(("autonomy: own actions agree ≥ 95 % on informative ticks", fmt_range(a, pct=True), min(a) >= 0.95))
    for name, ok in results["learners"]["state"]["checks"].items():
        rows.append((f"non-degenerate: {name}", "every period and seed" if ok else "not on every period and seed", ok))
    return rows


# ---------------------------------------------------------------- README block

README_BEGIN = "<!-- policy-figures: generated by `python -m rapidadapt.experiments.policy readme RESULTS`; do not edit -->"
README_END = "<!-- policy-figures: end -->"


def never_as_inf(times: Sequence[float | None]) -> list[float]:
    """Times read back from figures.json, where strict JSON writes a time that never came as null."""
    return [math.inf if t is None else float(t) for t in times]


def readme_block(results: Path) -> str:
    """The README's policy rows from results/policy-static and results/policy-dynamic figures.json."""
    first = json.loads((results / "policy-static" / "figures.json").read_text())
    n_new, n_old = len(first["levels"]["learners"]["state"]["summary"]["seeds"]), len(first["old_design"]["seeds"])
    lines = [f"| `reproduce` | thesis | what it shows | ours: StateLearner, {n_new} seeds, median [min, max] | "
             f"per-proposition PolicyLearner, same runs | old design (thesis' near/far policies), {n_old} seeds |",
             "|---|---|---|---|---|---|"]
    for target, fig, what in (("policy-static", "Figs. 4.6–4.10", "avoid → approach, 1 m box in 6 × 6 m"),
                              ("policy-dynamic", "Fig. 4.11", "avoid → approach → avoid among 3 wandering robots")):
        figures = json.loads((results / target / "figures.json").read_text())
        lev = figures["levels"]["learners"]
        cells = []
        for learner in ("state", "policy"):
            s = lev[learner]["summary"]
            parts = [f"switch {k}: {fmt_range(never_as_inf(p['adaptation_s']['per_seed']), ' s')} "
                     f"({p['adapted_on']}/{len(p['adaptation_s']['per_seed'])} adapt)"
                     for k, p in enumerate(s["periods"]) if k > 0]
            worst = min(min(p["last_third_agreement"]["per_seed"]) for p in s["periods"])
            parts.append(f"last third ≥ {pct_down(worst)}")
            a = s["autonomy"]
            task = (f"{fmt_range(a['collisions_per_min']['per_seed'], digits=1)} collisions/min" if a["policy"] == "avoid"
                    else f"{fmt_range(a['within_1m']['per_seed'], pct=True)} of the time within 1 m")
            parts.append(f"autonomy {fmt_range(a['agreement']['per_seed'], pct=True)}, {task}")
            cells.append("; ".join(parts))
        old = figures["old_design"]["over_seeds"]
        cells.append("; ".join(f"switch {k + 1}: {fmt_range(never_as_inf(old[key]['adaptation_s']['per_seed']), ' s')}"
                               for k, key in enumerate(sorted(old))))
        lines.append(f"| `{target}` | {fig} | {what} | {cells[0]} | {cells[1]} | {cells[2]} |")
    return "\n".join([README_BEGIN, *lines, README_END])


def update_readme(readme: Path, results: Path) -> None:
    text = readme.read_text()
    a, b = text.index(README_BEGIN), text.index(README_END) + len(README_END)
    readme.write_text(text[:a] + readme_block(results) + text[b:])


if __name__ == "__main__":
    import sys

    if len(sys.argv) == 3 and sys.argv[1] == "readme":
        update_readme(Path(__file__).resolve().parents[3] / "README.md", Path(sys.argv[2]))
    else:
        raise SystemExit("usage: python -m rapidadapt.experiments.policy readme RESULTS_DIR")
