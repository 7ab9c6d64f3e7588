"""The protocol every bench module follows (see bench/README.md): run as
``python bench/bench_X.py [--quick] --json OUT.json`` and write a JSON list of rows."""
from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

FIELDS = ("benchmark", "implementation", "unit", "median", "min", "max", "ratio_to_ours", "target",
          "meets_target", "note")


def parse_args(description: str) -> argparse.Namespace:
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument("--quick", action="store_true", help="tiny repetition counts (seconds), for the tests")
    parser.add_argument("--json", required=True, type=Path, help="where to write the rows")
    return parser.parse_args()


def _number(v):
    """JSON has no inf or NaN: 'never' and 'undefined' become null (the note says which)."""
    if v is None:
        return None
    v = float(v)
    return v if math.isfinite(v) else None


def row(benchmark: str, implementation: str, unit: str, samples, ratio_to_ours=None, target=None,
        meets_target=None, note: str = "") -> dict:
    """One row from the samples of one implementation (seconds, ns, counts: whatever `unit` says).
    Infinite samples (e.g. 'never adapted') sort last, so the median may still be finite."""
    values = sorted(float(s) for s in samples)
    if not values:
        raise ValueError(f"{benchmark} / {implementation}: no samples")
    median = values[len(values) // 2] if len(values) % 2 else 0.5 * (values[len(values) // 2 - 1] + values[len(values) // 2])
    return {
        "benchmark": benchmark,
        "implementation": implementation,
        "unit": unit,
        "median": _number(median),
        "min": _number(values[0]),
        "max": _number(values[-1]),
        "ratio_to_ours": _number(ratio_to_ours),
        "target": target,
        "meets_target": None if meets_target is None else bool(meets_target),
        "note": note,
    }


def median(values) -> float:
    values = sorted(float(v) for v in values)
    n = len(values)
    return values[n // 2] if n % 2 else 0.5 * (values[n // 2 - 1] + values[n // 2])


def ratio(theirs: float, ours: float):
    """theirs / ours, or None where either is infinite (never) or ours is 0."""
    if not (math.isfinite(theirs) and math.isfinite(ours)) or ours == 0:
        return None
    return theirs / ours


def fmt(values) -> str:
    """Per-switch values for a note: 'never' for infinite ones."""
    return ", ".join("never" if math.isinf(v) else f"{v:g}" for v in values)


def write_rows(rows: list[dict], path: Path) -> None:
    for r in rows:
        missing = [f for f in FIELDS if f not in r]
        if missing:
            raise ValueError(f"row {r.get('benchmark')!r} lacks {missing}")
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(rows, indent=1, allow_nan=False) + "\n")
