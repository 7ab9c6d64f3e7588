"""Timing on a noisy, shared machine: repeated blocks, medians, and ratios taken pair by pair
(ours and each alternative run back to back inside every block, in alternating order), so a
load spike shifts both sides of a ratio instead of one."""
from __future__ import annotations

import time
from typing import Callable


def seconds(fn: Callable[[], object]) -> float:
    start = time.perf_counter()
    fn()
    return time.perf_counter() - start


def paired_blocks(ours: Callable[[], object], theirs: dict[str, Callable[[], object]], blocks: int):
    """Runs `blocks` blocks; in each, ours and every alternative once, the order flipped every
    block. Returns (our seconds per block, {name: their seconds per block}, {name: their/ours per
    block})."""
    ours_times: list[float] = []
    their_times = {name: [] for name in theirs}
    ratios = {name: [] for name in theirs}
    ours()  # warm-up: first-call costs (imports, caches, page faults) out of the samples
    for fn in theirs.values():
        fn()
    for block in range(blocks):
        names = list(theirs) if block % 2 == 0 else list(reversed(theirs))
        if block % 2:
            timed = {name: seconds(theirs[name]) for name in names}
            mine = seconds(ours)
        else:
            mine = seconds(ours)
            timed = {name: seconds(theirs[name]) for name in names}
        ours_times.append(mine)
        for name, t in timed.items():
            their_times[name].append(t)
            ratios[name].append(t / mine)
    return ours_times, their_times, ratios
