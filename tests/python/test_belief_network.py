"""BeliefNetwork from Python: Pearl's message passing against a numpy brute-force enumeration
(hypothesis), a textbook network, the naive-Bayes factory, batch queries, JSON and every error."""
import json

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

import rapidadapt as ra


# --- brute force -----------------------------------------------------------------------------

def enumerate_marginals(cards, parents, cpts, evidence):
    """Marginals of every variable given evidence (likelihood vectors), by summing the full joint.
    Returns (marginals, P(evidence))."""
    n = len(cards)
    operands = []
    for v in range(n):
        operands += [cpts[v], list(parents[v]) + [v], evidence[v], [v]]
    joint = np.einsum(*operands, list(range(n)))
    total = joint.sum()
    marginals = []
    for v in range(n):
        others = tuple(a for a in range(n) if a != v)
        marginals.append(joint.sum(axis=others) / total if total > 0 else None)
    return marginals, total


def random_cpt(rng, shape, zeros=0.1):
    t = rng.random(shape) ** 2 + 1e-3
    t[rng.random(shape) < zeros] = 0.0
    t = t.reshape(-1, shape[-1])
    t[t.sum(axis=1) == 0, 0] = 1.0
    return (t / t.sum(axis=1, keepdims=True)).reshape(shape)


@st.composite
def polytrees(draw, max_nodes=10, max_joint=60_000):
    """A random polytree or forest: structure drawn by hypothesis, numbers by a drawn seed."""
    n = draw(st.integers(1, max_nodes))
    cards = [draw(st.integers(2, 4)) for _ in range(n)]
    while np.prod(cards) > max_joint:
        cards[int(np.argmax(cards))] -= 1
    parents = [[] for _ in range(n)]
    edges = []
    for i in range(1, n):
        if draw(st.integers(0, 11)) == 0:
            continue  # a forest now and then
        j = draw(st.integers(0, i - 1))
        if draw(st.booleans()) and len(parents[j]) < 3:
            edges.append((i, j))  # i becomes another parent of j
            parents[j].append(i)
        else:
            edges.append((j, i))
            parents[i].append(j)
    seed = draw(st.integers(0, 2**32 - 1))
    return cards, parents, edges, seed


def build(cards, parents, edges, seed):
    rng = np.random.default_rng(seed)
    net = ra.BeliefNetwork()
    for v, c in enumerate(cards):
        net.add_variable(f"x{v}", c)
    parents_in_order = [[] for _ in cards]
    for p, c in edges:
        net.add_edge(f"x{p}", f"x{c}")
        parents_in_order[c].append(p)
    cpts = []
    for v, c in enumerate(cards):
        shape = tuple(cards[p] for p in parents_in_order[v]) + (c,)
        cpts.append(random_cpt(rng, shape))
        net.set_cpt(f"x{v}", cpts[-1])
    return net, parents_in_order, cpts, rng


def random_evidence(net, cards, rng):
    net.clear_evidence()
    evidence = []
    for v, c in enumerate(cards):
        pick = rng.random()
        lam = np.ones(c)
        if pick < 0.3:
            s = int(rng.integers(c))
            lam = np.eye(c)[s]
            net.set_evidence(f"x{v}", s)
        elif pick < 0.5:
            lam = 3.0 * rng.random(c) * (rng.random(c) > 0.2)
            if lam.sum() == 0:
                lam[0] = 0.5
            net.set_likelihood(f"x{v}", lam)
        evidence.append(lam)
    return evidence


# --- properties ------------------------------------------------------------------------------

@settings(max_examples=150, deadline=None)
@given(polytrees())
def test_every_marginal_equals_enumeration(tree):
    cards, parents, edges, seed = tree
    net, parents, cpts, rng = build(cards, parents, edges, seed)
    for _ in range(3):  # new evidence on the same compiled network
        evidence = random_evidence(net, cards, rng)
        expected, total = enumerate_marginals(cards, parents, cpts, evidence)
        if total == 0:
            with pytest.raises(ValueError, match="probability zero"):
                net.beliefs()
            continue
        beliefs = net.beliefs()
        assert list(beliefs) == [f"x{v}" for v in range(len(cards))]
        for v in range(len(cards)):
            got = beliefs[f"x{v}"]
            assert got.dtype == np.float64 and got.shape == (cards[v],)
            np.testing.assert_allclose(got, expected[v], rtol=0, atol=1e-10)
            assert abs(got.sum() - 1.0) < 1e-12
            np.testing.assert_array_equal(net.belief(f"x{v}"), got)


