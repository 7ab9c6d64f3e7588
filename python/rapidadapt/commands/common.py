"""Options and checks every subcommand shares: --seed, --out, and values that must be in range."""
from __future__ import annotations

import argparse
import math
from pathlib import Path


def seed_value(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"'{text}' is not a seed: give an integer in [0, 2**64)") from None
    if not 0 <= value < 2**64:
        raise argparse.ArgumentTypeError(f"seed {value} is out of range: allowed are integers in [0, 2**64)")
    return value


def positive_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"'{text}' is not a number") from None
    if not (value > 0 and math.isfinite(value)):
        raise argparse.ArgumentTypeError(f"{text} is not allowed: give a finite number > 0")
    return value


def add_common(parser: argparse.ArgumentParser, out: str, seed: int | None = 1) -> None:
    """--seed and --out, with their defaults shown in --help."""
    parser.add_argument("--seed", type=seed_value, default=seed,
                        help=f"random seed: the same seed gives the same run, bit for bit (default {seed})")
    parser.add_argument("--out", type=Path, default=Path(out), help=f"folder for the results (default {out})")


def output_folder(path: Path) -> Path:
    """Creates the folder (and parents); a clear error when it cannot be."""
    if path.exists() and not path.is_dir():
        raise ValueError(f"--out {path} is a file: give a folder")
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise ValueError(f"--out {path}: cannot create the folder ({e.strerror})") from None
    return path
