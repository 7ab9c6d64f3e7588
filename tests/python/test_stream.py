"""rapidadapt.stream.SignificanceNB (issue 20): against a brute-force naive Bayes, the rules for
unseen classes and values, change events, batches, river's estimator checks, bad input, and a
quick run of bench/bench_stream.py. No timing is asserted."""
from __future__ import annotations

import copy
import math
import pickle
import random
import re
import sys
from collections import Counter
from pathlib import Path

import numpy as np
import pytest

import rapidadapt as ra
from rapidadapt.stream import SignificanceNB, _binomial_tail

ROOT = Path(__file__).resolve().parents[2]


def stream(seed: int, n: int, classes=("a", "b", "c"), card=(3, 4, 2), missing: float = 0.0, noise: float = 0.2):
    """Discrete data whose class depends on the features (so the model is not trivial)."""
    rng = random.Random(seed)
    out = []
    for _ in range(n):
        x = {f"f{i}": rng.randrange(c) for i, c in enumerate(card)}
        y = classes[(x["f0"] + x["f1"]) % len(classes)] if rng.random() > noise else rng.choice(classes)
        if missing:
            x = {k: v for k, v in x.items() if rng.random() > missing}
        out.append((x, y))
    return out


def brute_force(data, x, features):
    """Naive Bayes with Laplace estimates from plain counts of every datum (what KeepAll keeps):
    P(c | x) ∝ (1 + n_c)/(m + N) Π_f (1 + n_{f,v,c})/(K_f + n_c), K_f = values of f learned
    (a missing key is the value None); features and values never learned are left out."""
    classes = list(dict.fromkeys(y for _, y in data))
    values = {f: list(dict.fromkeys(d.get(f) for d, _ in data)) for f in features}
    n_c = Counter(y for _, y in data)
    n_fvc = Counter((f, d.get(f), y) for d, y in data for f in features)
    m, total = len(classes), len(data)
    scores = {}
    for c in classes:
        p = (1 + n_c[c]) / (m + total)
        for f in features:
            v = x.get(f)
            if v not in values[f]:
                continue
            p *= (1 + n_fvc[(f, v, c)]) / (max(2, len(values[f])) + n_c[c])
        scores[c] = p
    z = sum(scores.values())
    return {c: s / z for c, s in scores.items()}


def test_keep_all_equals_a_brute_force_naive_bayes():
    data = stream(1, 400, missing=0.1)
    model = SignificanceNB(detect_changes=False)
    for x, y in data:
        model.learn_one(x, y)
    features = ["f0", "f1", "f2"]
    probes = [x for x, _ in stream(2, 50, missing=0.2)] + [{"f0": 9, "f1": 1}, {"zz": 1}, {}]
    for x in probes:
        got, want = model.predict_proba_one(x), brute_force(data, x, features)
        assert list(got) == list(want)
        for c in want:
            assert got[c] == pytest.approx(want[c], rel=1e-12, abs=1e-15)
        assert sum(got.values()) == pytest.approx(1.0, abs=1e-12)
        assert model.predict_one(x) == max(want, key=want.get)


def test_significance_rule_probabilities_are_the_naive_bayes_of_its_kept_counts():
    """With the thesis' rule the stores keep fewer data; the probabilities are still exactly the
    naive Bayes of the counts the stores hold."""
    data = stream(3, 300)
    model = SignificanceNB(rule="significance", detect_changes=False)
    for x, y in data:
        model.learn_one(x, y)
    learner = model.learner
    assert learner.stored < 4 * len(data)  # the rule discarded data
    m = learner.behaviors
    prior = learner.prior_store.counts()
    for x in (x for x, _ in stream(4, 30)):
        states = [model.values(f).index(x[f]) for f in model.features]
        scores = []
        for c in range(m):
            p = (1 + prior[c]) / (m + prior.sum())
            for i, d in enumerate(states):
                card = learner.sensor_states[i]
                row = [learner.store(i, e).counts()[c] for e in range(card)]
                p *= (1 + row[d]) / (card + sum(row))
            scores.append(p)
        z = sum(scores)
        got = model.predict_proba_one(x)
        assert [got[c] for c in model.classes] == pytest.approx([s / z for s in scores], rel=1e-12)