@settings(max_examples=60, deadline=None)
@given(polytrees(max_nodes=8), st.data())
def test_batch_equals_single_queries(tree, data):
    cards, parents, edges, seed = tree
    net, parents, cpts, rng = build(cards, parents, edges, seed)
    n = len(cards)
    target = data.draw(st.integers(0, n - 1))
    observed = data.draw(st.lists(st.integers(0, n - 1), unique=True, max_size=n))
    names = [f"x{v}" for v in observed]
    states = np.array([[int(rng.integers(-1, cards[v])) for v in observed] for _ in range(12)],
                      dtype=np.int64).reshape(12, len(observed))
    try:
        batch = net.belief_batch(f"x{target}", names, states)
    except ValueError as e:
        assert "probability zero" in str(e)
        return
    assert batch.shape == (12, cards[target])
    query = net.query(f"x{target}", names)
    for r in range(12):
        for v, s in zip(observed, states[r]):
            if s < 0:
                net.clear_evidence(f"x{v}")
            else:
                net.set_evidence(f"x{v}", int(s))
        single = net.belief(f"x{target}")
        np.testing.assert_allclose(batch[r], single, rtol=0, atol=1e-14)
        np.testing.assert_allclose(query(states[r]), single, rtol=0, atol=1e-14)
        lam = [np.ones(c) for c in cards]
        for v, s in zip(observed, states[r]):
            if s >= 0:
                lam[v] = np.eye(cards[v])[s]
        expected, _ = enumerate_marginals(cards, parents, cpts, lam)
        np.testing.assert_allclose(single, expected[target], rtol=0, atol=1e-10)


# --- a textbook polytree -----------------------------------------------------------------------

def burglary_network():
    """Russell & Norvig, "Artificial Intelligence: A Modern Approach", 3rd ed., Fig. 14.2: the
    burglary network is a polytree. State 0 = true, 1 = false."""
    net = ra.BeliefNetwork()
    for name in ["Burglary", "Earthquake", "Alarm", "JohnCalls", "MaryCalls"]:
        net.add_variable(name, 2)
    net.add_edge("Burglary", "Alarm")
    net.add_edge("Earthquake", "Alarm")
    net.add_edge("Alarm", "JohnCalls")
    net.add_edge("Alarm", "MaryCalls")
    net.set_cpt("Burglary", [0.001, 0.999])
    net.set_cpt("Earthquake", [0.002, 0.998])
    net.set_cpt("Alarm", [[[0.95, 0.05], [0.94, 0.06]], [[0.29, 0.71], [0.001, 0.999]]])
    net.set_cpt("JohnCalls", [[0.90, 0.10], [0.05, 0.95]])
    net.set_cpt("MaryCalls", [[0.70, 0.30], [0.01, 0.99]])
    return net


def test_burglary_posterior_of_russell_norvig():
    # AIMA 3rd ed., sec. 14.4.1: P(Burglary | JohnCalls = true, MaryCalls = true) = <0.284, 0.716>.
    net = burglary_network()
    net.set_evidence("JohnCalls", 0)
    net.set_evidence("MaryCalls", 0)
    np.testing.assert_allclose(net.belief("Burglary"), [0.284, 0.716], atol=5e-4)
    # The other posteriors against enumeration, and explaining away: learning of an earthquake
    # lowers the belief in a burglary.
    beliefs = net.beliefs()
    net.set_evidence("Earthquake", 0)
    assert net.belief("Burglary")[0] < beliefs["Burglary"][0]
    cards = [2] * 5
    parents = [[], [], [0, 1], [2], [2]]
    cpts = [burglary_network().cpt(v) for v in ["Burglary", "Earthquake", "Alarm", "JohnCalls", "MaryCalls"]]
    expected, _ = enumerate_marginals(cards, parents, cpts, [np.ones(2)] * 3 + [np.eye(2)[0]] * 2)
    for v, name in enumerate(["Burglary", "Earthquake", "Alarm", "JohnCalls", "MaryCalls"]):
        np.testing.assert_allclose(beliefs[name], expected[v], atol=1e-12)


