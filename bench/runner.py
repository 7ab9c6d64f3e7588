"""Runs every bench/bench_*.py in its own subprocess (`python bench/bench_X.py [--quick] --json
OUT.json`), collects the rows and writes results.md. Exits non-zero if any module failed or wrote
rows that break the protocol."""
from __future__ import annotations

import argparse
import datetime
import json
import os
import shlex
import subprocess
import sys
import time
from pathlib import Path

from . import machine, report
from .protocol import FIELDS

BENCH_DIR = Path(__file__).resolve().parent
REPO = BENCH_DIR.parent


# A full run writes the committed results; a quick run (checks, not figures) writes elsewhere unless
# --results / --json-dir say otherwise, so it never overwrites them.
FULL_RESULTS, FULL_JSON = BENCH_DIR / "results.md", BENCH_DIR / "out" / "json"
QUICK_RESULTS, QUICK_JSON = REPO / "build" / "bench-quick" / "results.md", REPO / "build" / "bench-quick" / "json"


def parse_args(argv):
    p = argparse.ArgumentParser(prog="bench/run", description=__doc__.splitlines()[0])
    p.add_argument("--quick", action="store_true", help="tiny repetition counts: seconds in total (for the tests)")
    p.add_argument("--only", nargs="*", default=None, metavar="NAME",
                   help="run only these modules, e.g. confidence memory (default: all bench_*.py)")
    p.add_argument("--results", type=Path, default=None,
                   help="where to write the table (default bench/results.md; with --quick build/bench-quick/results.md)")
    p.add_argument("--json-dir", type=Path, default=None,
                   help="where each module's rows go (default bench/out/json; with --quick build/bench-quick/json)")
    p.add_argument("--timeout", type=float, default=3600.0, help="seconds allowed per module")
    args = p.parse_args(argv)
    if args.results is None:
        args.results = QUICK_RESULTS if args.quick else FULL_RESULTS
    if args.json_dir is None:
        args.json_dir = QUICK_JSON if args.quick else FULL_JSON
    return args


def modules(only) -> list[Path]:
    found = sorted(BENCH_DIR.glob("bench_*.py"))
    if only:
        wanted = {n if n.startswith("bench_") else f"bench_{n}" for n in only}
        found = [f for f in found if f.stem in wanted]
        missing = wanted - {f.stem for f in found}
        if missing:
            raise SystemExit(f"no such bench module: {sorted(missing)}; have {[f.stem for f in sorted(BENCH_DIR.glob('bench_*.py'))]}")
    return found


def child_env() -> dict:
    """The modules import rapidadapt; in a source tree built with RAPIDADAPT_DEV_INPLACE that is python/.
    The BLAS under numpy/scipy gets one thread (unless the caller set it), as ours runs on one; it
    is set here because it must be set before numpy is imported."""
    env = dict(os.environ)
    for var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        env.setdefault(var, "1")
    dev = REPO / "python"
    try:
        import rapidadapt  # noqa: F401
    except ImportError:
        if any((dev / "rapidadapt").glob("_core*.so")):
            env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(dev), env.get("PYTHONPATH")]))
    return env


def check_rows(rows) -> str:
    if not isinstance(rows, list) or not rows:
        return "the JSON is not a non-empty list of rows"
    for r in rows:
        missing = [f for f in FIELDS if f not in r]
        if missing:
            return f"row {r.get('benchmark')!r} / {r.get('implementation')!r} lacks {missing}"
    return ""


def run_module(path: Path, quick: bool, json_dir: Path, timeout: float, env) -> tuple[list[dict], str, float]:
    out = json_dir / f"{path.stem}.json"
    out.unlink(missing_ok=True)
    cmd = [sys.executable, str(path)] + (["--quick"] if quick else []) + ["--json", str(out)]
    start = time.perf_counter()
    try:
        done = subprocess.run(cmd, cwd=REPO, env=env, capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        return [], f"timed out after {timeout:g} s", time.perf_counter() - start
    elapsed = time.perf_counter() - start
    if done.returncode != 0:
        return [], f"exit status {done.returncode}\n{done.stderr}", elapsed
    try:
        rows = json.loads(out.read_text())
    except (OSError, ValueError) as e:
        return [], f"no readable JSON at {out}: {e}", elapsed
    return rows, check_rows(rows), elapsed


def why_failed(error: str) -> str:
    """The first line of the error and, for a module that crashed, the last line of its stderr (the
    exception, e.g. "ModuleNotFoundError: No module named 'pyAgrum'"); the whole stderr goes into
    results.md."""
    lines = [line for line in error.splitlines() if line.strip()]
    if not lines:
        return "failed"
    return lines[0] if len(lines) == 1 else f"{lines[0]}: {lines[-1].strip()}"


def main(argv=None) -> int:
    args = parse_args(sys.argv[1:] if argv is None else argv)
    env = child_env()
    started = datetime.datetime.now(datetime.timezone.utc)
    command = "bench/run " + " ".join(shlex.quote(a) for a in (sys.argv[1:] if argv is None else argv))
    header = [("Run", [("date", started.strftime("%Y-%m-%d %H:%M UTC")), ("command", f"`{command.strip()}`"),
                       ("mode", "quick (tiny repetition counts: checks, not figures)" if args.quick else "full"),
                       ("BLAS threads", f"OPENBLAS_NUM_THREADS={env['OPENBLAS_NUM_THREADS']} (ours runs on one thread)")]),
              ("Machine", machine.machine())]
    sections, failed = [], 0
    for path in modules(args.only):
        rows, error, elapsed = run_module(path, args.quick, args.json_dir, args.timeout, env)
        failed += bool(error)
        print(f"{path.stem}: {'FAILED: ' + why_failed(error) if error else f'{len(rows)} rows'} ({elapsed:.1f} s)",
              flush=True)
        sections.append((f"{path.stem} ({elapsed:.1f} s)", rows if not error else [], error))
    header.insert(2, ("Versions", machine.versions()))
    args.results.parent.mkdir(parents=True, exist_ok=True)
    args.results.write_text(report.markdown(header, sections))
    print(f"wrote {args.results}")
    return 1 if failed else 0