def test_unseen_values_classes_and_features_follow_the_documented_rules():
    model = SignificanceNB()
    assert model.predict_proba_one({"a": 1}) == {} and model.predict_one({"a": 1}) is None
    model.learn_one({"a": 1, "b": "x"}, "only")
    assert model.predict_proba_one({"a": 7}) == {"only": 1.0} and model.predict_one({}) == "only"
    model.learn_one({"a": 2, "b": "y"}, "other")
    model.learn_one({"a": 3, "b": "x"}, 3.5)  # a third class, a third value: the model grows
    assert model.classes == ["only", "other", 3.5] and model.values("a") == [1, 2, 3]
    # an unseen value and an unseen feature contribute nothing: same as leaving them out
    assert model.predict_proba_one({"a": 99, "b": "x", "new": 0}) == pytest.approx(model.predict_proba_one({"b": "x"}))
    # a missing feature is the value "absent", which becomes a category once learned
    model.learn_one({"b": "y"}, "other")
    assert None in model.values("a")
    assert model.predict_proba_one({"b": "y"}) != pytest.approx(model.predict_proba_one({"a": 99, "b": "y"}))
    assert model.predict_proba_one({"a": float("nan"), "b": "y"}) == model.predict_proba_one({"b": "y"})


def test_growth_keeps_every_kept_datum():
    """Adding a class or a value rebuilds the learner; nothing it kept changes."""
    model = SignificanceNB(rule="significance", detect_changes=False)
    for x, y in stream(5, 200, classes=("a", "b")):
        model.learn_one(x, y)
    before = [model.learner.store(i, d).data().tolist() for i in range(3) for d in range(model.learner.sensor_states[i])]
    prior = model.learner.prior_store.data().tolist()
    model.learn_one({"f0": 0, "f1": 0, "f2": 7}, "new")  # one new class, one new value of f2
    assert model.learner.behaviors == 3 and model.learner.sensor_states[2] == 3
    after = [model.learner.store(i, d).data().tolist() for i in range(3) for d in range(model.learner.sensor_states[i])]
    assert model.learner.prior_store.data().tolist()[:-1] == prior
    changed = [b for b, a in zip(before, after) if a[: len(b)] != b]
    assert not changed


def test_deterministic_and_clone_and_pickle():
    data = stream(6, 500)
    a, b = SignificanceNB(), SignificanceNB()
    for x, y in data:
        a.learn_one(x, y)
        b.learn_one(x, y)
    probe = data[0][0]
    assert a.predict_proba_one(probe) == b.predict_proba_one(probe) and a.changes == b.changes
    c = pickle.loads(pickle.dumps(a))
    assert c.predict_proba_one(probe) == a.predict_proba_one(probe) and repr(c) == repr(a)
    d = copy.deepcopy(a)
    d.learn_one(probe, "c")
    assert d.n_learned == a.n_learned + 1
    assert a.clone().n_learned == 0 and repr(a.clone()) == repr(a)
    w = SignificanceNB(rule=ra.Window(5))
    w.learn_one({"f": 1}, 0)
    assert pickle.loads(pickle.dumps(w)).keeping_rule == ra.Window(5)


def flip_stream(seed: int, n: int, change: int, noise: float = 0.0):
    """y = x0 xor x1 on 4 binary features until `change`, then its negation (every instance
    contradicts the old concept)."""
    rng = random.Random(seed)
    out = []
    for t in range(n):
        x = {f"x{i}": rng.randrange(2) for i in range(4)}
        y = (x["x0"] + 2 * x["x1"]) % 3 if t < change else (x["x0"] + 2 * x["x1"] + 1) % 3
        if rng.random() < noise:
            y = rng.randrange(3)
        out.append((x, y))
    return out


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_change_event_after_an_abrupt_change_and_none_before(seed):
    model = SignificanceNB()
    events = []
    for t, (x, y) in enumerate(flip_stream(seed, 1500, 800, noise=0.05)):
        model.learn_one(x, y)
        if model.drift_detected:
            events.append(t)
    assert events and all(e >= 800 for e in events), events
    assert events[0] < 830 and len(events) == 1
    assert model.changes == [e + 1 for e in events]
    # after the restart the new concept is held
    x = {"x0": 1, "x1": 1, "x2": 0, "x3": 0}
    assert model.predict_one(x) == 1


