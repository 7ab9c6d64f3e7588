import numpy as np
import pytest

import rapidadapt as ra

RULES = [ra.SignificanceConfig(), ra.KeepAll(), ra.Window(25), ra.Forgetting(0.98)]


def test_preference_learner_switching_and_estimators():
    seq = np.r_[np.zeros(1200, int), np.ones(1200, int)]
    learner = ra.PreferenceLearner(3)
    trace = learner.observe_batch(seq)
    assert trace["prior"].shape == (2400, 3)
    np.testing.assert_allclose(trace["prior"].sum(axis=1), 1.0, atol=1e-15)
    assert trace["choice"][-1] == 1
    assert ra.adaptation_ticks(trace["choice"], 1200, 2400, 1) == 12
    ml = ra.PreferenceLearner(3, ra.SignificanceConfig(estimator="ml"))
    np.testing.assert_allclose(ml.prior(), [1 / 3] * 3)
    ml.observe_batch(seq)
    assert ml.prior()[1] == 1.0


def test_a_bad_datum_in_a_batch_changes_nothing():
    learner = ra.PreferenceLearner(3)
    learner.observe_batch(np.zeros(10, int))
    before = learner.counts()
    with pytest.raises(ValueError, match=r"b.*= 3.*\[0, 3\)"):
        learner.observe_batch(np.array([1, 1, 3]))
    np.testing.assert_array_equal(learner.counts(), before)


def brute_force_posterior(learner, states):
    """Bel(B | s) by enumerating the joint P(B, S) of the naive-Bayes network, from the stores."""
    m, cards = learner.behaviors, learner.sensor_states
    n = learner.prior_store.counts()
    joint = np.empty(m)
    for b in range(m):
        p = (1 + n[b]) / (m + n.sum())
        for i, card in enumerate(cards):
            counts = np.array([learner.store(i, d).counts()[b] for d in range(card)])
            p *= (1 + counts[states[i]]) / (card + counts.sum())
        joint[b] = p
    return joint / joint.sum()


@pytest.mark.parametrize("rule", RULES, ids=repr)
def test_policy_learner_cpts_posterior_and_batch(rule):
    rng = np.random.default_rng(0)
    cards = [2, 3, 2, 4]
    states = np.column_stack([rng.integers(0, c, 500) for c in cards])
    behaviors = np.where(states[:, 0] == 0, 1, np.where(states[:, 3] >= 2, 2, 0))
    behaviors[250:] = (behaviors[250:] + 1) % 3
    learner = ra.PolicyLearner(3, cards, rule)
    trace = learner.observe_batch(states, behaviors)
    assert trace["kept"].shape == (500, 4) and trace["posterior"].shape == (500, 3)
    for i, card in enumerate(cards):
        cpt = learner.cpt(i)
        assert cpt.shape == (3, card)
        np.testing.assert_allclose(cpt.sum(axis=1), 1.0, atol=1e-14)
    batch = learner.posterior_batch(states)
    for r in range(0, 500, 9):
        one = learner.posterior(states[r])
        np.testing.assert_array_equal(batch[r], one)
        assert learner.act(states[r]) == int(np.argmax(one))
        if not isinstance(rule, ra.Forgetting) and not isinstance(rule, ra.Window):
            np.testing.assert_allclose(one, brute_force_posterior(learner, states[r]), rtol=1e-13)


def test_policy_learner_adapts_to_a_new_policy_for_every_rule_but_keepall_lags():
    """avoid (turn away from the near side) then approach, each taught for a while."""
    rng = np.random.default_rng(2)
    states = rng.integers(0, 2, (4000, 8))
    left_near, right_near = states[:, :4].min(axis=1) == 0, states[:, 4:].min(axis=1) == 0
    avoid = np.where(right_near & ~left_near, 1, np.where(left_near & ~right_near, 2, 0))
    approach = np.where(right_near & ~left_near, 2, np.where(left_near & ~right_near, 1, 0))
    taught = np.r_[avoid[:3000], approach[3000:]]
    sig = ra.PolicyLearner(3, [2] * 8)
    sig.observe_batch(states, taught)
    agree_sig = (sig.posterior_batch(states[3000:]).argmax(axis=1) == approach[3000:]).mean()
    keep_all = ra.PolicyLearner(3, [2] * 8, ra.KeepAll())
    keep_all.observe_batch(states[:3200], taught[:3200])
    agree_all = (keep_all.posterior_batch(states[3000:]).argmax(axis=1) == approach[3000:]).mean()
    assert agree_sig > agree_all


def test_soft_evidence():
    learner = ra.PolicyLearner(3, [2, 3])
    for _ in range(30):
        learner.observe([0, 2], 1)
        learner.observe([1, 0], 2)
    np.testing.assert_allclose(learner.posterior_soft([np.array([1.0, 0]), np.array([0, 0, 1.0])]),
                               learner.posterior([0, 2]), rtol=1e-15)
    with pytest.raises(ValueError, match="needs 3"):
        learner.posterior_soft([np.ones(2), np.ones(2)])


def test_policy_learner_exports_the_behavior_network():
    rng = np.random.default_rng(8)
    cards = [2, 3, 2, 2, 4, 2, 2, 2]
    states = np.column_stack([rng.integers(0, c, 2000) for c in cards])
    learner = ra.PolicyLearner(3, cards)
    learner.observe_batch(states, np.where(states[:, 4] >= 2, 1, np.where(states[:, 0] == 0, 2, 0)))
    net = learner.to_network()
    assert net.variables == ["B"] + [f"S{i}" for i in range(1, 9)]
    np.testing.assert_allclose(net.cpt("B"), learner.prior(), rtol=0, atol=0)
    np.testing.assert_allclose(net.cpt("S5"), learner.cpt(4), rtol=0, atol=0)
    query = net.query("B", [f"S{i}" for i in range(1, 9)])
    np.testing.assert_allclose(query(states[:300]), learner.posterior_batch(states[:300]), atol=1e-12)
    net.fast_path = False
    for s in states[:40]:
        net.clear_evidence()
        for i, v in enumerate(s):
            net.set_evidence(f"S{i + 1}", int(v))
        np.testing.assert_allclose(net.belief("B"), learner.posterior(s), atol=1e-12)


def test_rules_compare_equal_by_value_and_never_raise():
    assert ra.SignificanceConfig(theta=1e-3) == ra.SignificanceConfig(theta=1e-3)
    assert ra.SignificanceConfig() != ra.SignificanceConfig(u=0.3)
    assert (ra.SignificanceConfig() == 1) is False and (ra.Window(3) == "Window(3)") is False