def test_soft_evidence_is_a_virtual_child():
    # A likelihood vector on X is the same as a hidden binary child Z of X observed in state 0 with
    # P(Z = 0 | x) proportional to the likelihood (Pearl 1988, sec. 2.2.2 "virtual evidence").
    net = burglary_network()
    net.set_likelihood("Alarm", [0.8, 0.1])
    soft = net.beliefs()
    twin = burglary_network()
    twin.add_variable("Z", 2)
    twin.add_edge("Alarm", "Z")
    twin.set_cpt("Z", [[0.8, 0.2], [0.1, 0.9]])
    twin.set_evidence("Z", 0)
    for name, b in soft.items():
        np.testing.assert_allclose(twin.belief(name), b, atol=1e-14)


# --- naive Bayes -------------------------------------------------------------------------------

def behavior_network(rng, m=3, n=8):
    prior = random_cpt(rng, (m,), zeros=0)
    cpts = [random_cpt(rng, (m, 2), zeros=0) for _ in range(n)]
    return prior, cpts


def test_naive_bayes_factory_and_fast_path_agree_with_general_engine():
    rng = np.random.default_rng(5)
    prior, cpts = behavior_network(rng)
    names = ["B"] + [f"S{i}" for i in range(1, 9)]
    net = ra.BeliefNetwork.naive_bayes(prior, cpts, names)
    assert net.is_naive_bayes and net.fast_path
    assert net.variables == names and net.children("B") == names[1:] and net.parents("S3") == ["B"]
    np.testing.assert_array_equal(net.cpt("B"), prior)
    np.testing.assert_array_equal(net.cpt("S4"), cpts[3])
    states = rng.integers(-1, 2, size=(500, 8))
    query = net.query("B", names[1:])
    fast = query(states)
    net.fast_path = False
    general = query(states)
    np.testing.assert_allclose(fast, general, rtol=0, atol=1e-12)
    # Eq. 3.2/3.3 by hand: Bel(B) = beta * prior * prod_i CPT_i[:, s_i].
    for r in range(0, 500, 7):
        hand = prior.copy()
        for i, s in enumerate(states[r]):
            if s >= 0:
                hand = hand * cpts[i][:, s]
        np.testing.assert_allclose(fast[r], hand / hand.sum(), rtol=0, atol=1e-12)
    # Default names.
    assert ra.BeliefNetwork.naive_bayes(prior, cpts[:2]).variables == ["B", "S1", "S2"]


def test_naive_bayes_factory_errors():
    prior = np.array([0.5, 0.5])
    with pytest.raises(ValueError, match="CPT 0 has 3 rows; expected 2"):
        ra.BeliefNetwork.naive_bayes(prior, [np.full((3, 2), 0.5)])
    with pytest.raises(ValueError, match="2 names for 3 variables"):
        ra.BeliefNetwork.naive_bayes(prior, [np.full((2, 2), 0.5)] * 2, ["B", "S"])
    with pytest.raises(ValueError, match="CPT of 'S1' row 1 sums to"):
        ra.BeliefNetwork.naive_bayes(prior, [np.array([[0.5, 0.5], [0.5, 0.6]])])
    with pytest.raises(ValueError, match="2-D"):
        ra.BeliefNetwork.naive_bayes(prior, [np.full(2, 0.5)])


# --- batch and query objects ---------------------------------------------------------------------

def test_batch_keeps_the_networks_evidence():
    net = burglary_network()
    net.set_evidence("JohnCalls", 0)
    net.set_likelihood("Earthquake", [0.5, 1.0])
    before = net.beliefs()
    out = net.belief_batch("Burglary", ["MaryCalls", "Alarm"], np.array([[0, -1], [1, 0], [-1, -1]]))
    assert out.shape == (3, 2)
    assert net.evidence() == {"JohnCalls": 0, "Earthquake": pytest.approx(np.array([0.5, 1.0]))}
    for name, b in net.beliefs().items():
        np.testing.assert_array_equal(b, before[name])
    np.testing.assert_allclose(out[2], before["Burglary"], atol=1e-15)
    net.set_evidence("MaryCalls", 0)
    np.testing.assert_allclose(out[0], net.belief("Burglary"), atol=1e-15)


