"""`rapidadapt reproduce NAME|all`: the thesis' experiments, each into its own results folder."""
from __future__ import annotations

import argparse
import os
import time

from ..experiments import reproduce
from .. import vocabulary
from .common import add_common, output_folder


def _seed_count(text: str) -> int:
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"--seeds '{text}' is not an integer") from None
    if not 1 <= n <= 100:
        raise argparse.ArgumentTypeError(f"--seeds {n} is out of range: allowed are 1 to 100")
    return n


def _one(item: tuple) -> tuple:
    """One target (in a worker process when --jobs > 1): its section and how long it took."""
    name, out, seed, short, seeds = item
    started = time.perf_counter()
    section = reproduce.reproduce(name, out, seed=seed, short=short, seeds=seeds)
    return section, time.perf_counter() - started


def _job_count(text: str) -> int:
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"--jobs '{text}' is not an integer") from None
    if n < 1:
        raise argparse.ArgumentTypeError(f"--jobs {n} is out of range: allowed are 1 or more")
    return n


def _handler(args: argparse.Namespace) -> int:
    # names: the experiments' results folders (OUT/policy-static/); any accepted spelling picks one
    names = list(reproduce.TARGETS) if args.name == "all" else [vocabulary.reproduce_folder(args.name)]
    out = output_folder(args.out)
    sections = []
    jobs = min(args.jobs, len(names))
    work = [(name, out, args.seed, args.short, args.seeds) for name in names]
    from ..progress import Bar

    bar = Bar(len(names) if len(names) > 1 else 0, "reproduce", enabled=True if args.progress else None, unit="target")
    if not bar.total:
        bar.close()
    if jobs > 1:
        # targets are independent: run them on `jobs` processes, print in the usual order
        import concurrent.futures
        import multiprocessing

        context = multiprocessing.get_context("fork" if "fork" in multiprocessing.get_all_start_methods() else "spawn")
        with concurrent.futures.ProcessPoolExecutor(max_workers=jobs, mp_context=context) as pool:
            results = pool.map(_one, work)
            for section, seconds in results:
                sections.append(section)
                bar.write(section.headline if args.quiet else f"{section.headline}  [{seconds:.1f} s]")
                bar.advance()
    else:
        for item in work:
            section, seconds = _one(item)
            sections.append(section)
            bar.write(section.headline if args.quiet else f"{section.headline}  [{seconds:.1f} s]")
            bar.advance()
    bar.close()
    report = reproduce.write_index(sections, out, args.seed, args.short, args.seeds) if len(sections) > 1 else out / names[0] / "report.md"
    if not args.quiet:
        print(f"report: {report} (data, plots and report of each experiment in {out}/<experiment>/)")
    return 0


def add_parser(sub: argparse._SubParsersAction) -> None:
    main = vocabulary.reproduce_targets(include_extra=False)
    extra = [n for n in vocabulary.reproduce_targets() if n not in main]
    p = sub.add_parser("reproduce", help="the thesis' experiments: data, plots and a report beside the thesis' figures",
                       description="Runs one of the thesis' experiments (or all) in the Box2D world and writes, into "
                                   "OUT/FOLDER/, its data (CSV, JSON), plots (PNG) and report.md. Experiments: " +
                                   ", ".join(main) + "; by name only (not in 'all'): " + ", ".join(extra) + ". An "
                                   "experiment running a built-in scenario has its name; '-' is accepted for '_' "
                                   "(policy-static), and so are the old names (preference-junction). FOLDER is the "
                                   "name with '-' for '_' (policy_static: OUT/policy-static/; preference_tjunction: "
                                   "OUT/preference-junction/).")
    p.add_argument("name", metavar="NAME", help="an experiment, or 'all': " + ", ".join(main))
    add_common(p, out="results")
    p.add_argument("--seeds", type=_seed_count, default=5, metavar="N",
                   help="seed-dependent figures are median [min, max] over N seeds from --seed on (default 5)")
    p.add_argument("--jobs", type=_job_count, default=min(2, os.cpu_count() or 1), metavar="N",
                   help="run the targets of 'all' on N processes (default: 2, or 1 on one core); the files are the "
                        "same whatever N")
    p.add_argument("--short", action="store_true", help="shrink every run (seconds instead of minutes; for tests)")
    p.add_argument("--quiet", action="store_true", help="print only the results (no timings, no report path)")
    p.add_argument("--progress", action="store_true",
                   help="draw the progress bar on stderr even when it is not a terminal (default: on a terminal only)")
    p.set_defaults(handler=_handler)
