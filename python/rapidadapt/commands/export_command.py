"""`rapidadapt export RUN_DIR --format mcap|parquet [--out PATH]`: a run folder's log (log.csv and
scenario.json, as `rapidadapt run` writes them) as MCAP (Foxglove) or Parquet; see rapidadapt.export."""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

FORMATS = ("mcap", "parquet")


def _export(args: argparse.Namespace) -> int:
    try:
        from .. import export
    except ImportError as e:  # an optional extra
        raise ValueError(f"export needs the optional packages mcap, pyarrow and pandas ({e.name} is missing): "
                         f"pip install 'rapidadapt[export]'") from None
    start = time.perf_counter()
    try:
        path = export.export(args.run_dir, args.format, args.out)
    except ImportError as e:
        raise ValueError(f"--format {args.format} needs the optional package {e.name}: "
                         f"pip install 'rapidadapt[export]'") from None
    wall = time.perf_counter() - start
    print(f"wrote {path} ({path.stat().st_size / 1e6:.1f} MB in {wall:.2f} s)", file=sys.stdout)
    return 0


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("export", help="a run's log as MCAP (Foxglove) or Parquet",
                       description="Exports a run folder (rapidadapt run --out DIR: log.csv, scenario.json) as MCAP "
                                   "(Foxglove's well-known schemas, JSON-encoded: pose, laser scan, arena; plus "
                                   "behavior, belief and evidence channels) or Parquet (one typed row per tick). "
                                   "The layouts are in the documentation of rapidadapt.export.")
    p.add_argument("run_dir", metavar="RUN_DIR", type=Path, help="a run folder with log.csv and scenario.json")
    p.add_argument("--format", choices=FORMATS, default="mcap", help="output format (default mcap)")
    p.add_argument("--out", type=Path, default=None, metavar="PATH",
                   help="output file (default RUN_DIR/log.mcap or RUN_DIR/log.parquet)")
    p.set_defaults(handler=_export)