def test_query_object():
    net = burglary_network()
    q = net.query("Burglary", ["JohnCalls", "MaryCalls"])
    assert q.target == "Burglary" and q.observed == ["JohnCalls", "MaryCalls"]
    one = q(np.array([0, 0]))
    assert one.shape == (2,)
    np.testing.assert_allclose(one, [0.284, 0.716], atol=5e-4)
    np.testing.assert_array_equal(q([[0, 0]])[0], one)  # lists work too
    np.testing.assert_array_equal(q(np.array([[0, 0]], dtype=np.int32))[0], one)
    assert q(np.zeros((0, 2), dtype=np.int64)).shape == (0, 2)
    with pytest.raises(TypeError, match="integer array"):
        q(np.array([0.0, 0.0]))
    with pytest.raises(ValueError, match=r"shape \(N, 2\)"):
        q(np.zeros((4, 3), dtype=np.int64))
    with pytest.raises(ValueError, match="evidence row 1: state 2 of 'MaryCalls' is out of range"):
        q(np.array([[0, 0], [0, 2]]))
    with pytest.raises(ValueError, match="evidence row 0: state -2"):
        q(np.array([[-2, 0]]))
    with pytest.raises(ValueError, match="listed twice"):
        net.query("Burglary", ["JohnCalls", "JohnCalls"])
    with pytest.raises(ValueError, match="unknown variable 'Nobody'"):
        net.belief_batch("Nobody", [], np.zeros((1, 0), dtype=int))


# --- JSON ----------------------------------------------------------------------------------------

def test_json_round_trip(tmp_path):
    net = burglary_network()
    doc = json.loads(net.to_json())
    assert doc["format"] == "rapidadapt-belief-network" and doc["version"] == 1
    assert doc["variables"][2] == {"name": "Alarm", "card": 2, "parents": ["Burglary", "Earthquake"],
                                   "cpt": [[0.95, 0.05], [0.94, 0.06], [0.29, 0.71], [0.001, 0.999]]}
    path = tmp_path / "burglary.json"
    net.save(path)
    back = ra.BeliefNetwork.load(str(path))
    assert back.to_json() == net.to_json()
    assert ra.BeliefNetwork.from_json(net.to_json()).variables == net.variables
    for name in net.variables:
        np.testing.assert_array_equal(back.cpt(name), net.cpt(name))
        np.testing.assert_allclose(back.belief(name), net.belief(name), atol=1e-15)


def test_malformed_json_names_the_field(tmp_path):
    good = json.loads(burglary_network().to_json())
    cases = [
        (lambda d: d.pop("variables"), r"\(document\)\.variables: missing"),
        (lambda d: d.update(format="other"), "format: must be"),
        (lambda d: d["variables"][1].pop("card"), r"variables\[1\]\.card: missing"),
        (lambda d: d["variables"][1].update(card=-1), r"variables\[1\]: cardinality of 'Earthquake'"),
        (lambda d: d["variables"][2]["parents"].append("Nobody"), r"variables\[2\]\.parents\[2\]: unknown variable 'Nobody'"),
        (lambda d: d["variables"][0]["parents"].append("JohnCalls"), r"variables\[3\]\.parents\[0\]: edge .Alarm. -> .JohnCalls. would close a directed cycle"),
        (lambda d: d["variables"][2]["cpt"].pop(), r"variables\[2\]\.cpt: CPT of 'Alarm' has 3 x 2 entries"),
        (lambda d: d["variables"][3]["cpt"][1].append(0.0), r"variables\[3\]\.cpt\[1\]: has 3 entries; expected 2"),
        (lambda d: d["variables"][4]["cpt"][0].__setitem__(0, -0.7), r"variables\[4\]\.cpt: CPT of 'MaryCalls' has a negative entry"),
    ]
    for mutate, message in cases:
        doc = json.loads(json.dumps(good))
        mutate(doc)
        with pytest.raises(ValueError, match=message):
            ra.BeliefNetwork.from_json(json.dumps(doc))
    with pytest.raises(ValueError, match="not valid JSON"):
        ra.BeliefNetwork.from_json("{not json")
    with pytest.raises(FileNotFoundError):
        ra.BeliefNetwork.load(tmp_path / "missing.json")


