"""Teaching streams of the signal-level switching scenario (python/rapidadapt/signal_experiment.py):
the user teaches one behavior per period, one datum per control tick; a noisy teacher replaces a
fraction of the demonstrations by a random other behavior (seeded)."""
from __future__ import annotations

import numpy as np

M = 3  # forward, left, right


def switching(interval_s: float, periods: int, rate_hz: float) -> tuple[np.ndarray, list[tuple[int, int]]]:
    """True preference per tick (behaviors 0, 1, 2, 0, ... for `interval_s` each) and the periods
    as (begin, end) tick ranges."""
    n = int(round(interval_s * rate_hz))
    truth = np.repeat(np.arange(periods) % M, n).astype(np.int32)
    return truth, [(k * n, (k + 1) * n) for k in range(periods)]


def after_previous(previous_s: float, new_s: float, rate_hz: float) -> tuple[np.ndarray, list[tuple[int, int]]]:
    """Behavior 0 taught for `previous_s`, then behavior 1 for `new_s`."""
    a, b = int(round(previous_s * rate_hz)), int(round(new_s * rate_hz))
    truth = np.r_[np.zeros(a, np.int32), np.ones(b, np.int32)]
    return truth, [(0, a), (a, a + b)]


def demonstrations(truth: np.ndarray, noise: float, seed: int) -> np.ndarray:
    """What the teacher shows: the truth, except a `noise` fraction replaced by another behavior."""
    rng = np.random.default_rng(seed)
    shown = truth.copy()
    wrong = rng.random(truth.size) < noise
    shown[wrong] = (truth[wrong] + rng.integers(1, M, int(wrong.sum()))) % M
    return shown
