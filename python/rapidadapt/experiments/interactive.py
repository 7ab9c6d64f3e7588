"""The robot that asks (design.md §4.12, thesis 5.3.1; issue 15): the same task and learner with a
user who teaches on every tick (always-teach, today's experiments), and with a user who answers
only when the robot asks, under three ask gates: ours (`thesis`: unfamiliar / ambiguous /
contradicted, budget mode), Chernova & Veloso's Confidence-Based Autonomy (`cba`: confidence
threshold + nearest demonstrated state) and a ThriftyDAgger-style quantile gate (`thrifty`).

Measures per user change (every period after the first), over several seeds, as median [min, max]:
demonstrations given, requests made (ticks on which the robot asked), the ask rate in the last
third of the period, wrong robot choices on informative ticks and the adaptation time (design.md
§9). All come from the run's log."""
from __future__ import annotations

import copy
import dataclasses
import json
import math
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np

from .runs import RunResult, load_spec, periods, run_spec, scaled, with_overrides

# The preference corridor, the two levels scenarios (the state learner) and the thesis' policy
# pair (near/far policies, the per-proposition learner).
SCENARIOS = ("preference_corridor", "policy_static", "policy_dynamic", "policy_static_thesis", "policy_dynamic_thesis")
GATES = ("always", "thesis", "cba", "thrifty")
CBA_GRID = (0.5, 0.6, 0.7, 0.8, 0.85, 0.9, 0.95, 0.99)
LATE_ASK_LIMIT = 0.02  # issue 15: asks in the last third of each period, at most this share of its ticks


def asking_spec(spec: Mapping[str, Any], gate: str, *, response_delay_s: float = 0.0, correction: float = 0.0,
                **ask: Any) -> dict[str, Any]:
    """The scenario with a user who answers only when asked, and the robot asking through `gate`
    ('always': unchanged, the user teaches on every tick). `ask` sets AskConfig fields."""
    out = copy.deepcopy(dict(spec))
    if gate == "always":
        return out
    out["teacher"] = {**out["teacher"], "answers": "asked", "response_delay_s": float(response_delay_s),
                      "correction": float(correction)}
    out["ask"] = {"gate": gate, **ask}
    return out


@dataclasses.dataclass(frozen=True)
class ChangeMeasure:
    """One user change (a period after the first) of one run."""
    switch: int
    to: str
    demonstrations: int   # ticks on which the learner was given a datum
    requests: int         # ticks on which the robot asked
    late_ask_rate: float  # asked ticks / ticks in the period's last third
    wrong: int            # informative ticks where the robot's own choice was not the user's
    informative: int
    adaptation_s: float   # inf: never within the period


def informative_mask(spec: Mapping[str, Any], log: Mapping[str, np.ndarray]) -> np.ndarray:
    """Policies: ticks where the new and the previous policy disagree (design.md §9). Preferences:
    every tick (the user states the preference all along)."""
    n = len(log["time"])
    if spec["teacher"]["kind"] != "policy":
        return np.ones(n, dtype=bool)
    intended, alternative = np.asarray(log["intended"]), np.asarray(log["alternative"])
    return (intended >= 0) & (alternative >= 0) & (intended != alternative)