# --- validation ------------------------------------------------------------------------------------

def test_every_bad_input_raises_a_clear_error():
    net = ra.BeliefNetwork()
    with pytest.raises(ValueError, match="non-empty"):
        net.add_variable("", 2)
    with pytest.raises(ValueError, match="cardinality of 'A' must be between 1"):
        net.add_variable("A", 0)
    assert net.add_variable("A", 2) == 0
    net.add_variable("B", 3)
    net.add_variable("C", 2)
    with pytest.raises(ValueError, match="duplicate variable name 'A'"):
        net.add_variable("A", 2)
    with pytest.raises(ValueError, match="unknown variable 'X'; the network has 'A', 'B', 'C'"):
        net.add_edge("A", "X")
    net.add_edge("A", "B")
    net.add_edge("B", "C")
    with pytest.raises(ValueError, match="directed cycle"):
        net.add_edge("C", "A")
    with pytest.raises(ValueError, match="undirected loop"):
        net.add_edge("A", "C")
    with pytest.raises(ValueError, match="duplicate edge"):
        net.add_edge("A", "B")
    with pytest.raises(ValueError, match=r"has shape \(3, 2\); expected \(2, 3\) \(parents A in edge order"):
        net.set_cpt("B", np.full((3, 2), 0.5))
    with pytest.raises(ValueError, match="negative entry"):
        net.set_cpt("A", [1.5, -0.5])
    with pytest.raises(ValueError, match="within 1e-9"):
        net.set_cpt("A", [0.5, 0.5 + 1e-8])
    with pytest.raises(ValueError, match="non-finite"):
        net.set_cpt("A", [np.nan, 0.5])
    with pytest.raises(TypeError, match="real numbers"):
        net.set_cpt("A", ["a", "b"])
    with pytest.raises(ValueError, match=r"no CPT set for 'A'; expected shape \(2,\)"):
        net.compile()
    net.set_cpt("A", np.array([1, 0]))  # integers are fine
    net.set_cpt("B", [[1.0, 0.0, 0.0], [0.0, 0.5, 0.5]])
    net.set_cpt("C", np.full((3, 2), 0.5))
    assert net.cpt_shape("B") == (2, 3)
    with pytest.raises(ValueError, match=r"state 3 of 'B' is out of range; allowed 0\.\.2"):
        net.set_evidence("B", 3)
    with pytest.raises(ValueError, match="unknown variable 'Q'"):
        net.set_evidence("Q", 0)
    with pytest.raises(ValueError, match="has 2 entries; expected 3"):
        net.set_likelihood("B", [1, 1])
    with pytest.raises(ValueError, match="negative"):
        net.set_likelihood("B", [1, -1, 1])
    with pytest.raises(ValueError, match="all zero"):
        net.set_likelihood("B", [0, 0, 0])
    with pytest.raises(ValueError, match="non-finite"):
        net.set_likelihood("B", [0, np.nan, 1])
    with pytest.raises(ValueError, match="1-D"):
        net.set_likelihood("B", [[1, 1, 1]])
    with pytest.raises(TypeError, match="real numbers"):
        net.set_likelihood("B", np.array([1j, 1, 1]))
    with pytest.raises(TypeError):
        net.set_evidence("B", 1.5)
    # A is always 0, so B is always 0: B = 1 has probability zero.
    net.set_evidence("B", 1)
    with pytest.raises(ValueError, match="probability zero.*B=1"):
        net.belief("C")
    net.clear_evidence("B")
    assert net.belief("B")[0] == 1.0
    net.clear_evidence()
    assert net.evidence() == {}
    for b in net.beliefs().values():
        assert b.sum() == pytest.approx(1.0, abs=1e-12)
    assert "A" in net and "Z" not in net and len(net) == 3


