"""`rapidadapt run SCENARIO|FILE` (placeholder until built)."""
from __future__ import annotations

import argparse


def add_parser(sub: argparse._SubParsersAction) -> None:
    sub.add_parser("run", help="(not built yet)")
