"""Issue 7 item 6 (world level): adaptation quality of the significance rule against KeepAll,
Window(n), Forgetting(decay) and an ADWIN-reset naive Bayes in the Box2D world, on the
preference-corridor and policy-static experiments (rapidadapt reproduce).

The scenarios' teachers teach on every tick, so the robot drives the same route whatever the
learner thinks: the ADWIN baseline learns offline from the run's logged demonstrations and is
measured exactly as the others. Window's n is the significance rule's largest store; Forgetting's
decay is searched so that its adaptation time is at most ours on the clean teacher, then held for
the noisy one. Measures (design.md §9, rapidadapt.experiments.runs.measure): adaptation time, time to
P >= 0.95, rapidness, kept data, and wrong choices in the second half of each teaching period.
"""
from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from adwin_baseline import adwin_policy_predictions, adwin_trace  # noqa: E402
from protocol import fmt, median, parse_args, ratio, row, write_rows  # noqa: E402

import rapidadapt as ra  # noqa: E402
from rapidadapt.experiments import runs  # noqa: E402

OURS = "significance"
ADWIN = "ADWIN-reset naive Bayes"
SCENARIOS = {"preference-corridor": "preference_corridor", "policy-static": "policy_static_thesis"}
TEACHERS = {"clean teacher": 0.0, "5 % noisy teacher": 0.05}
TARGET_ADAPTATION_S = 0.6


def tuned_rules(spec: dict) -> dict[str, dict]:
    ours = runs.run_spec(spec)
    ours_adapt = median([s.adaptation_s for s in ours.switches])
    n = runs.largest_store(ours)
    lo, hi = 0.5, 0.9999  # adaptation grows with decay: the largest decay at most as slow as ours
    for _ in range(14):
        mid = 0.5 * (lo + hi)
        r = runs.run_spec(runs.with_overrides(spec, rule={"kind": "forgetting", "decay": mid}))
        if median([s.adaptation_s for s in r.switches]) <= ours_adapt + 1e-9:
            lo = mid
        else:
            hi = mid
    return {OURS: spec["learner"]["rule"], "KeepAll": {"kind": "keep_all"}, f"Window({n})": {"kind": "window", "n": n},
            f"Forgetting({lo:.4f})": {"kind": "forgetting", "decay": round(lo, 6)}}


def adwin_measures(spec: dict, result: runs.RunResult) -> list[runs.SwitchMeasure]:
    """The ADWIN learner's choices put into the run's log in place of the significance learner's,
    then the same measures."""
    log = dict(result.log)
    taught = np.asarray(log["demonstrated"], dtype=np.int32)
    m = int(spec["learner"]["behaviors"])
    if spec["learner"]["kind"] == "policy":
        log["predicted"] = adwin_policy_predictions(np.asarray(log["states"]), taught, m, 2)
        return runs.measure(spec, log)
    trace = adwin_trace(taught[taught >= 0], m)
    index = np.cumsum(taught >= 0) - 1
    log["prior"] = np.where(index[:, None] >= 0, trace["prior"][np.maximum(index, 0)], 1.0 / m)
    return runs.measure(spec, log)


def measure_all(spec: dict, rules: dict[str, dict]) -> dict[str, list[runs.SwitchMeasure]]:
    out = {}
    for name, rule in rules.items():
        r = runs.run_spec(runs.with_overrides(spec, rule=rule))
        kept = float(np.nanmax(r.kept))
        out[name] = [runs.SwitchMeasure(**{**s.__dict__, "kept": kept}) for s in r.switches]
        if name == OURS:
            ours_result = r
    out[ADWIN] = adwin_measures(spec, ours_result)
    return out


def scenario_rows(label: str, teacher: str, by_rule: dict[str, list[runs.SwitchMeasure]]) -> list[dict]:
    rows = []
    ours = by_rule[OURS]
    ours_adapt = median([s.adaptation_s for s in ours])
    ours_wrong = sum(s.wrong_stable for s in ours)
    rivals = {n: sum(s.wrong_stable for s in v) for n, v in by_rule.items()
              if n != OURS and median([s.adaptation_s for s in v]) <= ours_adapt + 1e-9}
    policy = label.startswith("policy")
    for name, switches in by_rule.items():
        is_ours = name == OURS
        a = [s.adaptation_s for s in switches]
        rows.append(row(f"{label}: adaptation time after a switch, {teacher}", name, "s", a,
                        ratio(median(a), ours_adapt),
                        f"<= {TARGET_ADAPTATION_S:g} s after every switch" if is_ours and not policy else None,
                        max(a) <= TARGET_ADAPTATION_S + 1e-9 if is_ours and not policy else None,
                        f"per switch: {fmt(a)}" + ("; policies: >= 95 % agreement on informative ticks" if policy else "")))
        rap = [s.rapidness for s in switches]
        rows.append(row(f"{label}: rapidness, {teacher}", name, "", rap, ratio(median(rap), median([s.rapidness for s in ours])),
                        None, None, "time between changes / adaptation time; 0 = never adapted"))
        reach = [s.reach_95_s for s in switches]
        rows.append(row(f"{label}: time to P(new) >= 0.95, {teacher}", name, "s", reach, ratio(median(reach), median([s.reach_95_s for s in ours])),
                        None, None, f"per switch: {fmt(reach)}" + ("" if policy else "; the mean estimator caps 22 kept data at 0.92")))
        kept = [switches[0].kept] if switches else [math.nan]
        rows.append(row(f"{label}: kept data (largest), {teacher}", name, "data", kept, ratio(kept[0], ours[0].kept), None, None,
                        "ADWIN: not measured (counts since the last reset)" if name == ADWIN else ""))
        wrong = sum(s.wrong_stable for s in switches)
        note = f"second halves of {len(switches)} switched periods"
        if is_ours:
            note += "; baselines as fast or faster: " + (", ".join(f"{n} ({w})" for n, w in rivals.items()) or "none")
        rows.append(row(f"{label}: wrong choices in stable periods, {teacher}", name, "ticks", [wrong],
                        ratio(wrong, ours_wrong), "fewer than every baseline with equal or faster adaptation" if is_ours else None,
                        all(ours_wrong < w for w in rivals.values()) if is_ours else None, note))
    return rows


def main() -> None:
    args = parse_args(__doc__.splitlines()[0])
    rows = []
    for label, builtin in SCENARIOS.items():
        base = runs.load_spec(builtin)
        if args.quick:
            base = runs.scaled(base, 0.2)
        rules = tuned_rules(base)
        for teacher, error in TEACHERS.items():
            spec = dict(base, teacher=dict(base["teacher"], error_rate=error))
            rows += scenario_rows(label, teacher, measure_all(spec, rules))
    write_rows(rows, args.json)


if __name__ == "__main__":
    main()
