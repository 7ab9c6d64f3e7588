"""StateLearner from Python, the levels policies, the new scenario settings, and the policy
measures of experiments/policy.py recomputed from the written CSV files by code of this test's
own (plain loops, no numpy convolutions, no shared helpers)."""
import csv
import json
import math
import pickle

import numpy as np
import pytest

import rapidadapt as ra
from rapidadapt.experiments import policy
from rapidadapt.experiments.runs import load_spec

from policy_reference import own_measures as _own_measures, read_csv as _read


def test_state_learner_holds_a_mixed_policy_and_adapts_back():
    f = lambda s: (s[0] + s[1]) % 3  # noqa: E731
    g = lambda s: (s[0] + 2 * s[2] + 1) % 3  # noqa: E731
    states = [(a, b, c) for a in range(3) for b in range(3) for c in range(3)]
    l = ra.StateLearner(3, [3, 3, 3])
    for _ in range(20):
        for s in states:
            l.observe(s, f(s))
    assert all(l.act(s) == f(s) for s in states) and l.change_count == 0 and l.mode == 0
    for _ in range(3):
        for s in states:
            l.observe(s, g(s))
    assert all(l.act(s) == g(s) for s in states) and l.change_count == 1 and l.mode == 1
    back = pickle.loads(pickle.dumps(l))
    assert back.mode == 1 and back.previous_mode == 0 and all(back.act(s) == l.act(s) for s in states)
    for s in states[:6]:  # f again: mode 0 is recalled and answers everywhere
        l.observe(s, f(s))
    assert l.mode == 0 and l.recall_count == 1 and all(l.act(s) == f(s) for s in states)
    assert l.change_modes == [1, 0]
    p = l.posterior(states[3])
    assert abs(p.sum() - 1) < 1e-12
    with pytest.raises(ValueError):
        l.observe((0, 3, 0), 0)
    with pytest.raises(ValueError):
        ra.StateLearnerConfig(capacity=0)


def _nearest_votes(s, labels, m, distance, mirror, temperature):
    """The nearest expert's votes for s from one mode's labels {state: behavior}, by enumeration."""
    n = len(s)
    images = [(t[::-1], mirror[b]) for t, b in labels.items()] if mirror else []
    counted = list(labels.items()) + images  # the value difference metric counts the images too
    if distance == "vdm":
        def prob(i, v):  # P(b | sensor i at v), one pseudo-count per behavior
            c = [1.0 + sum(1 for t, b in counted if t[i] == v and b == j) for j in range(m)]
            return [x / sum(c) for x in c]

        def dist(a, t):
            return sum(sum(abs(x - y) for x, y in zip(prob(i, a[i]), prob(i, t[i]))) for i in range(n))
    else:
        def dist(a, t):
            return sum(abs(x - y) for x, y in zip(a, t))
    symmetric = tuple(s) == tuple(s[::-1])
    voters = list(labels.items()) + ([] if symmetric else images)  # a symmetric query: no images
    best = min(dist(s, t) for t, _ in voters)

    def weight(d):
        if d - best <= 1e-9:
            return 1.0
        return math.exp(-temperature * (d - best)) if temperature > 0 else 0.0
    return [sum(weight(dist(s, t)) for t, b in voters if b == j) for j in range(m)]


def _tree_votes(s, labels, m, mirror, levels=3):
    """The tree expert's votes for s: CART grown here from one mode's labels {state: behavior}
    (plus the mirror images that are not labelled states), as design.md §4.11 specifies it."""
    samples = list(labels.items())
    if mirror:
        samples += [(t[::-1], mirror[b]) for t, b in labels.items() if t[::-1] not in labels]

    def counts(rows):
        return [float(sum(1 for _, b in rows if b == j)) for j in range(m)]

    def leaf(rows):
        c = counts(rows)
        if sum(1 for x in c if x > 0) <= 1:
            return c
        best, split = math.inf, None
        for i in range(len(s)):
            for v in range(levels - 1):
                left = counts([r for r in rows if r[0][i] <= v])
                nl = sum(left)
                nr = len(rows) - nl
                if nl == 0 or nr == 0:
                    continue
                sl = sum(x * x for x in left)
                sr = sum((c[j] - left[j]) ** 2 for j in range(m))
                impurity = (nl - sl / nl) + (nr - sr / nr)
                if impurity < best - 1e-12:
                    best, split = impurity, (i, v)
        i, v = split
        return leaf([r for r in rows if (r[0][i] <= v) == (s[i] <= v)])  # only the branch s falls into
    return leaf(samples)