def test_no_change_event_on_a_stationary_noisy_stream():
    model = SignificanceNB()
    for x, y in stream(7, 6000, noise=0.3):
        model.learn_one(x, y)
        assert not model.drift_detected
    off = SignificanceNB(detect_changes=False)
    for x, y in flip_stream(1, 1200, 600):
        off.learn_one(x, y)
        assert not off.drift_detected


def test_keep_confidence_skips_data_the_model_is_sure_of():
    sure = SignificanceNB(keep_confidence=0.99, detect_changes=False)
    every = SignificanceNB(detect_changes=False)
    for x, y in flip_stream(4, 2000, 10_000):
        sure.learn_one(x, y)
        every.learn_one(x, y)
    assert sure.learner.stored < every.learner.stored / 5
    assert sure.predict_one({"x0": 1, "x1": 0, "x2": 0, "x3": 1}) == 1


def test_binomial_tail_is_the_exact_sum():
    for k, n, p in [(3, 30, 0.01), (17, 50, 0.12), (90, 300, 0.2), (200, 300, 0.7), (1, 5, 0.3), (0, 5, 0.1), (6, 5, 0.1)]:
        exact = sum(math.comb(n, i) * p ** i * (1 - p) ** (n - i) for i in range(k, n + 1))
        assert _binomial_tail(k, n, p) == pytest.approx(exact, rel=1e-10, abs=1e-300)


def test_batches_match_one_at_a_time():
    pd = pytest.importorskip("pandas")
    data = stream(8, 300, missing=0.15)
    one, many = SignificanceNB(), SignificanceNB()
    for x, y in data:
        one.learn_one(x, y)
    X = pd.DataFrame([x for x, _ in data])
    many.learn_many(X, pd.Series([y for _, y in data]))
    probes = pd.DataFrame([x for x, _ in stream(9, 40, missing=0.3)] + [{"f0": 17}])
    rows = [{k: v for k, v in r.items() if not (isinstance(v, float) and math.isnan(v))}
            for r in probes.to_dict("records")]
    assert list(many.predict_many(probes)) == [one.predict_one(r) for r in rows]
    proba = many.predict_proba_many(probes)
    assert list(proba.columns) == one.classes
    for j, r in enumerate(rows):
        assert proba.iloc[j].to_dict() == pytest.approx(one.predict_proba_one(r), rel=1e-12)
    # numpy: column j is feature j, as a 1-D array x is
    arr = np.array([[x.get(f"f{i}", 0) for i in range(3)] for x, _ in data])
    a, b = SignificanceNB(), SignificanceNB()
    a.learn_many(arr, np.array([y for _, y in data]))
    for row, (_, y) in zip(arr, data):
        b.learn_one(row, y)
    assert list(a.predict_many(arr[:30])) == [b.predict_one(r) for r in arr[:30]]


def test_bad_input_raises():
    model = SignificanceNB()
    with pytest.raises(ValueError, match="missing"):
        model.learn_one({"a": 1}, None)
    with pytest.raises(ValueError, match="missing"):
        model.learn_one({"a": 1}, float("nan"))
    with pytest.raises(TypeError, match="hashable"):
        model.learn_one({"a": [1, 2]}, 1)
    with pytest.raises(TypeError, match="hashable"):
        model.learn_one({"a": 1}, [1])
    with pytest.raises(TypeError, match="dict"):
        model.learn_one("abc", 1)
    with pytest.raises(ValueError, match="1-D"):
        model.learn_one(np.zeros((2, 2)), 1)
    assert model.n_learned == 0 and model.classes == [] and model.features == []
    with pytest.raises(ValueError, match="rows"):
        model.learn_many(np.zeros((3, 2)), [1, 2])
    for bad in [dict(rule="nope"), dict(delta=0.0), dict(windows=()), dict(windows=(1,)), dict(keep_confidence=2.0),
                dict(contradiction_confidence=-0.1), dict(min_contradictions=0), dict(warmup=-1),
                dict(rule="significance", theta=2.0), dict(rule="window", window_size=0)]:
        with pytest.raises((ValueError, TypeError)):
            SignificanceNB(**bad)


