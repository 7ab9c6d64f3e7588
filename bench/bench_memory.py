"""Issue 7 item 7 (the learner part): resident memory of a PolicyLearner (3 behaviors, 8 binary
sensors) after 10^4 and after 10^7 observations of a generated avoid policy, fed through
observe_batch in batches of BATCH. Each rule is measured in a fresh subprocess, so one rule's
freed memory cannot hide another's growth. RSS is VmRSS from /proc/self/status."""
from __future__ import annotations

import json
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from protocol import parse_args, row, write_rows  # noqa: E402

BATCH = 10_000
SENSORS = 8
NEAR = 0  # state 0 = near, 1 = far (README: "sensor 5 near: turn left")
GROWTH_TARGET_KIB = 512


def avoid_policy(states: np.ndarray) -> np.ndarray:
    """forward (0) when nothing is near; turn left (1) when only the right half (sensors 4-7)
    sees something near; turn right (2) when the left half (0-3) does."""
    left = (states[:, :4] == NEAR).any(axis=1)
    right = (states[:, 4:] == NEAR).any(axis=1)
    return np.where(left, 2, np.where(right, 1, 0)).astype(np.int32)


def rss_kib() -> int:
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
    raise RuntimeError("no VmRSS in /proc/self/status")


def make_rule(name: str):
    import rapidadapt as ra
    return {"significance": ra.SignificanceConfig(), "KeepAll": ra.KeepAll()}[name]


def measure(rule_name: str, checkpoints: list[int]) -> dict:
    """Runs in the child: feeds the stream and records RSS and kept data at every checkpoint."""
    import rapidadapt as ra
    rng = np.random.default_rng(3)
    learner = ra.PolicyLearner(3, [2] * SENSORS, make_rule(rule_name))
    seen, out, start = 0, [], time.perf_counter()
    for target in checkpoints:
        while seen < target:
            states = (rng.random((BATCH, SENSORS)) >= 0.1).astype(np.int32)  # each sensor near 10 %
            trace = learner.observe_batch(states, avoid_policy(states))
            del trace
            seen += BATCH
        out.append({"observations": seen, "rss_kib": rss_kib(), "stored": learner.stored,
                    "seconds": time.perf_counter() - start})
    return {"rule": rule_name, "checkpoints": out}


def run_child(rule_name: str, checkpoints: list[int]) -> dict:
    cmd = [sys.executable, __file__, "--child", rule_name, ",".join(map(str, checkpoints))]
    done = subprocess.run(cmd, capture_output=True, text=True, check=True)
    return json.loads(done.stdout)


def rows_for(result: dict) -> list[dict]:
    cps = result["checkpoints"]
    first, last = cps[0], cps[-1]
    growth = last["rss_kib"] - first["rss_kib"]
    rate = (last["observations"] - first["observations"]) / max(1e-9, last["seconds"] - first["seconds"])
    ours = result["rule"] == "significance"
    counts_only = "" if ours else "; KeepAll keeps counts only (no data list), so it does not grow in memory either"
    note = (f"RSS {first['rss_kib']} KiB after {first['observations']:.0e} -> {last['rss_kib']} KiB after "
            f"{last['observations']:.0e}; kept data {first['stored']:g} -> {last['stored']:g}; "
            f"{rate:,.0f} observations/s{counts_only}")
    bench = f"resident memory of a PolicyLearner (3 behaviors, 8 binary sensors), {first['observations']:.0e} vs {last['observations']:.0e} observations"
    return [row(bench, f"{result['rule']}: RSS growth", "KiB", [growth], None,
                f"growth <= {GROWTH_TARGET_KIB} KiB" if ours else None, growth <= GROWTH_TARGET_KIB if ours else None, note),
            row(bench, f"{result['rule']}: kept data at the end", "data", [last["stored"]], None, None, None,
                "summed over the prior store and the 16 proposition stores (each observation is offered to 9 of them)"
                + ("" if ours else ": KeepAll counts every offer"))]


def main() -> None:
    if len(sys.argv) == 4 and sys.argv[1] == "--child":
        print(json.dumps(measure(sys.argv[2], [int(c) for c in sys.argv[3].split(",")])))
        return
    args = parse_args(__doc__.splitlines()[0])
    checkpoints = [10**4, 10**5] if args.quick else [10**4, 10**5, 10**6, 10**7]
    rows = []
    for rule_name in ("significance", "KeepAll"):
        rows += rows_for(run_child(rule_name, checkpoints))
    write_rows(rows, args.json)


if __name__ == "__main__":
    main()
