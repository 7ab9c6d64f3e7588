"""The drift-detection baseline of issue 7 item 6: naive-Bayes counts over the behaviors (here
the prior P(B) alone, as in the preference learner) that are reset whenever river's ADWIN flags
drift in the stream of prediction errors (1 when the argmax before the datum differs from the
demonstrated behavior)."""
from __future__ import annotations

import numpy as np


def adwin_trace(taught: np.ndarray, m: int, delta: float = 0.002) -> dict[str, np.ndarray]:
    """The same per-datum arrays as PreferenceLearner.observe_batch: choice, prior (mean
    estimator, (1 + n) / (m + sum n)), stored; plus the ticks at which the counts were reset."""
    try:
        from river.drift import ADWIN
    except ImportError as e:
        raise SystemExit("river is required for the ADWIN baseline: pip install .[bench]") from e
    detector = ADWIN(delta=delta)
    counts = [0] * m
    n = len(taught)
    choice = np.empty(n, dtype=np.int32)
    prior = np.empty((n, m))
    stored = np.empty(n)
    resets = []
    for t, b in enumerate(taught.tolist()):
        predicted = counts.index(max(counts))
        detector.update(float(predicted != b))
        if detector.drift_detected:
            counts = [0] * m
            resets.append(t)
        counts[b] += 1
        total = sum(counts)
        choice[t] = counts.index(max(counts))
        prior[t] = [(1 + c) / (m + total) for c in counts]
        stored[t] = total
    return {"choice": choice, "prior": prior, "stored": stored, "resets": np.array(resets, dtype=np.int64)}
