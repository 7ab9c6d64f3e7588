"""The state learner's generalizer options in policy_dynamic: chosen on seeds other than the
reported ones (design.md §4.11, "Choosing the generalizer").

The policy scenarios' generalizer (the classification tree with the left-right mirror, no mapped
expert) was chosen on seeds 6-15 and is reported on seeds 1-5 (`rapidadapt reproduce
policy-dynamic`). This script reruns both: for every variant, the figures of issue 12 over the
seeds, median [min, max]. Every variant keeps the rest of the scenario's learner, its change
detection included (since session 6 that scores old modes by their generalizer at a change,
`recall_by_generalizer`), so the variants differ in the generalizer alone. A run is a few
seconds; both seed sets, eleven variants, about 50 s on an idle two-core machine.

    python docs/generalizer_sweep.py                        # prints both tables
    python docs/generalizer_sweep.py --write docs/generalizer-sweep.md
"""
from __future__ import annotations

import argparse
import math
import statistics
import tempfile
from pathlib import Path
from typing import Any

from rapidadapt.experiments import policy as P

NEAREST = {"generalizer": "nearest", "mapped_expert": True}
TREE = {"generalizer": "tree", "distance": "levels", "temperature": 0.0}
VARIANTS = {
    "levels (round 2)": {**NEAREST, "distance": "levels", "mirror": [], "temperature": 0.0},
    "vdm": {**NEAREST, "distance": "vdm", "mirror": [], "temperature": 0.0},
    "levels + mirror": {**NEAREST, "distance": "levels", "mirror": [0, 2, 1], "temperature": 0.0},
    "vdm + mirror (session 4)": {**NEAREST, "distance": "vdm", "mirror": [0, 2, 1], "temperature": 0.0},
    "vdm + mirror, t = 2": {**NEAREST, "distance": "vdm", "mirror": [0, 2, 1], "temperature": 2.0},
    "vdm + mirror, t = 8": {**NEAREST, "distance": "vdm", "mirror": [0, 2, 1], "temperature": 8.0},
    "vdm + mirror, no mapped expert": {**NEAREST, "distance": "vdm", "mirror": [0, 2, 1], "temperature": 0.0, "mapped_expert": False},
    "tree": {**TREE, "mirror": [], "mapped_expert": True},
    "tree, no mapped expert": {**TREE, "mirror": [], "mapped_expert": False},
    "tree + mirror": {**TREE, "mirror": [0, 2, 1], "mapped_expert": True},
    "tree + mirror, no mapped expert (scenario)": {**TREE, "mirror": [0, 2, 1], "mapped_expert": False},
}
BASE, PREVIOUS, CHOSEN = "levels (round 2)", "vdm + mirror (session 4)", "tree + mirror, no mapped expert (scenario)"
CHOICE_SEEDS, REPORTED_SEEDS = tuple(range(6, 16)), (1, 2, 3, 4, 5)


def measure(seeds: tuple[int, ...]) -> dict[str, dict[str, Any]]:
    """Per variant: per-seed adaptation times of both switches, the worst last third, autonomy."""
    out = {}
    with tempfile.TemporaryDirectory() as tmp:
        for name, options in VARIANTS.items():
            r = P.experiment("policy_dynamic", Path(tmp), seeds=seeds, learners=("state",), plots=False,
                             state_options=options)
            s = r["learners"]["state"]["summary"]
            first, back = (p["adaptation_s"]["per_seed"] for p in s["periods"][1:])
            out[name] = {"first": first, "back": back,
                         "worst": min(min(p["last_third_agreement"]["per_seed"]) for p in s["periods"]),
                         "autonomy": s["autonomy"]["agreement"]["per_seed"]}
    return out


def table(seeds: tuple[int, ...], rows: dict[str, dict[str, Any]]) -> str:
    lines = [f"policy_dynamic, state learner, seeds {seeds[0]}..{seeds[-1]} ({len(seeds)}): median [min, max]", "",
             "| generalizer | switch 1 adapts | switch 2 (back to avoid) | last third, worst seed | autonomy |",
             "|---|---|---|---|---|"]
    for name, f in rows.items():
        adapted = sum(math.isfinite(v) for v in f["first"])
        lines.append(f"| {name} | {adapted}/{len(f['first'])} | {P.fmt_range(f['back'], ' s')} | {P.pct_down(f['worst'])} | "
                     f"{P.fmt_range(f['autonomy'], pct=True)} |")
    return "\n".join(lines)


