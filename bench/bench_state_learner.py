"""The state learner's cost per tick beside the per-proposition PolicyLearner's (issue 12).

One demonstration stream, recorded from a policy_dynamic run (seed 1: 180 s of teaching, 3600
ticks over the 8 sensors' 3 levels), is given to a fresh learner of each kind. Timed in C++ (one
batch call, no Python per tick): observe + posterior per tick (observe_batch), and posterior
alone (posterior_batch, the robot's own choice), for the state learner as the policy scenarios
configure it (the tree generalizer with the mirror, no mapped expert), as they did before (the vdm
distance, the mirror, the mapped expert) and with the library's defaults (levels distance). The
ratio is StateLearner / PolicyLearner, in the same run, blocks interleaved; plus the full control tick (world + learner + teacher + log, ControlLoop in C++) of
policy_dynamic with either learner."""
from __future__ import annotations

import json
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from protocol import median, parse_args, ratio, row, write_rows  # noqa: E402

import numpy as np  # noqa: E402

import rapidadapt as ra  # noqa: E402
from rapidadapt.experiments.runs import load_spec  # noqa: E402


def stream(seconds: float) -> tuple[np.ndarray, np.ndarray]:
    spec = load_spec("policy_dynamic")
    spec["duration_s"] = seconds
    loop = ra.Scenario.from_json(json.dumps(spec)).loop
    log = loop.run_ticks(int(round(seconds * 20)))
    taught = np.asarray(log["demonstrated"]) >= 0
    return (np.ascontiguousarray(np.asarray(log["states"], dtype=np.int32)[taught]),
            np.ascontiguousarray(np.asarray(log["demonstrated"], dtype=np.int32)[taught]))


SCENARIO = "StateLearner (scenario: tree + mirror)"
VDM = "StateLearner (vdm + mirror, session 4)"
LEVELS = "StateLearner (levels)"
# The learner options of each variant, over the scenario's own learner entry.
VARIANT_OPTIONS = {SCENARIO: {}, VDM: {"generalizer": "nearest", "distance": "vdm", "mapped_expert": True},
                   LEVELS: {"generalizer": "nearest", "distance": "levels", "mirror": [], "mapped_expert": True}}


def state_config(options: dict) -> ra.StateLearnerConfig:
    """The scenario's own state learner config (every option it sets), with `options` over it."""
    spec = load_spec("policy_dynamic")
    spec["learner"].update(options)
    return ra.Scenario.from_json(json.dumps(spec)).learner.config


def learners():
    made = {name: (lambda c=state_config(o): ra.StateLearner(3, [3] * 8, ra.SignificanceConfig(), c))
            for name, o in VARIANT_OPTIONS.items()}
    return {**made, "PolicyLearner": lambda: ra.PolicyLearner(3, [3] * 8)}


def time_learner(make, states, b, what: str) -> float:
    learner = make()
    if what == "posterior":
        learner.observe_batch(states, b)
        start = time.perf_counter()
        learner.posterior_batch(states)
    else:
        start = time.perf_counter()
        learner.observe_batch(states, b)
    return 1e9 * (time.perf_counter() - start) / len(b)


def full_tick_us(kind: str, seconds: float) -> float:
    spec = load_spec("policy_dynamic")
    spec["duration_s"] = seconds
    if kind == "PolicyLearner":
        spec["learner"] = {"kind": "policy", "behaviors": 3, "rule": spec["learner"]["rule"]}
    else:
        spec["learner"].update(VARIANT_OPTIONS[kind])
    loop = ra.Scenario.from_json(json.dumps(spec)).loop
    ticks = int(round(seconds * 20))
    start = time.perf_counter()
    loop.run_ticks(ticks)
    return 1e6 * (time.perf_counter() - start) / ticks


def main() -> None:
    args = parse_args(__doc__.splitlines()[0])
    seconds, blocks = (30.0, 3) if args.quick else (180.0, 7)
    states, b = stream(seconds)
    rows = []
    for what, label in (("observe", "observe + posterior per tick"), ("posterior", "posterior per tick")):
        makers = learners()
        samples: dict[str, list[float]] = {name: [] for name in makers}
        for _ in range(blocks):  # interleaved, so that a slow moment of the machine hits every learner
            for name, make in makers.items():
                samples[name].append(time_learner(make, states, b, what))
        r = ratio(median(samples[SCENARIO]), median(samples["PolicyLearner"]))
        for name, values in samples.items():
            note = ""
            if name != "PolicyLearner":
                note = f"{name.split(' (')[0]} / PolicyLearner = {ratio(median(values), median(samples['PolicyLearner'])):.2f} in this run"
            rows.append(row(f"policy learner cost, {label} (policy_dynamic stream, {len(b)} ticks)", name, "ns", values,
                            ratio_to_ours=r if name == "PolicyLearner" else None, note=note))
    full: dict[str, list[float]] = {kind: [] for kind in (*VARIANT_OPTIONS, "PolicyLearner")}
    for _ in range(blocks):
        for kind in full:
            full[kind].append(full_tick_us(kind, seconds / 3))
    for kind, values in full.items():
        note = "" if kind == "PolicyLearner" else \
            f"StateLearner / PolicyLearner = {ratio(median(values), median(full['PolicyLearner'])):.2f} in this run"
        rows.append(row("full control tick, policy_dynamic (world + learner + teacher + log)", kind, "us", values, note=note))
    write_rows(rows, args.json)


if __name__ == "__main__":
    main()