def _brute_force_posterior(l, s, states, m=3, distance="levels", mirror=(), temperature=0.0, generalizer="nearest",
                           mapped_expert=True):
    """Bel(B | s) of design.md §4.11 from the labels alone, by enumerating every state."""
    cur, prev = l.mode, l.previous_mode
    own = l.label(s)
    if own >= 0:
        return None  # the store answers (checked elsewhere)
    lab_c = {t: l.label(t, cur) for t in states if l.label(t, cur) >= 0}
    lab_p = {t: l.label(t, prev) for t in states if prev >= 0 and l.label(t, prev) >= 0}
    if not lab_c:
        return "previous" if lab_p else "uniform"
    def expert(labels):
        if generalizer == "tree":
            return _tree_votes(tuple(s), labels, m, mirror)
        return _nearest_votes(tuple(s), labels, m, distance, mirror, temperature)
    votes = expert(lab_c)
    nn = [(1 + v) / (m + sum(votes)) for v in votes]
    if not lab_p or not mapped_expert:
        return nn, None
    a = lab_p.get(tuple(s))
    if a is None:
        vp = expert(lab_p)
        a = max(range(m), key=lambda j: (vp[j], -j))
    row = [sum(1 for t in states if lab_p.get(t) == a and lab_c.get(t) == j) for j in range(m)]
    mapped = [nn[j] * (1 + row[j]) / (m + sum(row)) for j in range(m)]
    z = sum(mapped)
    return nn, [x / z for x in mapped]


GENERALIZERS = {"levels": {}, "vdm": dict(distance="vdm"), "vdm+mirror": dict(distance="vdm", mirror=[0, 2, 1]),
                "levels+mirror+temperature": dict(mirror=[0, 2, 1], temperature=1.5),
                "vdm+temperature": dict(distance="vdm", temperature=4.0), "tree": dict(generalizer="tree"),
                "tree+mirror": dict(generalizer="tree", mirror=[0, 2, 1]),
                "tree+mirror, no mapped expert": dict(generalizer="tree", mirror=[0, 2, 1], mapped_expert=False)}


@pytest.mark.parametrize("generalizer", list(GENERALIZERS))
@pytest.mark.parametrize("case", ["unrelated", "shifted"])
def test_generalizer_matches_a_brute_force_enumeration(case, generalizer):
    options = GENERALIZERS[generalizer]
    rng = np.random.default_rng(7)
    states = [(a, b, c) for a in range(3) for b in range(3) for c in range(3)]
    if case == "unrelated":  # the nearest expert answers
        f = lambda s: (s[0] + s[1]) % 3  # noqa: E731
        g = lambda s: (2 * s[0] + s[2]) % 3  # noqa: E731
        old, new = rng.permutation(len(states))[:15], rng.permutation(len(states))[:18]
    else:  # the new policy is the old one shifted by one behavior: the mapped expert takes over
        f = lambda s: sum(s) % 3  # noqa: E731
        g = lambda s: (sum(s) + 1) % 3  # noqa: E731
        old, new = list(range(len(states))) * 3, list(range(20))
    l = ra.StateLearner(3, [3, 3, 3], ra.SignificanceConfig(), ra.StateLearnerConfig(**options))
    for t in old:
        l.observe(states[t], f(states[t]))
    for t in new:
        l.observe(states[t], g(states[t]))
    assert l.mode == 1 and l.previous_mode == 0
    checked = {1: 0, 2: 0}
    for s in states:
        ref = _brute_force_posterior(l, s, states, **options)
        if ref is None:
            continue
        nn, mapped = ref
        src = l.source(s)
        got = l.posterior(s)
        assert abs(got.sum() - 1) < 1e-12
        want = mapped if src == 2 else nn
        assert src in (1, 2) and np.allclose(got, want, rtol=0, atol=1e-12), (s, src, got, want)
        e = l.experts(s)
        if mapped is None:
            assert e[1] == -1  # no mapped expert
        for got_choice, bel in zip(e, (nn, mapped)):
            if bel is None:
                continue
            top = sorted(bel)
            if top[-1] - top[-2] > 1e-12:  # soft votes summed in another order may break an exact tie otherwise
                assert got_choice == int(np.argmax(bel)), (s, nn, mapped, got)
        checked[src] += 1
    assert checked[1 if case == "unrelated" or not options.get("mapped_expert", True) else 2] >= 5