def summary(choice: dict[str, dict[str, Any]], reported: dict[str, dict[str, Any]]) -> str:
    """The paragraph above the tables, every figure read from them."""
    med = statistics.median
    adapted = {n: sum(math.isfinite(v) for v in f["first"]) for n, f in choice.items()}
    pct = lambda v: f"{100 * med(v):.0f} %"  # noqa: E731
    secs = lambda v: "never" if not math.isfinite(med(v)) else f"{med(v):.0f} s"  # noqa: E731
    best_adapted = max(adapted.values())
    hot = [n for n in VARIANTS if "t = " in n]
    hot_better = [n for n in hot if med(choice[n]["autonomy"]) > med(choice[CHOSEN]["autonomy"])
                  and med(choice[n]["back"]) < med(choice[CHOSEN]["back"])]
    c, b, p = choice[CHOSEN], choice[BASE], choice[PREVIOUS]
    text = (f"On the {len(CHOICE_SEEDS)} seeds it was chosen on, `{CHOSEN}` adapts to switch 1 on {adapted[CHOSEN]} of them "
            f"({'the most of any variant' if adapted[CHOSEN] == best_adapted else f'the best variant: {best_adapted}'}; "
            f"`{BASE}`: {adapted[BASE]}, `{PREVIOUS}`: {adapted[PREVIOUS]}), takes the switch back to avoid to {secs(c['back'])} "
            f"(`{BASE}`: {secs(b['back'])}, `{PREVIOUS}`: {secs(p['back'])}) and the autonomous minute to {pct(c['autonomy'])}, "
            f"worst seed {100 * min(c['autonomy']):.0f} % (`{BASE}`: {pct(b['autonomy'])}, `{PREVIOUS}`: {pct(p['autonomy'])}, "
            f"worst {100 * min(p['autonomy']):.0f} %; medians). ")
    text += ("A temperature does no better on both counts there. " if not hot_better else
             f"{', '.join(hot_better)} did better on both counts there. ")
    rc, rb, rp = reported[CHOSEN], reported[BASE], reported[PREVIOUS]
    text += (f"On the {len(REPORTED_SEEDS)} reported seeds it adapts to switch 1 on "
             f"{sum(math.isfinite(v) for v in rc['first'])} (`{BASE}`: {sum(math.isfinite(v) for v in rb['first'])}), "
             f"the switch back takes {secs(rc['back'])} (`{BASE}`: {secs(rb['back'])}, `{PREVIOUS}`: {secs(rp['back'])}) and the "
             f"autonomous minute agrees {pct(rc['autonomy'])}, from {100 * min(rc['autonomy']):.0f} % to "
             f"{100 * max(rc['autonomy']):.0f} % (`{BASE}`: {pct(rb['autonomy'])}, `{PREVIOUS}`: {pct(rp['autonomy'])}). "
             f"Which seed meets a state it stays in, answering wrong on every tick, changes from variant to variant "
             f"(design.md §10), so five seeds rank the variants poorly; hence the choice on ten others.")
    return text


HEADER = """# The state learner's generalizer: the choice and its check

Written by `python docs/generalizer_sweep.py --write docs/generalizer-sweep.md`; do not edit. Every
row is `policy_dynamic` with the state learner, the thesis' θ = 1e-6 and u = 0.5 and the scenario's
other settings, its change detection included (since session 6 that scores old modes by their
generalizer at a change, `recall_by_generalizer`); only the generalizer's options change
(design.md §4.11). `levels (round 2)` is round 2's generalizer and `vdm + mirror (session 4)` the
one the scenarios used before the tree, each with today's change detection.
"""


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--write", type=Path, help="write the markdown page there instead of printing the tables")
    args = ap.parse_args()
    choice, reported = measure(CHOICE_SEEDS), measure(REPORTED_SEEDS)
    body = f"{table(CHOICE_SEEDS, choice)}\n\n{table(REPORTED_SEEDS, reported)}\n"
    if args.write:
        args.write.write_text(f"{HEADER}\n{summary(choice, reported)}\n\n{body}")
        print(f"wrote {args.write}")
    else:
        print(body)


if __name__ == "__main__":
    main()
