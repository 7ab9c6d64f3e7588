"""Timings for issue 17 (not a bench_*.py module, no test runs it; it asserts nothing):

    python bench/tools_timing.py export [--ticks 72000]   # rapidadapt export of one hour at 20 Hz
    python bench/tools_timing.py sweep  [--seeds 16] [--repeats 3] [--scenario S] [--run-spec]
                                        # sweep runs on --jobs 1 against --backend threads --jobs 2

`export` makes a run folder of `--ticks` ticks of policy_static (rapidadapt run), then times
`rapidadapt.export.export` for each format, reading log.csv included, `--repeats` times (median).
`sweep` times `sweep_command.run_all` on the same runs with jobs 1 and with two threads, back to
back in alternating order, and prints the median wall times and their ratio. Both print the
machine's load average, because the machine is shared: a ratio measured under load is a floor.
"""
from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def _load() -> str:
    return "load average %.2f %.2f %.2f" % os.getloadavg()


def export_timing(ticks: int, repeats: int) -> None:
    from rapidadapt import export

    with tempfile.TemporaryDirectory() as tmp:
        run = Path(tmp) / "run"
        seconds = ticks / 20.0
        subprocess.run([sys.executable, "-m", "rapidadapt", "run", "policy_static", "--duration", str(seconds),
                        "--no-plots", "--out", str(run)], check=True, stdout=subprocess.DEVNULL)
        print(f"{ticks} ticks ({seconds:g} s at 20 Hz), log.csv {(run / 'log.csv').stat().st_size / 1e6:.1f} MB; {_load()}")
        for fmt in export.FORMATS:
            walls = []
            for _ in range(repeats):
                start = time.perf_counter()
                path = export.export(run, fmt)
                walls.append(time.perf_counter() - start)
            print(f"  export --format {fmt:8s} median {statistics.median(walls):.3f} s  min {min(walls):.3f} s  "
                  f"({path.stat().st_size / 1e6:.1f} MB); {_load()}")


def control_ratio(repeats: int = 3) -> float:
    """What two threads give on this machine right now for work that surely runs without the GIL
    (hashlib's sha256 of 32 MiB): about 2 on an idle 2-core machine, less when it is shared."""
    import hashlib
    import threading

    data = b"x" * (32 << 20)

    def work(k: int) -> None:
        for _ in range(k):
            hashlib.sha256(data).digest()

    ratios = []
    for _ in range(repeats):
        start = time.perf_counter()
        work(8)
        one = time.perf_counter() - start
        threads = [threading.Thread(target=work, args=(4,)) for _ in range(2)]
        start = time.perf_counter()
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        ratios.append(one / (time.perf_counter() - start))
    return statistics.median(ratios)


def released_share(specs: list) -> float:
    """The share of a sweep run's single-thread time spent inside ControlLoop.run_ticks, which
    releases the GIL around the C++ loop (it holds it only to copy the log into numpy arrays)."""
    from rapidadapt import _core as core
    from rapidadapt.commands.sweep_backends import run_switches

    original = core.ControlLoop.run_ticks
    inside = [0.0]

    def timed(self, ticks):  # type: ignore[no-untyped-def]
        start = time.perf_counter()
        try:
            return original(self, ticks)
        finally:
            inside[0] += time.perf_counter() - start

    core.ControlLoop.run_ticks = timed
    try:
        start = time.perf_counter()
        for spec in specs:
            run_switches(spec)
        total = time.perf_counter() - start
    finally:
        core.ControlLoop.run_ticks = original
    return inside[0] / total


def sweep_timing(scenario: str, seeds: int, repeats: int, duration: float | None, run_spec: bool = False) -> None:
    from rapidadapt.commands import sweep_backends, sweep_command

    if run_spec:  # the sweep's runs as before issue 17: runs.run_spec, CPTs sampled in Python 4 times a second
        from rapidadapt.experiments import runs

        sweep_backends.run_switches = lambda spec: runs.run_spec(spec).switches  # type: ignore[assignment]

    specs = [spec for _, _, spec in sweep_command.build_specs(scenario, [{}], list(range(1, seeds + 1)), duration)]
    sweep_command.run_all(specs[:2], 2, "threads")  # warm-up (imports, first allocations)
    one, two = [], []
    for k in range(repeats):
        for mode in (("one", "two") if k % 2 == 0 else ("two", "one")):
            start = time.perf_counter()
            if mode == "one":
                sweep_command.run_all(specs, 1)
                one.append(time.perf_counter() - start)
            else:
                sweep_command.run_all(specs, 2, "threads")
                two.append(time.perf_counter() - start)
    ratios = [a / b for a, b in zip(one, two)]
    print(f"control (sha256, no GIL): two threads {control_ratio():.2f}x one; {_load()}")
    share = released_share(specs[:4])
    print(f"share of a run's time inside run_ticks (GIL released): {share:.0%}, so two threads can give at most "
          f"{min(2.0, 1.0 / max(1e-9, 1.0 - share)):.2f}x")
    print(f"sweep {scenario}: {seeds} runs of {specs[0]['duration_s']:g} s, {os.cpu_count()} cores; {_load()}")
    print(f"  --jobs 1                  median {statistics.median(one):.3f} s  (all: {', '.join(f'{w:.2f}' for w in one)})")
    print(f"  --backend threads --jobs 2 median {statistics.median(two):.3f} s  (all: {', '.join(f'{w:.2f}' for w in two)})")
    print(f"  ratio jobs 1 / threads 2: median {statistics.median(ratios):.2f} (per pair: "
          f"{', '.join(f'{r:.2f}' for r in ratios)})")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = parser.add_subparsers(dest="what", required=True)
    e = sub.add_parser("export")
    e.add_argument("--ticks", type=int, default=72_000)
    e.add_argument("--repeats", type=int, default=3)
    s = sub.add_parser("sweep")
    s.add_argument("--scenario", default="preference_corridor")
    s.add_argument("--seeds", type=int, default=16)
    s.add_argument("--repeats", type=int, default=3)
    s.add_argument("--duration", type=float, default=None)
    s.add_argument("--run-spec", action="store_true", help="time the runs as runs.run_spec does them (before issue 17)")
    args = parser.parse_args()
    if args.what == "export":
        export_timing(args.ticks, args.repeats)
    else:
        sweep_timing(args.scenario, args.seeds, args.repeats, args.duration, args.run_spec)
    return 0


if __name__ == "__main__":
    sys.exit(main())