def test_generalizer_options_do_what_they_say():
    cfg = lambda **kw: ra.StateLearnerConfig(**kw)  # noqa: E731
    # Sensor 1 is noise, sensor 0 decides: the value difference metric learns to ignore sensor 1.
    for name, want in (("levels", 0), ("vdm", 2)):
        l = ra.StateLearner(3, [3, 3], ra.SignificanceConfig(), cfg(distance=name))
        for s0, b in ((0, 2), (2, 0)):  # sensor 0 decides, every value of sensor 1 with each
            for s1 in range(3):
                l.observe((s0, s1), b)
        l.observe((1, 0), 2)
        # (1, 2): by levels (0, 2) and (2, 2) tie at 1, one vote each (behavior 0 wins the tie); by vdm
        # sensor 1 hardly tells the behaviors apart, so (1, 0) (sensor 0 alike) is the nearest: 2.
        assert l.act((1, 2)) == want, name
    # The mirror: a state taught on one side answers mirrored on the other, but not where the query
    # is its own mirror image (there only the user's own data tell how the tie is broken).
    l = ra.StateLearner(3, [3, 3], ra.SignificanceConfig(), cfg(mirror=[0, 2, 1]))
    l.observe((0, 2), 2)  # near on the left: turn right
    assert l.act((2, 0)) == 1 and l.source((2, 0)) == 1  # near on the right: turn left, from the image
    l.observe((1, 2), 2)
    assert l.act((1, 1)) == 2  # symmetric: (1, 2) votes right; its image (2, 1) does not vote
    plain = ra.StateLearner(3, [3, 3])
    plain.observe((0, 2), 2)
    assert plain.act((2, 0)) == 2  # without the mirror the one labelled state answers: right
    # Temperature: every labelled state votes exp(-t (d - d_min)).
    l = ra.StateLearner(3, [5], ra.SignificanceConfig(), cfg(temperature=2.0))
    l.observe((0,), 1)
    l.observe((3,), 2)
    w = math.exp(-2.0 * (2 - 1))  # (1,) is 1 from (0,) and 2 from (3,)
    assert np.allclose(l.posterior((1,)), [1 / (4 + w), 2 / (4 + w), (1 + w) / (4 + w)], rtol=0, atol=1e-15)
    c = cfg(distance="vdm", temperature=0.5, mirror=[0, 2, 1])
    assert (c.distance, c.temperature, c.mirror) == ("vdm", 0.5, [0, 2, 1])
    back = pickle.loads(pickle.dumps(c))
    assert (back.distance, back.temperature, back.mirror) == ("vdm", 0.5, [0, 2, 1])
    assert "distance='vdm'" in repr(c)
    for bad, match in ((dict(distance="cosine"), "'levels', 'vdm'"), (dict(temperature=-1.0), r"\[0, 1e6\]"),
                       (dict(temperature=float("nan")), r"\[0, 1e6\]"), (dict(mirror=[0, 2, 2]), "own inverse"),
                       (dict(mirror=[1, 2, 0]), "own inverse")):
        with pytest.raises(ValueError, match=match):
            cfg(**bad)
    with pytest.raises(ValueError, match="one per behavior"):
        ra.StateLearner(3, [3, 3], ra.SignificanceConfig(), cfg(mirror=[1, 0]))
    with pytest.raises(ValueError, match="mirror image"):
        ra.StateLearner(3, [3, 2], ra.SignificanceConfig(), cfg(mirror=[0, 2, 1]))