def test_set_cpt_after_queries_updates_values():
    net = ra.BeliefNetwork.naive_bayes([0.5, 0.5], [[[0.9, 0.1], [0.2, 0.8]]])
    net.set_evidence("S1", 0)
    np.testing.assert_allclose(net.belief("B"), [0.9 / 1.1, 0.2 / 1.1])
    net.set_cpt("B", [0.2, 0.8])
    np.testing.assert_allclose(net.belief("B"), [0.18 / 0.34, 0.16 / 0.34])


@settings(max_examples=40, deadline=None)
@given(polytrees(max_nodes=12))
def test_json_round_trip_of_random_polytrees(tree):
    cards, parents, edges, seed = tree
    net, parents, cpts, _ = build(cards, parents, edges, seed)
    back = ra.BeliefNetwork.from_json(net.to_json())
    assert back.variables == net.variables
    for v, name in enumerate(net.variables):
        assert back.parents(name) == net.parents(name)
        np.testing.assert_array_equal(back.cpt(name), cpts[v])
    for name, b in net.beliefs().items():
        np.testing.assert_allclose(back.belief(name), b, rtol=0, atol=1e-15)


def test_small_and_disconnected_networks():
    net = ra.BeliefNetwork()
    net.add_variable("only", 1)  # a single state is allowed
    net.set_cpt("only", [1.0])
    assert net.belief("only").tolist() == [1.0]
    net.add_variable("coin", 2)
    net.set_cpt("coin", [0.25, 0.75])
    np.testing.assert_allclose(net.belief("coin"), [0.25, 0.75])
    net.add_variable("die", 3)
    net.set_cpt("die", [0.2, 0.3, 0.5])
    net.set_likelihood("die", [0, 1, 1])
    np.testing.assert_allclose(net.belief("die"), [0, 0.375, 0.625])
    np.testing.assert_allclose(net.belief("coin"), [0.25, 0.75])  # independent components
    # Impossible evidence anywhere makes P(evidence) = 0 for the whole network.
    net.set_cpt("die", [0.0, 0.5, 0.5])
    net.set_likelihood("die", [1, 0, 0])
    with pytest.raises(ValueError, match="probability zero"):
        net.belief("coin")


def _per_query_belief(net, names, row):
    """Bel(B) through the per-query path: the row's evidence set one variable at a time (-1: none)."""
    net.clear_evidence()
    for name, state in zip(names, row):
        if state >= 0:
            net.set_evidence(name, int(state))
    return net.belief("B")


@pytest.mark.parametrize("sensors", [900, 1024, 10_000])
def test_batched_naive_bayes_with_thousands_of_sensors(sensors):
    """The batch path rescales (and falls back to log space), so thousands of sensors give the
    answer of an independent log-space computation instead of inf/NaN or 'probability zero'."""
    rng = np.random.default_rng(sensors)
    m = 3
    prior = np.array([0.5, 0.3, 0.2])
    cpts = [rng.dirichlet([0.5, 0.5], size=m) for _ in range(sensors)]  # (m, 2) rows sum to one
    net = ra.BeliefNetwork.naive_bayes(prior, cpts)
    names = [f"S{i + 1}" for i in range(sensors)]
    states = rng.integers(0, 2, size=(20, sensors))
    states[:, ::7] = -1  # some unobserved
    bel = net.belief_batch("B", names, states)
    # independent: sum of logs, then softmax
    table = np.stack(cpts)  # (sensors, m, 2)
    log_p = np.tile(np.log(prior), (len(states), 1))
    for r, row in enumerate(states):
        seen = row >= 0
        log_p[r] += np.log(table[np.flatnonzero(seen), :, row[seen]]).sum(axis=0)
    expected = np.exp(log_p - log_p.max(axis=1, keepdims=True))
    expected /= expected.sum(axis=1, keepdims=True)
    assert np.isfinite(bel).all()
    np.testing.assert_allclose(bel.sum(axis=1), 1.0, rtol=1e-12)
    # absolute 1e-15: a behavior whose product fell more than 1e-308 below the best one's on the
    # way may come out 0 where the exact value is, say, 1e-165
    np.testing.assert_allclose(bel, expected, rtol=1e-9, atol=1e-15)
    if sensors <= 1024:  # the per-query path (evidence set one variable at a time) agrees too
        for r in range(2):
            np.testing.assert_allclose(_per_query_belief(net, names, states[r]), bel[r], rtol=1e-9, atol=1e-15)


