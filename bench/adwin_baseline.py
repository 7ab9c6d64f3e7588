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


def adwin_policy_predictions(states: np.ndarray, taught: np.ndarray, m: int, card: int,
                             delta: float = 0.002) -> np.ndarray:
    """The policy version: a naive Bayes over (behavior, sensor states) with the same Laplace
    (mean) estimates as PolicyLearner, all counts reset when ADWIN flags drift in its errors.
    Returns, per tick, the behavior it would choose before learning the tick's datum (-1 data are
    skipped: nothing demonstrated)."""
    try:
        from river.drift import ADWIN
    except ImportError as e:
        raise SystemExit("river is required for the ADWIN baseline: pip install .[bench]") from e
    detector = ADWIN(delta=delta)
    states = np.asarray(states, dtype=np.int64)
    sensors = states.shape[1]
    prior = np.zeros(m)
    cond = np.zeros((sensors, card, m))
    rows = np.arange(sensors)
    predicted = np.empty(len(taught), dtype=np.int32)
    for t in range(len(taught)):
        s = states[t]
        logp = np.log((1 + prior) / (m + prior.sum())) + \
            np.log((1 + cond[rows, s]) / (card + cond.sum(axis=1))).sum(axis=0)
        predicted[t] = int(np.argmax(logp))
        b = int(taught[t])
        if b < 0:
            continue
        detector.update(float(predicted[t] != b))
        if detector.drift_detected:
            prior[:] = 0
            cond[:] = 0
        prior[b] += 1
        cond[rows, s, b] += 1
    return predicted