def change_measures(result: RunResult) -> list[ChangeMeasure]:
    spec, log = result.spec, result.log
    n = len(log["time"])
    policy = spec["teacher"]["kind"] == "policy"
    teaching = np.asarray(log["teaching"], dtype=bool)
    asked = np.asarray(log["asked"], dtype=bool) if "asked" in log else np.zeros(n, dtype=bool)
    predicted = np.asarray(log["predicted"])
    intended = np.asarray(log["intended"])
    informative = informative_mask(spec, log)
    out = []
    for k, (p, s) in enumerate(zip(periods(spec, n)[1:], result.switches)):
        span = slice(p.begin, p.end)
        late = slice(p.end - (p.end - p.begin) // 3, p.end)
        # the robot's own choice (argmax Bel before the tick's datum) against what the user wants
        wanted = intended if policy else np.full(n, int(p.label))
        inf = informative[span]
        wrong = int(np.count_nonzero(predicted[span][inf] != wanted[span][inf]))
        out.append(ChangeMeasure(k + 1, s.to, int(teaching[span].sum()), int(asked[span].sum()),
                                 float(asked[late].mean()) if late.stop > late.start else math.nan,
                                 wrong, int(inf.sum()), s.adaptation_s))
    return out


def new_states_late(result: RunResult) -> list[float]:
    """Per user change: the share of the ticks in the period's last third on which the run meets a
    state for the first time under that policy (not in this period before, nor in an earlier period
    of the same policy). On an always-teach run (the user's own driving) a robot that asked once at
    each state its current policy was not taught would ask this often there, on that trajectory:
    what the 2 % criterion is up against."""
    spec, log = result.spec, result.log
    states = np.asarray(log["states"])
    keys = [s.tobytes() for s in states]
    out, seen = [], {}
    ps = periods(spec, len(keys))
    for k, p in enumerate(ps):
        known = seen.setdefault(p.label, set())
        late = p.end - (p.end - p.begin) // 3
        first = 0
        for t in range(p.begin, p.end):
            if keys[t] not in known:
                known.add(keys[t])
                first += t >= late
        if k > 0:
            out.append(first / max(1, p.end - late))
    return out


def _stat(values: Sequence[float]) -> tuple[float, float, float]:
    v = np.asarray(values, dtype=float)
    return float(np.median(v)), float(v.min()), float(v.max())


def _fmt(stat: tuple[float, float, float], kind: str = "int") -> str:
    def one(x: float) -> str:
        if math.isinf(x):
            return "never"
        if kind == "pct":
            return f"{100 * x:.1f}"
        if kind == "s":
            return f"{x:.2f}"
        return f"{x:.0f}"
    med, lo, hi = stat
    unit = " %" if kind == "pct" else " s" if kind == "s" else ""
    return f"{one(med)} [{one(lo)}, {one(hi)}]{unit}"


def spec_for(name: str, short: bool) -> dict[str, Any]:
    spec = load_spec(name)
    if short:
        spec = scaled(spec, 0.5 if name.startswith("policy") else 0.2)
    return spec


def run_gate(base: Mapping[str, Any], gate: str, seeds: Sequence[int], **options: Any) -> list[RunResult]:
    return [run_spec(asking_spec(with_overrides(base, seed=s), gate, **options)) for s in seeds]


def summarize(results: Sequence[RunResult]) -> list[dict[str, Any]]:
    """Per switch: every measure over the seeds, as lists and as median [min, max]."""
    per_run = [change_measures(r) for r in results]
    out = []
    for k in range(min(len(m) for m in per_run)):
        rows = [m[k] for m in per_run]
        entry: dict[str, Any] = {"switch": k + 1, "to": rows[0].to}
        for field in ("demonstrations", "requests", "late_ask_rate", "wrong", "informative", "adaptation_s"):
            values = [getattr(r, field) for r in rows]
            entry[field] = values
            entry[field + "_stat"] = _stat(values)
        entry["adapted"] = sum(math.isfinite(a) for a in entry["adaptation_s"])
        out.append(entry)
    return out


def matched_cba(base: Mapping[str, Any], seeds: Sequence[int], demonstrations: float,
                grid: Sequence[float] = CBA_GRID) -> tuple[float, list[RunResult]]:
    """The CBA gate with the confidence threshold whose median demonstrations (all switches
    together) come closest to `demonstrations`."""
    best: tuple[float, float, list[RunResult]] | None = None
    for c in grid:
        rs = run_gate(base, "cba", seeds, cba_confidence=c)
        demos = float(np.median([sum(m.demonstrations for m in change_measures(r)) for r in rs]))
        if best is None or abs(demos - demonstrations) < best[0]:
            best = (abs(demos - demonstrations), c, rs)
    assert best is not None
    return best[1], best[2]


def experiment(out: Path, seeds: Sequence[int] = (1, 2, 3, 4, 5), short: bool = False,
               scenarios: Sequence[str] = SCENARIOS) -> dict[str, Any]:
    """Runs every scenario under every gate and seed; returns the figures (also plotted into out)."""
    from . import plots_interactive

    figures: dict[str, Any] = {"seeds": list(seeds), "scenarios": {}}
    files: list[Path] = []
    for name in scenarios:
        base = spec_for(name, short)
        runs = {gate: run_gate(base, gate, seeds) for gate in GATES}
        rows = {gate: summarize(rs) for gate, rs in runs.items()}
        ours_demos = float(np.median([sum(m.demonstrations for m in change_measures(r)) for r in runs["thesis"]]))
        c, matched = matched_cba(base, seeds, ours_demos, CBA_GRID[::3] if short else CBA_GRID)
        rows[f"cba (matched, confidence {c:g})"] = summarize(matched)
        delayed = run_gate(base, "thesis", seeds, response_delay_s=0.5, correction=0.1)
        rows["thesis, delay 0.5 s, correction 0.1"] = summarize(delayed)
        rows["cba, delay 0.5 s, correction 0.1"] = summarize(run_gate(base, "cba", seeds, response_delay_s=0.5, correction=0.1))
        per_run = [new_states_late(r) for r in runs["always"]]
        firsts = [_stat([v[k] for v in per_run]) for k in range(min(len(v) for v in per_run))]
        figures["scenarios"][name] = {"rows": rows, "cba_matched_confidence": c, "first_visits_late": firsts}
        files.append(plots_interactive.asks_beside_belief(
            {g: runs[g][0] for g in ("thesis", "cba", "thrifty")}, out / f"{name}_asks.png",
            f"{name}, seed {seeds[0]}: Bel and the robot's requests"))
    figures["files"] = [str(f.name) for f in files]
    return figures


def done_when(figures: Mapping[str, Any]) -> list[dict[str, Any]]:
    """Issue 15's criteria, per scenario, from the figures (medians over the seeds)."""
    out = []
    for name, data in figures["scenarios"].items():
        rows = data["rows"]
        ours, always = rows["thesis"], rows["always"]
        matched = next(v for k, v in rows.items() if k.startswith("cba (matched"))
        demo_ratio = (sum(r["demonstrations_stat"][0] for r in ours) /
                      max(1.0, sum(r["demonstrations_stat"][0] for r in always)))
        out.append({
            "scenario": name,
            "adapted_all": all(r["adapted"] == len(r["adaptation_s"]) for r in ours),
            "adapted": [f"{r['adapted']}/{len(r['adaptation_s'])}" for r in ours],
            "always_adapted": [f"{r['adapted']}/{len(r['adaptation_s'])}" for r in always],
            "demo_ratio": demo_ratio,
            "late_ask_max_median": max(r["late_ask_rate_stat"][0] for r in ours),
            "wrong_ours": sum(r["wrong_stat"][0] for r in ours),
            "wrong_cba_matched": sum(r["wrong_stat"][0] for r in matched),
            "first_visits_late_max_median": max((f[0] for f in data.get("first_visits_late", [])), default=math.nan),
        })
    return out


def table_markdown(figures: Mapping[str, Any]) -> str:
    lines = ["| scenario | gate | switch | demonstrations | requests | asks in last third | wrong choices (informative ticks) | adaptation | adapted |",
             "|---|---|---|---|---|---|---|---|---|"]
    for name, data in figures["scenarios"].items():
        for gate, rows in data["rows"].items():
            for r in rows:
                lines.append(f"| {name} | {gate} | {r['switch']} → {r['to']} | {_fmt(r['demonstrations_stat'])} | "
                             f"{_fmt(r['requests_stat'])} | {_fmt(r['late_ask_rate_stat'], 'pct')} | "
                             f"{_fmt(r['wrong_stat'])} of {_fmt(r['informative_stat'])} | {_fmt(r['adaptation_s_stat'], 's')} | "
                             f"{r['adapted']}/{len(r['adaptation_s'])} |")
    return "\n".join(lines)


def done_markdown(checks: Sequence[Mapping[str, Any]]) -> str:
    lines = ["| scenario | every change adapted (ours; always-teach) | demonstrations vs always-teach (≤ 25 %) | "
             "asks in last third, worst switch (≤ 2 %) | first visits in last third, always-teach, worst switch | "
             "wrong choices: ours vs CBA at matched demonstrations |",
             "|---|---|---|---|---|---|"]
    for c in checks:
        first = c.get("first_visits_late_max_median", math.nan)
        lines.append(f"| {c['scenario']} | {'yes' if c['adapted_all'] else 'no'}: {', '.join(c['adapted'])} "
                     f"({', '.join(c['always_adapted'])}) | {100 * c['demo_ratio']:.1f} % | "
                     f"{100 * c['late_ask_max_median']:.2f} % | {100 * first:.2f} % | "
                     f"{c['wrong_ours']:.0f} vs {c['wrong_cba_matched']:.0f} |")
    return "\n".join(lines)


def _json_default(value: Any) -> Any:
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, np.floating):
        return float(value)
    raise TypeError(f"not JSON serialisable: {type(value)}")


def write_outputs(figures: dict[str, Any], out: Path) -> list[Path]:
    checks = done_when(figures)
    figures["done_when"] = checks
    path_json = out / "interactive.json"
    path_json.write_text(json.dumps(figures, indent=1, default=_json_default) + "\n")
    path_csv = out / "interactive.csv"
    with open(path_csv, "w") as f:
        f.write("scenario,gate,switch,to,measure,median,min,max\n")
        for name, data in figures["scenarios"].items():
            for gate, rows in data["rows"].items():
                for r in rows:
                    for m in ("demonstrations", "requests", "late_ask_rate", "wrong", "informative", "adaptation_s"):
                        med, lo, hi = r[m + "_stat"]
                        f.write(f"{name},\"{gate}\",{r['switch']},{r['to']},{m},{med},{lo},{hi}\n")
    return [path_json, path_csv]
