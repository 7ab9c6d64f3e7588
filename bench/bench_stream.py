"""Issue 20: the significance learner as a streaming classifier on the standard drift benchmarks,
against river's naive Bayes with drift detectors, river's DriftRetrainingClassifier and the
Hoeffding adaptive tree, all in the same run.

    python bench/bench_stream.py                 # 10 seeds, full sizes; writes bench/stream_results.md
    python bench/bench_stream.py --quick --out DIR   # tiny sizes, 2 seeds; writes DIR/stream_results.md

Protocol (design.md §4.13): prequential (each instance is first predicted, then learned).

- STAGGER: river.datasets.synth.STAGGER, classification functions 0, 1, 2 in turn, 1000 instances
  each (abrupt changes at 1000 and 2000), the generator of concept k seeded 3·seed + k.
- SEA: river.datasets.synth.SEA, variants 0, 1, 2, 3 in turn, 12,500 instances each, noise 0.1,
  seeded 4·seed + k. The three features (uniform on [0, 10]) are binned into 10 equal-width bins,
  bin = min(floor(x), 9), for every discrete learner; the Hoeffding tree gets the raw values.
- The Hoeffding adaptive tree gets the raw features with its default parameters.
- Naive Bayes baselines: river's MultinomialNB (alpha = 1) on the one-hot encoding {"f=v": 1} of
  the same discrete features (a categorical naive Bayes), encoded before the timed loop. "reset by
  D": D (a river detector) is fed the prequential error (1 when the prediction was wrong) and the
  naive Bayes is replaced by a fresh one when D.drift_detected, before the datum is learned.
  PageHinkley runs with mode="up" (an error rate is watched for increases only).
- river's DriftRetrainingClassifier around the same naive Bayes: with ADWIN,
  train_in_background=False (ADWIN has no warning zone, so it is the ADWIN reset again, through
  river's wrapper); with DDM, the default background model trained from DDM's warning.
- Measures per run: prequential accuracy; errors in the first 100 instances after each change;
  recovery after each change: the first s ≥ 0 such that the accuracy over the w instances
  [change + s, change + s + w) is at least the new concept's level minus tol (STAGGER w = 50,
  tol = 0.02; SEA w = 500, tol = 0.01), the concept's length when never. The level is the same for
  every method: the accuracy, over the last quarter of that concept, of the naive Bayes reset
  exactly at the true changes (the oracle row). (A method's own final accuracy as the level
  would reward a method that never gets good.) For the change events:
  delay = first event in [change, change + horizon) minus change (horizon 250 for STAGGER, 2500
  for SEA), a miss when there is none, and a false alarm for every other event.
- Data held at the end (our rows): the data the learner's prior store holds after the last
  instance (every datum learned since the last restart, unless a rule or keep_confidence drops some).
- Cost: µs per instance of the prequential loop (predict_one + learn_one), on this machine, shared.

Figures: median [min, max] over the seeds; recovery, delay and errors after a change are pooled
over every change of every seed, accuracy, false alarms, misses and cost are per seed.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import statistics
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
if str(HERE.parent / "python") not in sys.path and os.environ.get("RAPIDADAPT_BENCH_SOURCE_TREE"):
    sys.path.insert(0, str(HERE.parent / "python"))

from rapidadapt.stream import SignificanceNB  # noqa: E402

try:
    from river import drift as _drift, naive_bayes as _nb, tree as _tree
    from river.datasets import synth as _synth
except ImportError as e:  # pragma: no cover
    raise SystemExit("river is required for this benchmark: pip install .[bench]") from e


# ----------------------------------------------------------------------------- streams
STREAMS = {
    "STAGGER": dict(concepts=3, size=1000, window=50, tol=0.02, horizon=250),
    "SEA": dict(concepts=4, size=12_500, window=500, tol=0.01, horizon=2500),
}


def make_stream(name: str, seed: int, size: int) -> dict:
    """raw: [(x, y)] for the tree; disc: [(x, y)] discrete; onehot: [x] for the naive Bayes."""
    raw, disc = [], []
    if name == "STAGGER":
        for k in range(3):
            for x, y in _synth.STAGGER(classification_function=k, seed=3 * seed + k).take(size):
                raw.append((x, y))
                disc.append((x, y))
        nominal = ["size", "color", "shape"]
    else:
        for k in range(4):
            for x, y in _synth.SEA(variant=k, noise=0.1, seed=4 * seed + k).take(size):
                raw.append((x, y))
                disc.append(({f: min(int(math.floor(v)), 9) for f, v in x.items()}, y))
        nominal = None
    concepts = STREAMS[name]["concepts"]
    return {"raw": raw, "disc": disc, "onehot": [{f"{f}={v}": 1 for f, v in x.items()} for x, _ in disc],
            "changes": [size * k for k in range(1, concepts)], "size": size, "nominal": nominal}


# ----------------------------------------------------------------------------- methods
class Ours:
    """SignificanceNB on the discrete features; the change event is drift_detected."""
    input = "disc"

    def __init__(self, **params):
        self.model = SignificanceNB(**params)

    def step(self, x, y):
        p = self.model.predict_one(x)
        self.model.learn_one(x, y)
        return p, self.model.drift_detected


class ResetNB:
    """river's MultinomialNB on one-hot features, replaced by a fresh one on each alarm of the
    detector (None: never; blind: every `blind` instances, not an event)."""
    input = "onehot"

    def __init__(self, detector=None, blind: int | None = None):
        self.factory = detector
        self.detector = detector() if detector else None
        self.blind = blind
        self.model = _nb.MultinomialNB()
        self.t = 0

    def step(self, x, y):
        p = self.model.predict_one(x)
        event = False
        if self.detector is not None and p is not None:
            self.detector.update(float(p != y))
            if self.detector.drift_detected:
                self.model = _nb.MultinomialNB()
                event = True
        self.t += 1
        if self.blind and self.t % self.blind == 0:
            self.model = _nb.MultinomialNB()
        self.model.learn_one(x, y)
        return p, event


class OracleNB(ResetNB):
    """The same naive Bayes, replaced by a fresh one exactly at the true changes: what a perfect
    detector with no delay would give; it sets every concept's level for the recovery."""

    def __init__(self, changes):
        super().__init__()
        self.changes = set(changes)

    def step(self, x, y):
        if self.t in self.changes:
            self.model = _nb.MultinomialNB()
        self.t += 1
        p = self.model.predict_one(x)
        self.model.learn_one(x, y)
        return p, False


