"""`rapidadapt reproduce NAME|all`: the thesis' experiments, each into its own results folder."""
from __future__ import annotations

import argparse
import time

from ..experiments import reproduce
from .common import add_common, output_folder


def _handler(args: argparse.Namespace) -> int:
    names = list(reproduce.TARGETS) if args.name == "all" else [args.name]
    if args.name != "all" and args.name not in reproduce.TARGETS and args.name not in reproduce.EXTRA_TARGETS:
        raise ValueError(f"unknown experiment '{args.name}': allowed are "
                         f"{', '.join([*reproduce.TARGETS, *reproduce.EXTRA_TARGETS])}, all")
    out = output_folder(args.out)
    sections = []
    for name in names:
        started = time.perf_counter()
        section = reproduce.reproduce(name, out, seed=args.seed, short=args.short)
        sections.append(section)
        print(section.headline if args.quiet else f"{section.headline}  [{time.perf_counter() - started:.1f} s]")
    report = reproduce.write_index(sections, out, args.seed, args.short) if len(sections) > 1 else out / names[0] / "report.md"
    if not args.quiet:
        print(f"report: {report} (data, plots and report of each experiment in {out}/<experiment>/)")
    return 0


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("reproduce", help="the thesis' experiments: data, plots and a report beside the thesis' figures",
                       description="Runs one of the thesis' experiments (or all) in the Box2D world and writes, into "
                                   "OUT/NAME/, its data (CSV, JSON), plots (PNG) and report.md. Experiments: " +
                                   ", ".join(reproduce.TARGETS) + "; by name only (not in 'all'): " +
                                   ", ".join(reproduce.EXTRA_TARGETS) + ".")
    p.add_argument("name", metavar="NAME", help="an experiment, or 'all': " + ", ".join(reproduce.TARGETS))
    add_common(p, out="results")
    p.add_argument("--short", action="store_true", help="shrink every run (seconds instead of minutes; for tests)")
    p.add_argument("--quiet", action="store_true", help="print only the results (no timings, no report path)")
    p.set_defaults(handler=_handler)
