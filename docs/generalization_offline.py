"""Offline check of design.md §10: how well do generalizers answer at the first visit to an
informative state of policy_dynamic?

Runs seeds 1-5 (the teacher teaches every tick, so the demonstrations do not depend on the
learner), segments each run by its known schedule (an oracle the learner does not have) and, at
every first visit to an informative state (avoid and approach disagree there) in a policy's data,
asks each generalizer trained on that policy's data so far. Needs scikit-learn (not a
dependency of rapidadapt):

    pip install scikit-learn && python docs/generalization_offline.py
"""
from __future__ import annotations

import warnings
from collections import defaultdict
from typing import Callable

import numpy as np
from sklearn.tree import DecisionTreeClassifier

from rapidadapt.experiments import policy as P

warnings.filterwarnings("ignore")
MIRROR_BEHAVIOR = np.array([0, 2, 1])  # forward, left, right -> forward, right, left
Predictor = Callable[[np.ndarray], int]


def features(states: np.ndarray) -> np.ndarray:
    """near (level 0) and seen (level <= 1) per sensor: the predicates the levels policies use."""
    return np.concatenate([states == 0, states <= 1], axis=1).astype(float)


def with_mirror(states: np.ndarray, labels: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Adds every state seen left-right mirrored (sensor order reversed) with left/right swapped."""
    return np.concatenate([states, states[:, ::-1]]), np.concatenate([labels, MIRROR_BEHAVIOR[labels]])


def nearest(mirror: bool) -> Callable[[np.ndarray, np.ndarray], Predictor]:
    def fit(states: np.ndarray, labels: np.ndarray) -> Predictor:
        if mirror:
            states, labels = with_mirror(states, labels)

        def predict(s: np.ndarray) -> int:
            d = np.abs(states - s).sum(axis=1)
            return int(np.argmax(np.bincount(labels[d == d.min()], minlength=3)))
        return predict
    return fit


def vdm(mirror: bool) -> Callable[[np.ndarray, np.ndarray], Predictor]:
    """Nearest by the value difference metric of the labels (design.md §4.11), as the scenarios'
    learner: images counted in the metric, not voting at a query that is its own mirror image."""
    def fit(states: np.ndarray, labels: np.ndarray) -> Predictor:
        counted_s, counted_l = with_mirror(states, labels) if mirror else (states, labels)
        levels = int(max(states.max(), 2)) + 1
        p = np.ones((states.shape[1], levels, 3))
        for i in range(states.shape[1]):
            np.add.at(p[i], (counted_s[:, i], counted_l), 1.0)
        p /= p.sum(axis=2, keepdims=True)

        def predict(s: np.ndarray) -> int:
            vs, vl = (counted_s, counted_l) if mirror and not np.array_equal(s, s[::-1]) else (states, labels)
            d = np.abs(p[np.arange(len(s)), s][None, :, :] - p[np.arange(len(s))[None, :], vs]).sum(axis=(1, 2))
            return int(np.argmax(np.bincount(vl[d <= d.min() + 1e-9], minlength=3)))
        return predict
    return fit


def tree(mirror: bool) -> Callable[[np.ndarray, np.ndarray], Predictor]:
    def fit(states: np.ndarray, labels: np.ndarray) -> Predictor:
        if mirror:
            states, labels = with_mirror(states, labels)
        model = DecisionTreeClassifier(random_state=0).fit(features(states), labels)
        return lambda s: int(model.predict(features(s[None]))[0])
    return fit


GENERALIZERS = {"nearest": nearest(False), "nearest+mirror": nearest(True), "vdm": vdm(False), "vdm+mirror": vdm(True),
                "tree": tree(False), "tree+mirror": tree(True)}


def main() -> None:
    base = P.load_spec("policy_dynamic")
    right: dict[str, list[bool]] = defaultdict(list)
    for seed in P.SEEDS:
        spec = P.load_spec_dict(P.with_overrides(base, seed=seed))
        run = P.run(spec)
        states = np.asarray(run.log["states"], dtype=np.int64)
        intended = np.asarray(run.log["intended"], dtype=np.int64)
        teach, _ = P.phases(spec, len(states))
        data: dict[str, dict[tuple[int, ...], int]] = {p: {} for p in P.POLICIES}
        for ph in teach:
            other = P.policy_actions(states[ph.begin:ph.end], P.other_policy(ph.policy))
            known = data[ph.policy]
            fitted: dict[str, Predictor] = {}
            size = -1
            for t in range(ph.begin, ph.end):
                key = tuple(states[t])
                if intended[t] != other[t - ph.begin] and key not in known and known:
                    if size != len(known):  # refit only when the policy's data grew
                        size = len(known)
                        x, y = np.array(list(known)), np.array(list(known.values()))
                        fitted = {name: fit(x, y) for name, fit in GENERALIZERS.items()}
                    for name, predict in fitted.items():
                        right[name].append(predict(states[t]) == intended[t])
                known[key] = int(intended[t])
        print(f"seeds 1..{seed}: first visits {len(right['nearest'])};",
              ", ".join(f"{name} {100 * np.mean(v):.0f} %" for name, v in right.items()), flush=True)


if __name__ == "__main__":
    main()