class Retraining:
    """river.drift.DriftRetrainingClassifier around the same naive Bayes."""
    input = "onehot"

    def __init__(self, detector, background: bool):
        self.model = _drift.DriftRetrainingClassifier(model=_nb.MultinomialNB(), drift_detector=detector(),
                                                      train_in_background=background)

    def step(self, x, y):
        p = self.model.predict_one(x)
        self.model.learn_one(x, y)
        return p, self.model.drift_detector.drift_detected


class HAT:
    """river.tree.HoeffdingAdaptiveTreeClassifier, default parameters, on the raw features
    (STAGGER's integer codes as numbers: declaring them nominal made it worse on concept 1 in a
    trial); it has no change event."""
    input = "raw"

    def __init__(self, seed: int, nominal):
        self.model = _tree.HoeffdingAdaptiveTreeClassifier(seed=seed)

    def step(self, x, y):
        p = self.model.predict_one(x)
        self.model.learn_one(x, y)
        return p, False


def methods(seed: int, nominal) -> list[tuple[str, object, bool]]:
    """(name, factory, has change events), in table order."""
    ph = lambda: _drift.PageHinkley(mode="up")  # noqa: E731
    return [
        ("SignificanceNB (ours)", lambda: Ours(), True),
        ("SignificanceNB, keep_confidence=0.99", lambda: Ours(keep_confidence=0.99), True),
        ("SignificanceNB, rule=\"significance\"", lambda: Ours(rule="significance"), True),
        ("SignificanceNB, contradiction_confidence=0.95", lambda: Ours(contradiction_confidence=0.95), True),
        ("SignificanceNB, no change events", lambda: Ours(detect_changes=False), False),
        ("naive Bayes reset by DDM", lambda: ResetNB(_drift.binary.DDM), True),
        ("naive Bayes reset by ADWIN (clock 1)", lambda: ResetNB(lambda: _drift.ADWIN(clock=1)), True),
        ("naive Bayes reset by ADWIN (default)", lambda: ResetNB(_drift.ADWIN), True),
        ("naive Bayes reset by PageHinkley", lambda: ResetNB(ph), True),
        ("naive Bayes, no reset", lambda: ResetNB(), False),
        ("naive Bayes, blind reset every 200", lambda: ResetNB(blind=200), False),
        ("DriftRetrainingClassifier(NB, ADWIN)", lambda: Retraining(_drift.ADWIN, background=False), True),
        ("DriftRetrainingClassifier(NB, DDM)", lambda: Retraining(_drift.binary.DDM, background=True), True),
        ("HoeffdingAdaptiveTreeClassifier", lambda: HAT(seed, nominal), False),
    ]


