"""`rapidadapt sweep SCENARIO|FILE --theta 1e-6,1e-4 --u 0.5,0.3 --rate 20,10 --criterion decision,observed
--seeds 1,2,3`: the Cartesian grid of the values given (parameters not given keep the scenario's
value), every point run for every seed, in parallel on all cores (--backend processes, the
default, or threads), or on a dask.distributed cluster (--backend dask [--scheduler tcp://HOST:PORT];
see sweep_backends).

Writes DIR/sweep.csv (one row per grid point x seed x switch), DIR/sweep_summary.csv (one row per
grid point: median adaptation time over seeds and switches, fraction of switches adapted) and
DIR/sweep.png (median adaptation time against the first swept parameter, one line per combination
of the others). Each run depends only on its scenario and seed, so the tables do not depend on --jobs.
The tables do not depend on --backend either.
A time that never came within its period (or a figure that does not apply) is an empty cell."""
from __future__ import annotations

import argparse
import csv
import itertools
import math
import os
import sys
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from ..experiments import runs
from . import sweep_backends
from .common import add_common, output_folder, positive_float, seed_value
from .run_command import (Progress, add_scenario_argument, check_criterion, check_rate, check_theta, check_u,
                          resolve_spec)

# the sweepable parameters: option -> (column in the tables, parser of one value)
PARAMETERS = ("theta", "u", "rate", "criterion", "rule")
COLUMNS = {"theta": "theta", "u": "u", "rate": "rate_hz", "criterion": "criterion", "rule": "rule"}
MEASURES = ("time_s", "to", "adaptation_s", "teaching_s", "rapidness", "reach_95_s", "settle_s", "wrong_stable",
            "kept")


