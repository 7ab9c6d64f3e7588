"""`rapidadapt sweep` (placeholder until built)."""
from __future__ import annotations

import argparse


def add_parser(sub: argparse._SubParsersAction) -> None:
    sub.add_parser("sweep", help="(not built yet)")