# ----------------------------------------------------------------------------- measures
def run_one(method, data) -> dict:
    xs = data[method.input] if method.input == "onehot" else [x for x, _ in data[method.input]]
    ys = [y for _, y in data["disc"]]
    n = len(ys)
    correct = np.zeros(n, dtype=bool)
    events = []
    step = method.step
    t0 = time.perf_counter()
    for t in range(n):
        p, event = step(xs[t], ys[t])
        correct[t] = p == ys[t]
        if event:
            events.append(t)
    seconds = time.perf_counter() - t0
    learner = getattr(getattr(method, "model", None), "learner", None)
    held = learner.prior_store.total if learner is not None else None  # data held by the prior store
    return {"correct": correct, "events": events, "us": seconds / n * 1e6, "held": held}


def concept_levels(oracle: dict, data: dict) -> list[float]:
    """Each new concept's level: the oracle's accuracy over the last quarter of that concept."""
    size = data["size"]
    return [float(oracle["correct"][c + size - size // 4:c + size].mean()) for c in data["changes"]]


def measures(run: dict, data: dict, spec: dict, has_events: bool, levels: list[float]) -> dict:
    correct, size = run["correct"], data["size"]
    w, tol, horizon = spec["window"], spec["tol"], min(spec["horizon"], size)
    out = {"accuracy": float(correct.mean()), "us": run["us"], "errors_100": [], "recovery": [],
           "delay": [], "misses": 0, "false_alarms": 0, "held": run["held"]}
    for c, level in zip(data["changes"], levels):
        seg = correct[c:c + size]
        out["errors_100"].append(int((~seg[:100]).sum()))
        level -= tol
        acc = np.convolve(seg.astype(float), np.ones(w) / w, mode="valid")  # acc[s] over [s, s + w)
        hit = np.flatnonzero(acc >= level - 1e-12)
        out["recovery"].append(int(hit[0]) if hit.size else len(seg))  # never: the concept's length
    if has_events:
        used = set()
        for c in data["changes"]:
            inside = [e for e in run["events"] if c <= e < c + horizon]
            if inside:
                out["delay"].append(inside[0] - c)
                used.add(inside[0])
            else:
                out["misses"] += 1
        out["false_alarms"] = len([e for e in run["events"] if e not in used])
    return out


def summary(values: list[float]) -> dict | None:
    if not values:
        return None
    return {"median": float(statistics.median(values)), "min": float(min(values)), "max": float(max(values))}


def bench(stream: str, seeds: list[int], size: int) -> dict:
    spec = STREAMS[stream]
    per: dict[str, list[dict]] = {}
    flags: dict[str, bool] = {}
    oracle_name = "naive Bayes reset at the true changes (oracle)"
    for seed in seeds:
        data = make_stream(stream, seed, size)
        oracle = run_one(OracleNB(data["changes"]), data)
        levels = concept_levels(oracle, data)
        for name, factory, has_events in methods(seed, data["nominal"]):
            per.setdefault(name, []).append(measures(run_one(factory(), data), data, spec, has_events, levels))
            flags[name] = has_events
        per.setdefault(oracle_name, []).append(measures(oracle, data, spec, False, levels))
        flags[oracle_name] = False
    table = {}
    for name, rows in per.items():
        pooled = lambda key: [v for r in rows for v in r[key]]  # noqa: E731
        table[name] = {
            "accuracy": summary([r["accuracy"] for r in rows]),
            "errors_100": summary(pooled("errors_100")),
            "recovery": summary(pooled("recovery")),
            "delay": summary(pooled("delay")) if flags[name] else None,
            "misses": summary([r["misses"] for r in rows]) if flags[name] else None,
            "false_alarms": summary([r["false_alarms"] for r in rows]) if flags[name] else None,
            "us": summary([r["us"] for r in rows]),
            "held": summary([r["held"] for r in rows]) if rows[0]["held"] is not None else None,
            "changes": len(pooled("recovery")),
        }
    return {"stream": stream, "seeds": len(seeds), "size": size, "table": table}


# ----------------------------------------------------------------------------- report
def fmt(s: dict | None, digits: int = 0, scale: float = 1.0) -> str:
    if s is None:
        return "—"
    f = lambda v: f"{v * scale:.{digits}f}"  # noqa: E731
    if s["min"] == s["max"]:
        return f(s["median"])
    return f"{f(s['median'])} [{f(s['min'])}, {f(s['max'])}]"


def markdown_table(result: dict) -> str:
    lines = ["| method | accuracy | errors in first 100 after a change | recovery | detection delay | "
             "false alarms | misses | data held at the end | µs / instance |",
             "|---|---|---|---|---|---|---|---|---|"]
    for name, r in result["table"].items():
        lines.append(f"| {name} | {fmt(r['accuracy'], 4)} | {fmt(r['errors_100'])} | {fmt(r['recovery'])} | "
                     f"{fmt(r['delay'])} | {fmt(r['false_alarms'])} | {fmt(r['misses'])} | {fmt(r['held'])} | "
                     f"{fmt(r['us'], 1)} |")
    return "\n".join(lines)


def speed_line(result: dict) -> str:
    t = result["table"]
    ours = t["SignificanceNB (ours)"]["us"]["median"]
    nb = t["naive Bayes, no reset"]["us"]["median"]
    return (f"Cost per instance (predict_one + learn_one, median over seeds): ours {ours:.1f} µs, river's "
            f"MultinomialNB {nb:.1f} µs on pre-encoded one-hot input ({nb / ours:.1f}x).")


def render(results: list[dict], command: str) -> str:
    out = ["# Streaming classifier benchmarks (issue 20)", "",
           f"Generated by `{command}` (bench/bench_stream.py; protocol in its docstring and in "
           "docs/design.md §4.13). Median [min, max] over the seeds; recovery, detection delay and "
           "errors after a change pooled over every change of every seed; false alarms and misses are "
           "per seed (per stream of all concepts).", ""]
    for r in results:
        spec = STREAMS[r["stream"]]
        out += [f"## {r['stream']}", "",
                f"{r['seeds']} seeds, {spec['concepts']} concepts × {r['size']} instances, changes every "
                f"{r['size']}; recovery window {spec['window']}, tolerance {spec['tol']}, detection horizon "
                f"{min(spec['horizon'], r['size'])}.", "", markdown_table(r), "", speed_line(r), ""]
    return "\n".join(out)


OURS = "SignificanceNB (ours)"


def protocol_rows(results: list[dict]) -> list[dict]:
    """The rows of bench/README.md's protocol (for bench/run and results.md), with the issue's
    targets on our rows."""
    if str(HERE) not in sys.path:
        sys.path.insert(0, str(HERE))
    from protocol import row  # bench/protocol.py

    rows = []
    measures_ = [("accuracy", "", "prequential accuracy, per seed"),
                 ("errors_100", "errors", "errors in the first 100 instances after a change, pooled over changes and seeds"),
                 ("recovery", "instances", "recovery after a change (see bench_stream.py), pooled"),
                 ("delay", "instances", "detection delay, pooled over detected changes"),
                 ("false_alarms", "events", "false change events per seed"),
                 ("us", "us", "predict_one + learn_one per instance, per seed")]
    for r in results:
        t = r["table"]
        ddm, adwin, nb = (t["naive Bayes reset by DDM"], t["naive Bayes reset by ADWIN (default)"],
                          t["naive Bayes, no reset"])
        for key, unit, what in measures_:
            for name, m in t.items():
                s = m[key]
                if s is None:
                    continue
                target = meets = None
                if name == OURS and r["stream"] == "STAGGER" and key == "accuracy":
                    target, meets = "≥ DDM-reset naive Bayes", s["median"] >= ddm["accuracy"]["median"]
                elif name == OURS and r["stream"] == "STAGGER" and key == "errors_100":
                    target, meets = "≤ DDM-reset naive Bayes", s["median"] <= ddm["errors_100"]["median"]
                elif name == OURS and r["stream"] == "STAGGER" and key == "false_alarms":
                    target, meets = "0", s["max"] == 0
                elif name == OURS and r["stream"] == "SEA" and key == "recovery":
                    target, meets = "≤ ADWIN-reset naive Bayes", s["median"] <= adwin["recovery"]["median"]
                elif name == OURS and key == "us":
                    target, meets = "≥ 10x faster than river's naive Bayes", nb["us"]["median"] >= 10 * s["median"]
                ours = t[OURS][key]
                ratio = (s["median"] / ours["median"]) if ours and ours["median"] else None
                rows.append(row(f"stream {r['stream']}: {what}", name, unit, [s["min"], s["median"], s["max"]],
                                ratio_to_ours=ratio, target=target, meets_target=meets,
                                note=f"{r['seeds']} seeds, {r['size']} instances per concept"))
    return rows


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="2 seeds, small sizes (STAGGER 300, SEA 1500)")
    ap.add_argument("--out", default=None, help="directory of the results (default: bench/, or bench/out/ with --quick)")
    ap.add_argument("--seeds", type=int, default=None, help="number of seeds (default 10; 2 with --quick)")
    ap.add_argument("--only", choices=sorted(STREAMS), nargs="*", default=None)
    ap.add_argument("--json", default=None, help="write bench/README.md's protocol rows here (bench/run); the "
                    "markdown then goes next to it unless --out is given")
    args = ap.parse_args(argv)
    n_seeds = args.seeds or (2 if args.quick else 10)
    sizes = {"STAGGER": 300 if args.quick else 1000, "SEA": 1500 if args.quick else 12_500}
    if args.out:
        out_dir = Path(args.out)
    elif args.json:
        out_dir = Path(args.json).resolve().parent
    else:
        out_dir = HERE / "out" if args.quick else HERE
    out_dir.mkdir(parents=True, exist_ok=True)
    results = [bench(s, list(range(1, n_seeds + 1)), sizes[s]) for s in (args.only or ["STAGGER", "SEA"])]
    command = "python bench/bench_stream.py" + (" --quick" if args.quick else "") + \
        (f" --seeds {args.seeds}" if args.seeds else "") + (f" --only {' '.join(args.only)}" if args.only else "")
    (out_dir / "stream_results.md").write_text(render(results, command))
    (out_dir / "stream_results.json").write_text(json.dumps(results, indent=1, allow_nan=False))
    if args.json:
        Path(args.json).write_text(json.dumps(protocol_rows(results), indent=1, allow_nan=False))
    print(render(results, command))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