def _number(option: str, text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise ValueError(f"--{option} '{text}' is not a number") from None
    if not math.isfinite(value):
        raise ValueError(f"--{option} {text} is not allowed: give finite numbers")
    return value


def _rule(text: str) -> str:
    runs.rule_spec(text)  # raises with the allowed forms
    return text


def _seed(text: str) -> int:
    try:
        return seed_value(text)
    except argparse.ArgumentTypeError as e:
        raise ValueError(f"--seeds: {e}") from None


CHECKS = {
    "theta": lambda t: check_theta(_number("theta", t)),
    "u": lambda t: check_u(_number("u", t)),
    "rate": lambda t: check_rate(_number("rate", t)),
    "criterion": lambda t: check_criterion(t),
    "rule": _rule,
    "seeds": _seed,
}


EXAMPLES = {"theta": "1e-6,1e-4", "u": "0.5,0.3", "rate": "20,10", "criterion": "decision,observed",
            "rule": "significance,window:22", "seeds": "1,2,3"}


def parse_list(option: str, text: str) -> list[Any]:
    """'a,b,c' -> checked values; an empty list or item, or a value twice, is an error."""
    items = [t.strip() for t in str(text).split(",")]
    if not text.strip() or any(not t for t in items):
        raise ValueError(f"--{option} '{text}' is empty or has an empty item: give a comma-separated list, "
                         f"e.g. --{option} {EXAMPLES[option]}")
    values = [CHECKS[option](t) for t in items]
    if len(set(values)) != len(values):
        raise ValueError(f"--{option} '{text}' lists a value twice: give each value once")
    return values


class _Ordered(argparse.Action):
    """Stores the raw text and remembers the order the swept options came in (the first is the x axis)."""

    def __call__(self, parser: argparse.ArgumentParser, namespace: argparse.Namespace, values: Any,
                 option_string: str | None = None) -> None:
        setattr(namespace, self.dest, values)
        order = [d for d in (getattr(namespace, "sweep_order", None) or []) if d != self.dest]
        namespace.sweep_order = order + [self.dest]


def grid(args: argparse.Namespace) -> tuple[list[str], list[dict[str, Any]], list[int]]:
    """The swept parameter names (in command-line order), the grid points (dicts of their values)
    and the seeds. Every value checked here, before anything runs."""
    values = {p: parse_list(p, getattr(args, p)) for p in PARAMETERS if getattr(args, p) is not None}
    order = [p for p in (getattr(args, "sweep_order", None) or []) if p in values]
    order += [p for p in PARAMETERS if p in values and p not in order]
    if args.seeds is not None and args.seed is not None:
        raise ValueError("--seed and --seeds both given: use --seeds 1,2,3 for several seeds or --seed N for one")
    seeds = parse_list("seeds", args.seeds) if args.seeds is not None else None
    if seeds is None and args.seed is not None:
        seeds = [args.seed]
    points = [dict(zip(order, combo)) for combo in itertools.product(*(values[p] for p in order))]
    return order, points, seeds or []


def _task(payload: tuple[int, dict[str, Any]]) -> tuple[int, list[dict[str, Any]]]:
    """One run in a worker: the switch measures of the scenario `spec`."""
    index, spec = payload
    return index, [dict(s.__dict__) for s in sweep_backends.run_switches(spec)]


def _cell(value: Any) -> Any:
    if isinstance(value, float):
        return repr(value) if math.isfinite(value) else ""
    return value


def _point_values(spec: dict[str, Any]) -> dict[str, Any]:
    rule = spec["learner"]["rule"]
    significance = rule.get("kind", "significance") == "significance"
    return {"rule": runs.rule_label({"kind": rule.get("kind", "significance"), **(
                {k: rule[k] for k in ("n", "decay") if k in rule})}),
            "theta": rule.get("theta", "") if significance else "",
            "u": rule.get("u", "") if significance else "",
            "rate_hz": float(spec["rate_hz"]),
            "criterion": rule.get("criterion", "") if significance else "",
            "duration_s": float(spec["duration_s"])}


def build_specs(scenario: str, points: list[dict[str, Any]], seeds: list[int],
                duration_s: float | None) -> list[tuple[int, int, dict[str, Any]]]:
    """(grid point index, seed, scenario) of every run, each checked (built once, not run)."""
    out = []
    for i, point in enumerate(points):
        base = resolve_spec(scenario, duration_s=duration_s, theta=point.get("theta"), u=point.get("u"),
                            rate_hz=point.get("rate"), criterion=point.get("criterion"), rule=point.get("rule"))
        for seed in seeds or [int(base["seed"])]:
            out.append((i, int(seed), runs.with_overrides(base, seed=seed)))
    return out


def run_all(specs: list[dict[str, Any]], jobs: int, backend: str = "processes",
            scheduler: str | None = None, progress_bar: bool | None = None) -> list[list[dict[str, Any]]]:
    """The switch measures of every run, in the order of `specs` whatever the backend and number of jobs.
    progress_bar: None draws the bar on a terminal only, True always, False never."""
    results: list[list[dict[str, Any]]] = [[] for _ in specs]
    progress = Progress(len(specs), label="sweep", enabled=progress_bar)
    progress.update(0)
    finished = 0

    def done(index: int, switches: list[dict[str, Any]]) -> None:
        nonlocal finished
        results[index] = switches
        finished += 1
        progress.update(finished)

    try:
        sweep_backends.run_tasks(_task, list(enumerate(specs)), backend, jobs, scheduler, done)
    finally:
        progress.close()
    return results


def tables(scenario: str, points: list[dict[str, Any]], runs_: list[tuple[int, int, dict[str, Any]]],
           results: list[list[dict[str, Any]]]) -> tuple[list[dict[str, Any]], list[dict[str, Any]]]:
    """The rows of sweep.csv and of sweep_summary.csv (in grid order)."""
    rows: list[dict[str, Any]] = []
    by_point: list[list[dict[str, Any]]] = [[] for _ in points]
    seeds_of: list[int] = [0 for _ in points]
    spec_of: list[dict[str, Any]] = [{} for _ in points]
    for (i, seed, spec), switches in zip(runs_, results):
        fixed = _point_values(spec)
        seeds_of[i] += 1
        spec_of[i] = spec
        for k, s in enumerate(switches):
            row = {"scenario": spec.get("name", scenario), **fixed, "seed": seed, "switch": k + 1,
                   **{m: s[m] for m in MEASURES}}
            rows.append(row)
            by_point[i].append(row)
    summary = []
    for i in range(len(points)):
        point_rows = by_point[i]
        adaptation = np.array([r["adaptation_s"] for r in point_rows], dtype=float)
        adapted = adaptation[np.isfinite(adaptation)]
        summary.append({
            "scenario": spec_of[i].get("name", scenario), **_point_values(spec_of[i]),
            "seeds": seeds_of[i], "switches": len(point_rows),
            # a switch never adapted counts as an infinite time: the median is inf when most never did
            "median_adaptation_s": float(np.median(adaptation)) if len(adaptation) else math.nan,
            "median_adapted_s": float(np.median(adapted)) if len(adapted) else math.nan,
            "fraction_adapted": len(adapted) / len(adaptation) if len(adaptation) else math.nan,
            "median_rapidness": float(np.median([r["rapidness"] for r in point_rows])) if point_rows else math.nan,
        })
    return rows, summary


def write_csv(rows: Sequence[dict[str, Any]], columns: Sequence[str], path: Path) -> Path:
    with open(path, "w", newline="") as f:
        writer = csv.writer(f, lineterminator="\n")
        writer.writerow(columns)
        for r in rows:
            writer.writerow([_cell(r.get(c, "")) for c in columns])
    return path


ROW_COLUMNS = ("scenario", "rule", "theta", "u", "rate_hz", "criterion", "duration_s", "seed", "switch", *MEASURES)
SUMMARY_COLUMNS = ("scenario", "rule", "theta", "u", "rate_hz", "criterion", "duration_s", "seeds", "switches",
                   "median_adaptation_s", "median_adapted_s", "fraction_adapted", "median_rapidness")


def plot_sweep(order: list[str], points: list[dict[str, Any]], summary: list[dict[str, Any]], title: str,
               path: Path) -> Path:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7.5, 4.5))
    y = np.array([s["median_adaptation_s"] for s in summary], dtype=float)
    y_adapted = np.array([s["median_adapted_s"] for s in summary], dtype=float)
    if order:
        first, others = order[0], order[1:]
        categorical = first in ("criterion", "rule")
        xs_all = list(dict.fromkeys(p[first] for p in points))
        groups: dict[tuple, list[int]] = {}
        for i, p in enumerate(points):
            groups.setdefault(tuple(p[o] for o in others), []).append(i)
        for combo, idx in groups.items():
            xs = [xs_all.index(points[i][first]) if categorical else points[i][first] for i in idx]
            label = ", ".join(f"{o}={v}" for o, v in zip(others, combo)) or "median"
            ys = y[idx]
            (line,) = ax.plot(xs, np.where(np.isfinite(ys), ys, np.nan), "o-", label=label)
            ya = y_adapted[idx]
            if np.any(ya != ys):  # some switches never adapted: the median of those that did, dashed
                ax.plot(xs, np.where(np.isfinite(ya), ya, np.nan), "o--", mfc="none", color=line.get_color(),
                        label=f"{label} (adapted only)")
            for x, v, i in zip(xs, ys, idx):
                if not np.isfinite(v):  # half the switches or more never adapted
                    ax.annotate(f"never ({1 - summary[i]['fraction_adapted']:.0%} not adapted)", (x, 0),
                                textcoords="offset points", xytext=(0, 4), ha="center", fontsize=7, color="tab:red")
        if categorical:
            ax.set_xticks(range(len(xs_all)))
            ax.set_xticklabels([str(v) for v in xs_all])
            ax.set_xlim(-0.5, len(xs_all) - 0.5)
        elif first == "theta":
            ax.set_xscale("log")
        ax.set_xlabel({"rate": "rate (Hz)"}.get(first, first))
        if len(groups) > 1 or others or np.any(y_adapted != y):
            ax.legend(fontsize=8)
    else:
        ax.plot([0], y[:1], "o")
        ax.set_xticks([0])
        ax.set_xticklabels(["scenario's parameters"])
    ax.set_ylabel("median adaptation time (s)")
    ax.margins(y=0.08)
    ax.set_ylim(bottom=0)
    ax.set_title(title, fontsize=10)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def _sweep(args: argparse.Namespace) -> int:
    if args.jobs is not None and args.jobs < 1:
        raise ValueError(f"--jobs {args.jobs} is not allowed: give 1 or more worker processes")
    if args.scheduler is not None and args.backend != "dask":
        raise ValueError(f"--scheduler is for --backend dask (the backend is {args.backend}): add --backend dask")
    jobs = args.jobs or os.cpu_count() or 1
    order, points, seeds = grid(args)
    planned = build_specs(args.scenario, points, seeds, args.duration)  # every value checked: nothing run yet
    out = output_folder(args.out)
    results = run_all([spec for _, _, spec in planned], jobs, args.backend, args.scheduler,
                      progress_bar=True if args.progress else None)
    rows, summary = tables(args.scenario, points, planned, results)
    written = [write_csv(rows, ROW_COLUMNS, out / "sweep.csv"),
               write_csv(summary, SUMMARY_COLUMNS, out / "sweep_summary.csv")]
    n_seeds = len(seeds) or 1
    title = f"{summary[0]['scenario']}: median over {n_seeds} seed(s) and their switches"
    if not args.no_plots:
        written.append(plot_sweep(order, points, summary, title, out / "sweep.png"))
    # the summary table on stdout
    shown = [COLUMNS[p] for p in order] or ["rule"]
    header = [*shown, "switches", "median_adaptation_s", "fraction_adapted"]
    table = [[str(_cell(s[c])) for c in header] for s in summary]
    widths = [max(len(h), *(len(r[i]) for r in table)) for i, h in enumerate(header)]
    print(f"{len(points)} grid point(s) x {n_seeds} seed(s) = {len(planned)} runs on "
          f"{sweep_backends.worker_count(args.backend, jobs, len(planned), args.scheduler)}")
    print("  ".join(h.rjust(w) for h, w in zip(header, widths)))
    for r in table:
        print("  ".join(v.rjust(w) for v, w in zip(r, widths)))
    if not rows:
        print("no switch within the duration: give a longer --duration", file=sys.stderr)
    for path in written:
        print(f"wrote {path}")
    return 0


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("sweep", help="a grid of parameters x seeds, in parallel: sweep.csv, sweep_summary.csv, sweep.png",
                       description="Runs the Cartesian grid of the values given (comma-separated lists; parameters "
                                   "not given keep the scenario's value) for every seed, in parallel. The first "
                                   "swept option on the command line is the plot's x axis.")
    add_scenario_argument(p)
    add_common(p, out="results/sweep", seed=None)
    for action in p._actions:
        if action.dest == "seed":
            action.help = "one seed (same as --seeds N; default: the scenario's)"
    p.add_argument("--seeds", default=None, metavar="N,N,...", help="seeds to run each grid point with, e.g. 1,2,3")
    p.add_argument("--theta", action=_Ordered, default=None, metavar="T,T,...",
                   help="significance thresholds, each 0 < T < 1, e.g. 1e-6,1e-4")
    p.add_argument("--u", action=_Ordered, default=None, metavar="U,U,...",
                   help="integration limits, each 0 < U <= 0.5, e.g. 0.5,0.3")
    p.add_argument("--rate", action=_Ordered, default=None, metavar="HZ,HZ,...",
                   help="control rates, each 1..1000 Hz, e.g. 20,10 (policy schedules count ticks, so their "
                        "switches move in time with the rate)")
    p.add_argument("--criterion", action=_Ordered, default=None, metavar="C,C,...",
                   help="significance criteria: decision, observed")
    p.add_argument("--rule", action=_Ordered, default=None, metavar="RULE,RULE,...",
                   help="keeping rules: significance, keep_all, window:N, forgetting:DECAY "
                        "(--theta/--u/--criterion apply to significance only)")
    p.add_argument("--duration", type=positive_float, default=None, metavar="S",
                   help="simulated seconds per run (default: the scenario's)")
    p.add_argument("--jobs", type=int, default=None, metavar="N",
                   help=f"worker processes, threads or local dask workers (default: all cores, here {os.cpu_count()})")
    p.add_argument("--backend", choices=sweep_backends.BACKENDS, default="processes",
                   help="where the runs run: processes (default), threads (the C++ run releases the GIL), or "
                        "dask (a dask.distributed cluster; see --scheduler). The tables do not depend on it")
    p.add_argument("--scheduler", default=None, metavar="tcp://HOST:PORT",
                   help="--backend dask: the address of a running dask scheduler (default: a LocalCluster of "
                        "--jobs workers on this machine)")
    p.add_argument("--no-plots", action="store_true", help="skip sweep.png")
    p.add_argument("--progress", action="store_true",
                   help="draw the progress bar on stderr even when it is not a terminal (default: on a terminal only)")
    p.set_defaults(handler=_sweep, sweep_order=None)