def test_tree_generalizer_does_what_it_says(tmp_path):
    cfg = lambda **kw: ra.StateLearnerConfig(**kw)  # noqa: E731
    # Behavior 2 where sensor 0 reads near (level 0), else 0; sensors 1 and 2 are noise. A query that
    # differs from every taught near state in the noise sensors: the nearest states by levels are the
    # far ones, the tree splits on sensor 0 only.
    taught = [((0, 0, 0), 2), ((0, 2, 2), 2), ((1, 0, 2), 0), ((2, 1, 1), 0), ((1, 1, 1), 0), ((2, 2, 0), 0)]
    query = (0, 1, 1)
    answers = {}
    for name in ("nearest", "tree"):
        l = ra.StateLearner(3, [3, 3, 3], ra.SignificanceConfig(), cfg(generalizer=name))
        for st, b in taught:
            l.observe(st, b)
        answers[name] = l.act(query)
        assert l.source(query) == 1
    assert answers == {"nearest": 0, "tree": 2}
    # The leaf votes: the two near states, so Bel = (1 + 2) / (3 + 2) for behavior 2.
    assert np.allclose(l.posterior(query), [1 / 5, 1 / 5, 3 / 5], rtol=0, atol=1e-15)
    # Mirror images train the tree, except where the mode labelled the image state itself.
    l = ra.StateLearner(3, [3, 3], ra.SignificanceConfig(), cfg(generalizer="tree", mirror=[0, 2, 1]))
    l.observe((0, 2), 2)
    l.observe((2, 2), 0)
    assert l.act((2, 0)) == 1  # the image of (0, 2): turn left
    l.observe((2, 0), 2)  # the user turns right there too: the image of (0, 2) no longer trains
    assert l.label((2, 0)) == 2 and l.act((1, 0)) == 2
    # Without the mapped expert nothing but the tree answers where the mode has no label.
    l = ra.StateLearner(3, [3, 3, 3], ra.SignificanceConfig(), cfg(generalizer="tree", mapped_expert=False, change_states=1))
    for st, b in taught:
        l.observe(st, b)
    l.observe((0, 0, 0), 1)  # a contradiction: a new mode, the first one is now the previous
    assert l.mode == 1 and l.previous_mode == 0
    assert all(l.source(st) in (0, 1) and l.experts(st)[1] == -1 for st, _ in taught)
    # Config, pickle, repr, checkpoint.
    c = cfg(generalizer="tree", mirror=[0, 2, 1], mapped_expert=False, recall_by_generalizer=True)
    back = pickle.loads(pickle.dumps(c))
    assert (back.generalizer, back.mirror, back.mapped_expert, back.recall_by_generalizer) == ("tree", [0, 2, 1], False, True)
    assert "generalizer='tree'" in repr(c) and "mapped_expert=False" in repr(c) and "recall_by_generalizer=True" in repr(c)
    for bad, match in ((dict(generalizer="forest"), "'nearest', 'tree'"), (dict(generalizer="tree", distance="vdm"), "no distance"),
                       (dict(generalizer="tree", temperature=1.0), "no distance or temperature")):
        with pytest.raises(ValueError, match=match):
            cfg(**bad)
    rng = np.random.default_rng(3)
    l = ra.StateLearner(3, [3] * 8, ra.SignificanceConfig(), cfg(capacity=64, generalizer="tree", mirror=[0, 2, 1],
                                                                 mapped_expert=False))
    for _ in range(300):
        st = rng.integers(0, 3, 8)
        l.observe(st, int((st[0] == 0) + 2 * (st[7] == 0 and st[0] != 0)))
    ra.save_model(l, tmp_path / "tree.ckpt")
    again = ra.load_model(tmp_path / "tree.ckpt")
    assert (again.config.generalizer, again.config.mapped_expert) == ("tree", False)
    probes = rng.integers(0, 3, (200, 8))
    assert np.array_equal(again.posterior_batch(probes), l.posterior_batch(probes))


def test_recall_by_generalizer_recalls_an_old_policy_in_states_it_never_labelled():
    """The user returns to an old policy P in states P's mode was never taught there: scored by the
    old mode's tree, P is recalled (its earlier labels answer again); without the option the
    learner starts a new mode that knows only the newest data."""
    import itertools
    states = [tuple(s) for s in itertools.product(range(3), repeat=3)]
    p = lambda s: 1 if s[0] == 0 else 0  # noqa: E731  the old policy, a rule on sensor 0
    q = lambda s: 2 if s[0] == 0 else 0  # noqa: E731  the policy in between: differs where s0 = 0
    first = [s for s in states if s[1] == 0]  # P taught here only
    back = [s for s in states if s[0] == 0 and s[1] != 0]  # P again, in states P never labelled
    outcome = {}
    for option in (False, True):
        l = ra.StateLearner(3, [3, 3, 3], ra.SignificanceConfig(),
                            ra.StateLearnerConfig(generalizer="tree", recall_by_generalizer=option))
        assert l.config.recall_by_generalizer is option
        for _ in range(3):
            for s in first:
                l.observe(s, p(s))
        for _ in range(3):
            for s in states:
                l.observe(s, q(s))
        assert l.mode == 1 and l.change_count == 1  # Q is a new policy either way
        for s in back[:2]:
            l.observe(s, p(s))
        outcome[option] = (l.mode, l.recall_count, l.act((0, 0, 1)))
    assert outcome[True] == (0, 1, 1)   # P's mode is back, and with it P where only it was taught
    assert outcome[False][:2] == (2, 0)  # a new mode