@pytest.mark.parametrize("m", range(2, 17))
def test_batched_naive_bayes_for_any_behavior_count(m):
    """Every m takes the same linear-in-m batch (unrolled up to 16, a run-time loop beyond): rows
    equal an independent numpy log-space computation and the per-query path, and sum to one."""
    rng = np.random.default_rng(100 + m)
    for sensors in (1, 9, 500, 4000):
        prior = rng.dirichlet(np.ones(m))
        cpts = [rng.dirichlet(np.ones(int(c)), size=m) for c in rng.integers(2, 5, sensors)]
        net = ra.BeliefNetwork.naive_bayes(prior, cpts)
        names = [f"S{i + 1}" for i in range(sensors)]
        states = np.stack([rng.integers(0, len(c[0]), size=8) for c in cpts], axis=1)
        states[rng.random(states.shape) < 0.1] = -1
        bel = net.belief_batch("B", names, states)
        table = np.ones((sensors, m, 4))  # padded to 4 states: log 1 = 0 for the unused ones
        for i, c in enumerate(cpts):
            table[i, :, : c.shape[1]] = c
        log_p = np.tile(np.log(prior), (len(states), 1))
        for r, row in enumerate(states):
            seen = np.flatnonzero(row >= 0)
            log_p[r] += np.log(table[seen, :, row[seen]]).sum(axis=0)
        expected = np.exp(log_p - log_p.max(axis=1, keepdims=True))
        expected /= expected.sum(axis=1, keepdims=True)
        np.testing.assert_allclose(bel.sum(axis=1), 1.0, rtol=0, atol=1e-14)
        np.testing.assert_allclose(bel, expected, rtol=1e-10, atol=1e-15)
        if sensors <= 500:
            for r in range(3):
                np.testing.assert_allclose(_per_query_belief(net, names, states[r]), bel[r], rtol=1e-11, atol=1e-15)


def test_batched_naive_bayes_tiny_factors_fall_back_to_log_space():
    """Single CPT entries of 1e-250: the product underflows between rescalings; the row is redone in
    log space, and only evidence of probability zero is refused."""
    cpts = [np.array([[1e-250, 1 - 1e-250], [2e-250, 1 - 2e-250]]) for _ in range(4)]
    net = ra.BeliefNetwork.naive_bayes(np.array([0.5, 0.5]), cpts)
    bel = net.belief_batch("B", ["S1", "S2", "S3", "S4"], np.zeros((1, 4), dtype=np.int64))
    np.testing.assert_allclose(bel[0], [1 / 17, 16 / 17], rtol=1e-12)
    zero = [np.array([[0.0, 1.0], [0.0, 1.0]])]
    with pytest.raises(ValueError, match="probability zero"):
        ra.BeliefNetwork.naive_bayes(np.array([0.5, 0.5]), zero).belief_batch("B", ["S1"], np.zeros((1, 1), dtype=np.int64))


# --- pickling ---------------------------------------------------------------------------------

@settings(max_examples=60, deadline=None)
@given(polytrees(max_nodes=8))
def test_a_pickled_network_answers_bit_for_bit_the_same(tree):
    """The class docstring: pickles (structure, CPTs, evidence, fast_path) to a network that
    answers bit for bit the same."""
    import pickle

    cards, parents, edges, seed = tree
    net, parents, cpts, rng = build(cards, parents, edges, seed)
    random_evidence(net, cards, rng)
    net.fast_path = bool(rng.random() < 0.5)
    copy = pickle.loads(pickle.dumps(net))
    assert copy.variables == net.variables and copy.fast_path == net.fast_path
    for name in net.variables:
        assert copy.parents(name) == net.parents(name) and copy.children(name) == net.children(name)
        np.testing.assert_array_equal(copy.cpt(name), net.cpt(name))
    assert list(copy.evidence()) == list(net.evidence())
    try:
        expected = net.beliefs()
    except ValueError:  # evidence of probability zero: the copy says so too
        with pytest.raises(ValueError, match="probability zero"):
            copy.beliefs()
        return
    got = copy.beliefs()
    for name in net.variables:
        np.testing.assert_array_equal(got[name], expected[name])


