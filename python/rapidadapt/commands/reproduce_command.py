"""`rapidadapt reproduce` (placeholder until built)."""
from __future__ import annotations

import argparse


def add_parser(sub: argparse._SubParsersAction) -> None:
    sub.add_parser("reproduce", help="(not built yet)")