def test_river_estimator_checks():
    """river's own checks (river.checks.yield_checks: what check_estimator runs) on the default
    parameters. Their datasets are continuous and every distinct float is a category here, so
    the features are rounded to one significant digit first (the checks themselves are
    unchanged); the memory-growth check is skipped (_unit_test_skips says why)."""
    checks = pytest.importorskip("river.checks")
    original = checks._yield_datasets

    def rounded(model, scale=1):
        for dataset in original(model, scale):
            yield [({k: float(f"{v:.1g}") if isinstance(v, float) else v for k, v in x.items()}, y)
                   for x, y in dataset]

    checks._yield_datasets = rounded
    try:
        model = SignificanceNB()
        ran = []
        for check in checks.yield_checks(model):
            if check.__name__ in model._unit_test_skips():
                continue
            check(model.clone())
            ran.append(check.__name__)
    finally:
        checks._yield_datasets = original
    assert {"check_learn_many_matches_learn_one", "check_predict_proba_one", "check_pickling",
            "check_shuffle_features_no_impact", "check_emerging_features"} <= set(ran)


def test_quick_benchmark_run(tmp_path):
    """bench_stream on tiny streams: every method has every measure it should, figures are
    finite, and the markdown and protocol rows are written (no timing is asserted)."""
    pytest.importorskip("river")
    sys.path.insert(0, str(ROOT / "bench"))
    try:
        import bench_stream
    finally:
        sys.path.remove(str(ROOT / "bench"))
    results = [bench_stream.bench("STAGGER", [1], 150), bench_stream.bench("SEA", [1], 400)]
    for r in results:
        assert len(r["table"]) == len(bench_stream.methods(1, None)) + 1  # + the oracle
        for name, m in r["table"].items():
            assert 0.0 <= m["accuracy"]["median"] <= 1.0
            assert m["changes"] == (2 if r["stream"] == "STAGGER" else 3)
            assert (m["misses"] is None) == (m["false_alarms"] is None)
            assert (m["misses"] is None) == (name in ("SignificanceNB, no change events", "naive Bayes, no reset",
                                                     "naive Bayes, blind reset every 200",
                                                     "HoeffdingAdaptiveTreeClassifier",
                                                     "naive Bayes reset at the true changes (oracle)"))
    text = bench_stream.render(results, "python bench/bench_stream.py --quick")
    assert text.count("| SignificanceNB (ours) |") == 2 and "## STAGGER" in text and "## SEA" in text
    rows = bench_stream.protocol_rows(results)
    assert any(r["target"] and r["implementation"] == bench_stream.OURS for r in rows)
    assert all(r["median"] is None or math.isfinite(r["median"]) for r in rows)


def test_readme_tables_are_the_results_file():
    """README's streaming section shows bench/stream_results.md's tables unchanged."""
    results = (ROOT / "bench" / "stream_results.md").read_text()
    readme = (ROOT / "README.md").read_text()
    section = readme.split("## As a streaming classifier (river)", 1)[1].split("\n## ", 1)[0]
    table_lines = [line for line in results.splitlines() if line.startswith("|")]
    assert len(table_lines) >= 2 * 16
    for line in table_lines:
        assert line in section, line
    speed = re.findall(r"^Cost per instance.*$", results, re.M)
    assert speed and all(s in section for s in speed)
    assert readme.index("## As a streaming classifier (river)") < readme.index("## Performance")


def test_module_docstring_example_runs():
    import doctest

    import rapidadapt.stream

    assert doctest.testmod(rapidadapt.stream).failed == 0