def test_a_network_still_being_built_pickles_too():
    import pickle

    net = ra.BeliefNetwork()
    net.add_variable("A", 3)
    net.add_variable("B", 2)
    net.add_edge("A", "B")
    net.set_cpt("A", [0.2, 0.3, 0.5])  # B has no CPT yet
    copy = pickle.loads(pickle.dumps(net))
    assert copy.parents("B") == ["A"] and copy.cpt_shape("B") == (3, 2)
    np.testing.assert_array_equal(copy.cpt("A"), [0.2, 0.3, 0.5])
    with pytest.raises(ValueError, match="no CPT set for 'B'"):
        copy.compile()


def test_a_2000_node_polytree_agrees_across_paths_and_with_enumeration():
    """A 2,000-node random polytree (cards 2-4, at most 3 parents) beside a 6-node component: the
    incremental per-query path (set_evidence, belief), the batch (BeliefQuery), a pickled copy
    (compiled afresh) and, for the small component, enumeration agree; every belief sums to one."""
    import pickle
    rng = np.random.default_rng(2000)
    big, small = 2000, 6
    n = big + small
    cards = [int(c) for c in rng.integers(2, 5, size=n)]
    parents = [[] for _ in range(n)]
    for first, size in ((0, big), (big, small)):
        for i in range(first + 1, first + size):
            j = int(rng.integers(first, i))
            if rng.random() < 0.6 and len(parents[j]) < 3:
                parents[j].append(i)
            else:
                parents[i].append(j)
    cpts = [random_cpt(rng, tuple(cards[p] for p in parents[v]) + (cards[v],), zeros=0.0) for v in range(n)]
    net = ra.BeliefNetwork()
    for v in range(n):
        net.add_variable(f"v{v}", cards[v])
    for v in range(n):
        for p in parents[v]:
            net.add_edge(f"v{p}", f"v{v}")
    for v in range(n):
        net.set_cpt(f"v{v}", cpts[v])
    observed = sorted(int(v) for v in rng.choice(big, size=20, replace=False))
    targets = [int(v) for v in rng.choice([v for v in range(big) if v not in observed], size=4, replace=False)]
    states = np.stack([rng.integers(-1, cards[v], size=12) for v in observed], axis=1)
    soft = rng.random(cards[big + 4]) + 0.1
    net.set_evidence(f"v{big + 1}", 1)
    net.set_likelihood(f"v{big + 4}", soft)
    for t in targets:
        batch = net.query(f"v{t}", [f"v{v}" for v in observed])(states)
        for r, row in enumerate(states):
            for v, s in zip(observed, row):
                if s < 0:
                    net.clear_evidence(f"v{v}")
                else:
                    net.set_evidence(f"v{v}", int(s))
            single = net.belief(f"v{t}")
            np.testing.assert_allclose(single, batch[r], rtol=0, atol=1e-12)
            assert abs(single.sum() - 1.0) <= 1e-12
    copy = pickle.loads(pickle.dumps(net))
    for v in list(range(0, n, 37)) + targets:
        assert np.array_equal(copy.belief(f"v{v}"), net.belief(f"v{v}"))
        assert abs(net.belief(f"v{v}").sum() - 1.0) <= 1e-12
    sub = list(range(big, n))
    evidence = [np.ones(cards[v]) for v in sub]
    evidence[1], evidence[4] = np.eye(cards[big + 1])[1], soft
    local = {v: i for i, v in enumerate(sub)}
    marginals, total = enumerate_marginals([cards[v] for v in sub], [[local[p] for p in parents[v]] for v in sub],
                                           [cpts[v] for v in sub], evidence)
    assert total > 0
    for i, v in enumerate(sub):
        np.testing.assert_allclose(net.belief(f"v{v}"), marginals[i], rtol=0, atol=1e-10)