def test_checkpoint_round_trip(tmp_path):
    l = ra.StateLearner(3, [3] * 8, ra.SignificanceConfig(), ra.StateLearnerConfig(capacity=16))
    rng = np.random.default_rng(1)
    for _ in range(200):
        s = rng.integers(0, 3, 8)
        l.observe(s, int(s[0] % 3))
    ra.save_model(l, tmp_path / "m.ckpt")
    back = ra.load_model(tmp_path / "m.ckpt")
    assert isinstance(back, ra.StateLearner) and back.states_held == l.states_held == 16
    for _ in range(50):
        s = rng.integers(0, 3, 8)
        assert back.act(s) == l.act(s)


def test_levels_policies_are_what_design_says():
    far = [2] * 8
    assert ra.PolicyTeacher.act_levels("avoid", far) == 0 and ra.PolicyTeacher.act_levels("approach", far) == 0
    box_ahead = [2, 2, 2, 1, 1, 2, 2, 2]          # compact thing straight ahead at mid range
    assert ra.PolicyTeacher.act_levels("approach", box_ahead) == 0      # go to it
    assert ra.PolicyTeacher.act_levels("avoid", box_ahead) == 2         # balanced: turn right
    wall_ahead = [2, 1, 1, 1, 1, 1, 1, 2]         # wide thing: a wall
    assert ra.PolicyTeacher.act_levels("approach", wall_ahead) in (1, 2)
    near_left = [2, 2, 0, 2, 2, 2, 2, 2]
    assert ra.PolicyTeacher.act_levels("avoid", near_left) == 2 and ra.PolicyTeacher.act_levels("approach", near_left) == 2


def test_scenario_settings_validate_and_serialise():
    spec = load_spec("policy_dynamic")
    assert spec["learner"]["kind"] == "state" and spec["teacher"]["policies"] == "levels" and spec["start"] == "random"
    a = ra.Scenario.from_json(json.dumps({**spec, "seed": 1})).world.pose()
    b = ra.Scenario.from_json(json.dumps({**spec, "seed": 2})).world.pose()
    assert a != b  # the start pose is drawn per seed
    assert "start" not in load_spec("preference_corridor")  # opt-in: old scenarios serialise as before
    bad = dict(spec, sensors={"thresholds": [1.0]})
    with pytest.raises(ValueError, match="3 states"):
        ra.Scenario.from_json(json.dumps(bad))
    with pytest.raises(ValueError, match="start"):
        ra.Scenario.from_json(json.dumps(dict(spec, start="anywhere")))
    with pytest.raises(ValueError, match="state"):
        ra.Scenario.from_json(json.dumps(dict(spec, learner={"kind": "policy", "capacity": 8})))
    with pytest.raises(ValueError, match="policies"):
        ra.Scenario.from_json(json.dumps(dict(spec, teacher=dict(spec["teacher"], policies="other"))))


# ---------------------------------------------------------------- measures recomputed


@pytest.mark.parametrize("builtin", ["policy_static", "policy_dynamic"])
def test_policy_measures_recomputed_from_the_csv(tmp_path, builtin):
    res = policy.experiment(builtin, tmp_path, seeds=(1, 2), short=True)
    for learner in policy.LEARNERS:
        for seed in (1, 2):
            stem = tmp_path / f"{builtin}_{learner}_seed{seed}"
            spec = json.loads((tmp_path / f"{stem.name}_scenario.json").read_text())
            log = _read(f"{stem}_log.csv")
            for col in ("time", "x", "y", "theta", "intended", "alternative", "teaching", "predicted", "action"):
                assert col in log
            assert all(f"state{i}" in log for i in range(8))
            wand = _read(f"{stem}_wanderers.csv") if "dynamic" in builtin else {}
            arena = ra.Scenario.from_json(json.dumps({**spec, "duration_s": 0})).world.arena
            periods, auto = _own_measures(spec, log, wand, arena)
            got = res["learners"][learner]["per_seed"][seed]
            for k, (adapt, late, moving, nstates, top) in enumerate(periods):
                g = got["periods"][k]
                if k > 0:
                    assert g["adaptation_s"] == pytest.approx(adapt)
                assert g["last_third_agreement"] == pytest.approx(late, nan_ok=True)
                assert g["moving"] == pytest.approx(moving)
                assert g["informative_states"] == nstates
                assert g["top_state_share"] == pytest.approx(top, nan_ok=True)
            a = got["autonomy"]
            assert (a["agreement"], a["collisions_per_min"], a["within_1m"]) == pytest.approx(auto, nan_ok=True)
    assert (tmp_path / f"{builtin}_trajectories.png").exists()
