#!/usr/bin/env python3
"""Belief-network query latency and batch throughput: rapidadapt against its anchors.

Networks (same for every engine, same evidence, answers checked equal before timing):
  behavior  the naive-Bayes behavior network of the thesis: B (3 behaviors) -> S1..S8 (binary),
            every sensor observed, query Bel(B).
  polytree  a 20-node random polytree (cardinalities 2-4, up to 3 parents, fixed seed), 8 variables
            observed, query Bel of a variable that is not the network's root: the upward messages
            from the changed variables to the root, then the downward ones from the root to the
            target (the per-query API, the Python call and the batch run the same engine).
Engines: ours in C++ (per-query API, loop inside C++), ours from Python (one call per query, and one
batch call), plain numpy (per query and batched), pgmpy (BeliefPropagation, VariableElimination) and
pyAgrum (LazyPropagation) when importable. Each alternative is used the way a competent user would:
  pyAgrum   one LazyPropagation engine built once, the query variable its only target, hard evidence
            added once and then changed (chgEvidence) only on the variables whose state differs from
            the previous query; makeInference + posterior per query.
  numpy     batched naive Bayes (behavior network): in log space, one matrix product of the one-hot
            states (N, sum of cards) with the stacked log-CPT (sum of cards, |B|), plus the binary
            form (states @ log-ratio), each at 20k, 100k and 1M rows against our batch on the same
            rows; one BLAS thread (OPENBLAS_NUM_THREADS=1 etc. set before numpy is imported, and
            threadpoolctl when importable), since ours runs on one thread. The polytree: one einsum
            with a precomputed contraction path.

Behavior counts (issue 18's batch goal): B with m = 2, 3, 4, 8, 16 behaviors -> 8 binary sensors, the
same rows for every m, belief_batch timed in a C++ loop and from Python; the ratio is per row per
behavior against m = 4 (answers checked against numpy's log-space batch first).

Large polytrees (issue 18): random polytrees of n = 250 ... 16,000 variables (the 20-node generator,
16 observed), C++ loops: build and compile per variable (32,000 too), the per-query API and the batch
per query per variable, and a full pass (every variable's evidence changed) per variable; at 10,000
variables against pyAgrum (LazyPropagation and ShaferShenoyInference, used as above).

Timing: B blocks; in every block each engine sweeps its rows once, engines interleaved (the order
reversed every other block), so the ratios to ours are taken pair by pair inside a block. Reported:
the median over blocks of µs per query and of the per-block ratio to ours (per-query rows against
ours per Python call, batched rows against our batch on the same number of rows, the C++ row
against itself).

Usage: python3 bench/bench_network.py [--quick] [--json out.json]
"""
import argparse
import os
import sys
import time
import warnings
from pathlib import Path

# Ours runs on one thread: so does the BLAS under numpy (set before numpy is first imported).
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import numpy as np  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))
from protocol import row, write_rows  # noqa: E402

import rapidadapt as ra  # noqa: E402
from rapidadapt import _bench  # noqa: E402


def one_blas_thread():
    """A context that holds numpy's BLAS to one thread (threadpoolctl, when importable: needed
    where numpy was imported before this module, e.g. under pytest), and a note saying how."""
    try:
        from threadpoolctl import threadpool_info, threadpool_limits
    except ImportError:
        import contextlib
        return contextlib.nullcontext(), "BLAS threads: OPENBLAS_NUM_THREADS=" + os.environ.get("OPENBLAS_NUM_THREADS", "?")
    limits = threadpool_limits(limits=1, user_api="blas")
    threads = sorted({i.get("num_threads") for i in threadpool_info() if i.get("user_api") == "blas"})
    return limits, f"BLAS threads {threads} (threadpoolctl)"

# batch_sizes: rows per batch call; ours and numpy run the same rows at every size.
FULL = dict(blocks=7, cpp_rows=2000, cpp_repeats=50, call_rows=2000, batch_sizes=(20_000, 100_000, 1_000_000),
            numpy_call_rows=2000, pgmpy_rows=30, agrum_rows=500,
            poly_cpp_repeats=20, poly_call_rows=500, poly_batch_sizes=(2000,), poly_numpy_call_rows=200,
            poly_pgmpy_rows=10, poly_agrum_rows=500, per_m_rows=20_000, per_m_repeats=10,
            scale_sizes=(250, 1000, 4000, 16_000), scale_build_only=(32_000,), scale_rows=400, scale_repeats=5,
            scale_agrum_n=10_000, scale_agrum_rows=400)
QUICK = dict(blocks=2, cpp_rows=20, cpp_repeats=2, call_rows=20, batch_sizes=(200, 1000),
             numpy_call_rows=20, pgmpy_rows=2, agrum_rows=5,
             poly_cpp_repeats=2, poly_call_rows=10, poly_batch_sizes=(20,), poly_numpy_call_rows=5,
             poly_pgmpy_rows=2, poly_agrum_rows=5, per_m_rows=200, per_m_repeats=2,
             scale_sizes=(250, 1000), scale_build_only=(2000,), scale_rows=10, scale_repeats=1,
             scale_agrum_n=300, scale_agrum_rows=10)
CHECK_ROWS = 5
TOLERANCE = 1e-9


# --- networks ------------------------------------------------------------------------------------

class Spec:
    """A network as plain data: cards, parents (CPT axis order), cpts (parents..., card)."""

    def __init__(self, names, cards, parents, cpts, target, observed, states):
        self.names, self.cards, self.parents, self.cpts = names, cards, parents, cpts
        self.target, self.observed, self.states = target, observed, states  # indices, (N, k) int64

    def ours(self):
        net = ra.BeliefNetwork()
        for name, card in zip(self.names, self.cards):
            net.add_variable(name, card)
        for v, ps in enumerate(self.parents):
            for p in ps:
                net.add_edge(self.names[p], self.names[v])
        for v, name in enumerate(self.names):
            net.set_cpt(name, self.cpts[v])
        net.compile()
        return net


def random_rows(rng, shape):
    t = rng.random(shape) + 0.05
    return t / t.sum(axis=-1, keepdims=True)


def behavior_spec(rng, rows, m=3, states=None):
    names = ["B"] + [f"S{i}" for i in range(1, 9)]
    cards = [m] + [2] * 8
    parents = [[]] + [[0]] * 8
    cpts = [random_rows(rng, (m,))] + [random_rows(rng, (m, 2)) for _ in range(8)]
    if states is None:
        states = rng.integers(0, 2, size=(rows, 8)).astype(np.int64)
    return Spec(names, cards, parents, cpts, 0, list(range(1, 9)), states)


def polytree_spec(rng, rows, n=20, observed=8):
    cards = [int(c) for c in rng.integers(2, 5, size=n)]
    parents = [[] for _ in range(n)]
    for i in range(1, n):
        j = int(rng.integers(i))
        if rng.random() < 0.6 and len(parents[j]) < 3:
            parents[j].append(i)
        else:
            parents[i].append(j)
    names = [f"X{v}" for v in range(n)]
    cpts = [random_rows(rng, tuple(cards[p] for p in parents[v]) + (cards[v],)) for v in range(n)]
    observed = sorted(int(v) for v in rng.choice(np.arange(1, n), size=observed, replace=False))
    # Node 0 is our component root; query another unobserved node so the downward path runs too.
    target = next(v for v in range(n - 1, 0, -1) if v not in observed)
    states = np.stack([rng.integers(0, cards[v], size=rows) for v in observed], axis=1).astype(np.int64)
    return Spec(names, cards, parents, cpts, target, observed, states)


# --- engines: each returns (setup, per-row function or batch function) ---------------------------

def numpy_behavior(spec):
    """Naive Bayes in numpy: a per-query product, and batched in log space (what a competent user
    writes: one matrix product with the log-CPT, then a stable softmax)."""
    prior = spec.cpts[0]
    cols = np.stack([c.T for c in spec.cpts[1:]])  # (8, 2, 3): cols[i, s] = P(S_i = s | B)
    idx = np.arange(cols.shape[0])

    def call(row):
        p = prior * np.prod(cols[idx, row], axis=0)
        return p / p.sum()

    cards = [spec.cards[v] for v in spec.observed]
    offsets = np.concatenate([[0], np.cumsum(cards)[:-1]]).astype(np.int64)
    log_cpt = np.concatenate([np.log(spec.cpts[v]).T for v in spec.observed])  # (sum cards, |B|)
    log_prior = np.log(prior)

    def softmax(logp):
        logp -= logp.max(axis=1, keepdims=True)
        np.exp(logp, out=logp)
        logp /= logp.sum(axis=1, keepdims=True)
        return logp

    def one_hot(states):
        onehot = np.zeros((len(states), log_cpt.shape[0]))
        np.put_along_axis(onehot, states + offsets, 1.0, axis=1)
        return softmax(onehot @ log_cpt + log_prior)

    batched = {"numpy, batched (one-hot @ log-CPT)": one_hot}
    if all(c == 2 for c in cards):
        # Binary sensors: log P(s | B) = log P(0 | B) + s (log P(1 | B) - log P(0 | B)).
        log_ratio = log_cpt[1::2] - log_cpt[0::2]
        base = log_cpt[0::2].sum(axis=0) + log_prior

        def binary(states):
            return softmax(states.astype(np.float64) @ log_ratio + base)

        batched["numpy, batched (binary: states @ log-ratio)"] = binary
    return call, batched


def numpy_polytree(spec, batch_rows):
    n = len(spec.cards)
    obs_pos = {v: j for j, v in enumerate(spec.observed)}
    eyes = [np.eye(c) for c in spec.cards]

    def operands(evidence):
        ops = []
        for v in range(n):
            ops += [spec.cpts[v], spec.parents[v] + [v]]
        for v, e in evidence:
            ops += [e, [n, v] if e.ndim == 2 else [v]]
        return ops

    row0 = [(v, eyes[v][0]) for v in spec.observed]
    call_path = np.einsum_path(*operands(row0), [spec.target], optimize="greedy")[0]
    rows0 = [(v, eyes[v][np.zeros(batch_rows, dtype=int)]) for v in spec.observed]
    batch_path = np.einsum_path(*operands(rows0), [n, spec.target], optimize="greedy")[0]

    def call(row):
        p = np.einsum(*operands([(v, eyes[v][row[obs_pos[v]]]) for v in spec.observed]),
                      [spec.target], optimize=call_path)
        return p / p.sum()

    def batch(states):
        ev = [(v, eyes[v][states[:, obs_pos[v]]]) for v in spec.observed]
        path = batch_path if len(states) == batch_rows else "greedy"
        p = np.einsum(*operands(ev), [n, spec.target], optimize=path)
        return p / p.sum(axis=1, keepdims=True)

    return call, {"numpy, batched (einsum)": batch}


def pgmpy_engines(spec):
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            from pgmpy.factors.discrete import TabularCPD
            from pgmpy.inference import BeliefPropagation, VariableElimination
            try:
                from pgmpy.models import DiscreteBayesianNetwork as Model
            except ImportError:
                from pgmpy.models import BayesianNetwork as Model
    except Exception as e:  # noqa: BLE001 - any import failure means "not available"
        return None, f"pgmpy not importable ({type(e).__name__}: {e})"
    import logging
    logging.getLogger("pgmpy").setLevel(logging.ERROR)
    model = Model([(spec.names[p], spec.names[v]) for v in range(len(spec.cards)) for p in spec.parents[v]])
    for v, name in enumerate(spec.names):
        ps = spec.parents[v]
        # pgmpy: values[state, parent configuration], last evidence variable fastest (C order).
        values = spec.cpts[v].reshape(-1, spec.cards[v]).T
        model.add_cpds(TabularCPD(name, spec.cards[v], values,
                                  evidence=[spec.names[p] for p in ps] or None,
                                  evidence_card=[spec.cards[p] for p in ps] or None))
    model.check_model()
    target = spec.names[spec.target]
    engines = {}
    for label, cls in [("pgmpy BeliefPropagation", BeliefPropagation), ("pgmpy VariableElimination", VariableElimination)]:
        inference = cls(model)

        def call(row, inference=inference):
            evidence = {spec.names[v]: int(s) for v, s in zip(spec.observed, row)}
            return inference.query([target], evidence=evidence, show_progress=False).values

        engines[label] = call
    return engines, None


def agrum_engine(spec, engine="LazyPropagation"):
    try:
        try:
            import pyagrum as gum
        except ImportError:
            import pyAgrum as gum
    except Exception as e:  # noqa: BLE001
        return None, f"pyAgrum not importable ({type(e).__name__}: {e})"
    bn = gum.BayesNet("bench")
    for name, card in zip(spec.names, spec.cards):
        bn.add(gum.LabelizedVariable(name, name, card))
    for v, ps in enumerate(spec.parents):
        for p in ps:
            bn.addArc(spec.names[p], spec.names[v])
    for v, name in enumerate(spec.names):
        # pyAgrum's array axes are its variable sequence reversed; ours are (parents..., self).
        table = bn.cpt(name)
        axes = [spec.names[p] for p in spec.parents[v]] + [name]
        table[:] = np.ascontiguousarray(np.transpose(spec.cpts[v], [axes.index(a) for a in reversed(table.names)]))
    # Built once; the query variable is the only target; hard evidence on every observed variable,
    # changed only where the state differs from the previous query.
    ie = getattr(gum, engine)(bn)
    target = bn.idFromName(spec.names[spec.target])
    ie.addTarget(target)
    observed = [bn.idFromName(spec.names[v]) for v in spec.observed]
    for node in observed:
        ie.addEvidence(node, 0)
    last = [0] * len(observed)

    def call(row):
        for k, s in enumerate(row):
            s = int(s)
            if s != last[k]:
                ie.chgEvidence(observed[k], s)
                last[k] = s
        ie.makeInference()
        return ie.posterior(target).toarray()
    return call, None


# --- timing --------------------------------------------------------------------------------------

def time_rows(call, states):
    start = time.perf_counter()
    for row in states:
        call(row)
    return (time.perf_counter() - start) / len(states) * 1e6


def time_batch(batch, states):
    start = time.perf_counter()
    batch(states)
    return (time.perf_counter() - start) / len(states) * 1e6


def check(label, answers, reference, notes):
    err = float(np.max(np.abs(np.asarray(answers, dtype=float) - reference)))
    if not err <= TOLERANCE:
        raise SystemExit(f"answers differ: {label} vs ours, max |diff| = {err:.3g} (> {TOLERANCE})")
    notes.append(f"{label}: answers equal to ours on {len(reference)} rows (max |diff| {err:.1e})")
    return err


def batch_label(label, rows):
    return f"{label}, {rows:,} rows"


AGRUM_NOTE = "engine built once, target the query variable only, evidence changed only where it differs"


def bench_network(title, spec, cfg, prefix):
    """Returns rows: dicts with engine, us (median), ratio (median of per-block ratios), vs, note."""
    c = lambda key: cfg[(prefix + key) if (prefix + key) in cfg else key]  # noqa: E731
    net = spec.ours()
    names = [spec.names[v] for v in spec.observed]
    target = spec.names[spec.target]
    query = net.query(target, names)
    states = spec.states
    reference = query(states[:CHECK_ROWS])
    notes, skipped = [], []
    sizes = list(c("batch_sizes"))

    np_call, np_batched = numpy_behavior(spec) if prefix == "" else numpy_polytree(spec, max(sizes))
    check("numpy per query", [np_call(r) for r in states[:CHECK_ROWS]], reference, notes)
    for label, batch in np_batched.items():
        check(label, batch(states[:CHECK_ROWS]), reference, notes)
    # The C++ per-query API: same answers as the query object (it sets evidence, then belief).
    for r in range(CHECK_ROWS):
        for name, s in zip(names, states[r]):
            net.set_evidence(name, int(s))
        check_row = net.belief(target)
        if np.max(np.abs(check_row - reference[r])) > 1e-12:
            raise SystemExit("answers differ: C++ per-query API vs batch")
    net.clear_evidence()

    per_call = {
        "ours, Python call": lambda r: query(r),
        "numpy, per query": np_call,
    }
    pg, why = pgmpy_engines(spec)
    if pg is None:
        skipped.append(why)
    else:
        for label, call in pg.items():
            check(label, [call(r) for r in states[:CHECK_ROWS]], reference, notes)
            per_call[label] = call
    ag, why = agrum_engine(spec)
    if ag is None:
        skipped.append(why)
    else:
        check("pyAgrum LazyPropagation", [ag(r) for r in states[:CHECK_ROWS]], reference, notes)
        per_call["pyAgrum LazyPropagation"] = ag

    rows_for = {"ours, Python call": c("call_rows"), "numpy, per query": c("numpy_call_rows"),
                "pgmpy BeliefPropagation": c("pgmpy_rows"), "pgmpy VariableElimination": c("pgmpy_rows"),
                "pyAgrum LazyPropagation": c("agrum_rows")}
    # Batched: ours and every numpy form on the same rows, at every size.
    big = np.ascontiguousarray(np.resize(states, (max(sizes), states.shape[1])))
    batched, ref_of = {}, {"ours, C++": "ours, C++"}
    for n in sizes:
        ours_label = batch_label("ours, Python batch", n)
        batched[ours_label] = (query, big[:n])
        ref_of[ours_label] = ours_label
        for label, batch in np_batched.items():
            batched[batch_label(label, n)] = (batch, big[:n])
            ref_of[batch_label(label, n)] = ours_label
    for label in per_call:
        ref_of[label] = "ours, Python call"
    cpp_rows = states[:c("cpp_rows")]
    timed = [("ours, C++", lambda: _bench.time_single_queries(net, target, names, cpp_rows, c("cpp_repeats")) / 1e3)]
    timed += [(label, lambda call=call, rows=states[:rows_for[label]]: time_rows(call, rows)) for label, call in per_call.items()]
    timed += [(label, lambda fn=fn, rows=rows: time_batch(fn, rows)) for label, (fn, rows) in batched.items()]
    samples = {label: [] for label, _ in timed}
    for block in range(cfg["blocks"]):
        for label, measure in (timed if block % 2 == 0 else reversed(timed)):
            samples[label].append(measure())

    table = []
    for label, ts in samples.items():
        ref = samples[ref_of[label]]
        ratios = [t / r for t, r in zip(ts, ref)]
        note = AGRUM_NOTE if label.startswith("pyAgrum") else ""
        table.append(dict(network=title, engine=label, us=float(np.median(ts)), us_min=float(np.min(ts)),
                          us_max=float(np.max(ts)), ratio=float(np.median(ratios)), vs=ref_of[label], note=note))
    return table, notes, skipped


def bench_call_overhead(spec, cfg):
    """Python call overhead of the per-tick learner calls (issue 18's goal: <= 0.3 us per call for
    PolicyLearner.posterior and act), beside a BeliefQuery call on the same network shape. Rows are
    prebuilt 1-D arrays (what World.states() hands over), so a figure holds the call and not the
    row indexing; int64 (World.states()'s dtype) and int32 inputs."""
    learner = ra.PolicyLearner(3, [2] * (len(spec.cards) - 1))
    rng = np.random.default_rng(7)
    teach = spec.states[: max(CHECK_ROWS, 50)]
    for r in teach:
        learner.observe(r, int(rng.integers(3)))
    query = spec.ours().query(spec.names[spec.target], [spec.names[v] for v in spec.observed])
    n = cfg["call_rows"]
    rows64 = [np.ascontiguousarray(r) for r in spec.states[:n]]
    rows32 = [r.astype(np.int32) for r in rows64]
    for r64, r32 in zip(rows64[:CHECK_ROWS], rows32[:CHECK_ROWS]):
        if not (np.array_equal(learner.posterior(r64), learner.posterior(r32))
                and learner.act(r64) == learner.act(r32) == int(np.argmax(learner.posterior(r64)))):
            raise SystemExit("PolicyLearner: int32 and int64 states answer differently")
    timed = [("BeliefQuery call (ours, int64 states)", query, rows64),
             ("PolicyLearner.posterior, int64 states", learner.posterior, rows64),
             ("PolicyLearner.posterior, int32 states", learner.posterior, rows32),
             ("PolicyLearner.act, int64 states", learner.act, rows64),
             ("PolicyLearner.act, int32 states", learner.act, rows32)]
    samples = {label: [] for label, _, _ in timed}
    for block in range(cfg["blocks"]):
        for label, fn, rows in (timed if block % 2 == 0 else reversed(timed)):
            start = time.perf_counter()
            for r in rows:
                fn(r)
            samples[label].append((time.perf_counter() - start) / len(rows) * 1e6)
    ref = samples[timed[0][0]]
    table = []
    for label, ts in samples.items():
        table.append(dict(network="Python call overhead (3 behaviors x 8 binary sensors)", engine=label,
                          us=float(np.median(ts)), us_min=float(np.min(ts)), us_max=float(np.max(ts)),
                          ratio=float(np.median([t / r for t, r in zip(ts, ref)])), vs=timed[0][0],
                          note="per call on prebuilt 1-D rows"))
    return table


BEHAVIOR_COUNTS = (2, 3, 4, 8, 16)
PER_M_TITLE = "batched naive Bayes per behavior count m (8 binary sensors)"


def bench_behavior_counts(cfg, rng):
    """Issue 18's batch goal: per-row cost linear in m with the m <= 4 constant. B (m behaviors) ->
    8 binary sensors, every sensor observed, the same rows for every m. Per m: belief_batch in a C++
    loop (_bench.time_batch_rows) and the Python batch call, ns per row; the reported ratio is per
    row *per behavior* against m = 4 ((t_m / m) / (t_4 / 4)), taken pair by pair inside each block
    (every m once per block, the order reversed every other block). Each m's answers are checked
    against numpy's log-space batch (one-hot @ log-CPT, a separate computation) before timing."""
    n = cfg["per_m_rows"]
    states = rng.integers(0, 2, size=(n, 8)).astype(np.int64)
    cases = {}
    for m in BEHAVIOR_COUNTS:
        spec = behavior_spec(rng, n, m=m, states=states)
        net = spec.ours()
        names = [spec.names[v] for v in spec.observed]
        query = net.query("B", names)
        _, np_batched = numpy_behavior(spec)
        expected = np_batched["numpy, batched (one-hot @ log-CPT)"](states[:1000])
        err = float(np.max(np.abs(query(states[:1000]) - expected)))
        if not err <= TOLERANCE:
            raise SystemExit(f"answers differ: batch at m = {m} vs numpy, max |diff| = {err:.3g}")
        cases[m] = (net, names, query, err)
    timed = []
    for m, (net, names, query, _) in cases.items():
        timed.append((("C++", m), lambda net=net, names=names: _bench.time_batch_rows(net, "B", names, states, cfg["per_m_repeats"])))
        timed.append((("Python", m), lambda query=query: time_batch(query, states) * 1e3))
    samples = {key: [] for key, _ in timed}
    for block in range(cfg["blocks"]):
        for key, measure in (timed if block % 2 == 0 else reversed(timed)):
            samples[key].append(measure())
    table = []
    for (side, m), ts in samples.items():
        ref = samples[(side, 4)]
        per_behavior = [(t / m) / (r / 4) for t, r in zip(ts, ref)]
        us = [t / 1e3 for t in ts]
        engine = f"{side} batch, m = {m}"
        table.append(dict(network=PER_M_TITLE, engine=engine, us=float(np.median(us)), us_min=float(np.min(us)),
                          us_max=float(np.max(us)), ratio=float(np.median(per_behavior)),
                          vs=f"{side} batch, m = 4, per row per behavior",
                          note=f"{np.median(ts) / m:.2f} ns per row per behavior; {n:,} rows; "
                               f"answers equal numpy's log-space batch (max |diff| {cases[m][3]:.1e})"))
    return table


SCALING_TITLE = "large random polytrees (cards 2-4, <= 3 parents, 16 observed)"
AGRUM_SCALE_TITLE = "large random polytree (16 observed) against pyAgrum"
SCALING_OBSERVED = 16


def median_row(network, engine, values, ratios, vs, unit, note=""):
    return dict(network=network, engine=engine, us=float(np.median(values)), us_min=float(np.min(values)),
                us_max=float(np.max(values)), ratio=float(np.median(ratios)), vs=vs, unit=unit, note=note)


def bench_scaling(cfg, rng):
    """Issue 18's large polytrees. Per n (random polytrees from polytree_spec: cards 2-4, at most 3
    parents, 16 observed variables, a non-root target): in every block, built once in C++ from the
    same plain data (build and compile, ns per variable), then the per-query API (set_evidence on
    the 16 observed, belief), the batch (belief_batch) and a full pass (every variable's evidence
    changed, then belief), each a C++ loop, ns per query per variable. Ratios pair by pair inside a
    block: the per-query API against the batch (same rows), and every per-variable cost against
    the smallest n's."""
    sizes, build_only = list(cfg["scale_sizes"]), list(cfg["scale_build_only"])
    specs = {n: polytree_spec(rng, cfg["scale_rows"], n=n, observed=SCALING_OBSERVED) for n in sizes + build_only}
    nets, plain = {}, {}
    for n, spec in specs.items():
        plain[n] = (spec.cards, spec.parents, [np.ascontiguousarray(c, dtype=float).ravel() for c in spec.cpts])
        if n in sizes:
            net = spec.ours()
            names = [spec.names[v] for v in spec.observed]
            target = spec.names[spec.target]
            query = net.query(target, names)
            batch = query(spec.states)
            single = []
            for r in range(CHECK_ROWS):
                for name, st in zip(names, spec.states[r]):
                    net.set_evidence(name, int(st))
                single.append(np.array(net.belief(target)))
            net.clear_evidence()
            if not np.max(np.abs(np.array(single) - batch[:CHECK_ROWS])) <= 1e-12:
                raise SystemExit(f"answers differ at n = {n}: per-query API vs batch")
            nets[n] = (net, target, names, spec.states)
    samples = {}

    def add(key, value):
        samples.setdefault(key, []).append(value)

    kinds = [(n, kind) for n in sizes + build_only for kind in ("build", "queries")]
    for block in range(cfg["blocks"]):
        for n, kind in (kinds if block % 2 == 0 else reversed(kinds)):
            if kind == "build":
                build, compile_ = _bench.time_network_build(*plain[n], 1)
                add(("build", n), build)
                add(("compile", n), compile_)
            elif n in nets:
                net, target, names, states = nets[n]
                reps = cfg["scale_repeats"]
                add(("single", n), _bench.time_single_queries(net, target, names, states, reps) / n)
                add(("batch", n), _bench.time_batch_rows(net, target, names, states, reps) / n)
                add(("full", n), _bench.time_full_passes(net, target, reps) / n)
    labels = {"build": "build (add_variable, add_edge, set_cpt) per variable",
              "compile": "compile per variable",
              "single": "ours per-query API (C++) per variable",
              "batch": "ours batch (C++) per row per variable",
              "full": "full pass (every evidence changed) per variable"}
    table = []
    base = min(sizes)
    for (kind, n), ts in samples.items():
        engine = f"{labels[kind]}, n = {n:,}"
        if kind == "single":
            ratios, vs = [t / b for t, b in zip(ts, samples[("batch", n)])], f"ours batch (C++), n = {n:,}"
        else:
            ratios, vs = [t / b for t, b in zip(ts, samples[(kind, base)])], f"the same at n = {base:,}"
        note = f"{np.median(ts) * n / 1e3:.3g} µs per query" if kind in ("single", "batch", "full") else ""
        table.append(median_row(SCALING_TITLE, engine, ts, ratios, vs, "ns", note))
    return table


def bench_scaling_agrum(cfg, rng):
    """Ours against pyAgrum on one random polytree of 10,000 variables (16 observed; fewer in --quick), every engine on
    the same rows: ours per query from Python (a BeliefQuery call) and in C++ (the per-query API),
    pyAgrum's LazyPropagation and ShaferShenoyInference as a competent user runs them (built once,
    the target its only target, evidence changed only where it differs). Ratios against ours from
    Python, pair by pair inside each block. Returns (rows, skipped)."""
    n = cfg["scale_agrum_n"]
    spec = polytree_spec(rng, cfg["scale_agrum_rows"], n=n, observed=SCALING_OBSERVED)
    net = spec.ours()
    names = [spec.names[v] for v in spec.observed]
    target = spec.names[spec.target]
    query = net.query(target, names)
    reference = query(spec.states[:CHECK_ROWS])
    notes, skipped = [], []
    timed = [("ours, Python call", lambda: time_rows(query, spec.states)),
             ("ours per-query API (C++)", lambda: _bench.time_single_queries(net, target, names, spec.states, cfg["scale_repeats"]) / 1e3)]
    for engine in ("LazyPropagation", "ShaferShenoyInference"):
        call, why = agrum_engine(spec, engine)
        if call is None:
            skipped.append(why)
            break
        check(f"pyAgrum {engine}", [call(r) for r in spec.states[:CHECK_ROWS]], reference, notes)
        timed.append((f"pyAgrum {engine}", lambda call=call: time_rows(call, spec.states)))
    samples = {label: [] for label, _ in timed}
    for block in range(cfg["blocks"]):
        for label, measure in (timed if block % 2 == 0 else reversed(timed)):
            samples[label].append(measure())
    ref = samples["ours, Python call"]
    table = []
    for label, ts in samples.items():
        note = AGRUM_NOTE if label.startswith("pyAgrum") else ""
        table.append(median_row(AGRUM_SCALE_TITLE, f"{label}, n = {n:,}", ts, [t / r for t, r in zip(ts, ref)],
                                f"ours, Python call, n = {n:,}", "us", note))
    return table, [f"{AGRUM_SCALE_TITLE}: {x}" for x in notes], skipped


def print_table(table):
    print("| network | engine | median µs/query | ratio to ours (pair by pair) | ours = |")
    print("|---|---|---:|---:|---|")
    for row in table:
        unit = "" if row.get("unit", "us") == "us" else " " + row["unit"]
        print(f"| {row['network']} | {row['engine']} | {row['us']:.4g}{unit} | {row['ratio']:.3g}× | {row['vs']} |")


# The targets: (network, engine or engine prefix, "us" or "ratio", bound, "<=" or ">="). A
# prefix applies to every batch size ("ours, Python batch" -> "ours, Python batch, 20,000 rows", ...)
# and every n ("ours per-query API (C++) per variable" -> "..., n = 250", ...).
TARGETS = [
    ("behavior (3 x 8 binary)", "ours, C++", "us", 0.1, "<="),
    ("behavior (3 x 8 binary)", "ours, Python call", "us", 1.0, "<="),
    ("behavior (3 x 8 binary)", "pyAgrum LazyPropagation", "ratio", 100.0, ">="),
    ("behavior (3 x 8 binary)", "ours, Python batch", "us", 0.05, "<="),
    ("behavior (3 x 8 binary)", "numpy, batched (one-hot @ log-CPT)", "ratio", 5.0, ">="),
    ("20-node polytree", "ours, C++", "us", 10.0, "<="),
    (SCALING_TITLE, "ours per-query API (C++) per variable", "ratio", 1.5, "<="),
    (SCALING_TITLE, "build (add_variable, add_edge, set_cpt) per variable, n = 16,000", "ratio", 1.5, "<="),
    (SCALING_TITLE, "full pass (every evidence changed) per variable, n = 16,000", "ratio", 1.5, "<="),
    (AGRUM_SCALE_TITLE, "pyAgrum LazyPropagation, n = 10,000", "ratio", 20.0, ">="),
    (AGRUM_SCALE_TITLE, "pyAgrum ShaferShenoyInference, n = 10,000", "ratio", 20.0, ">="),
    (PER_M_TITLE, "C++ batch, m = 8", "ratio", 1.0, "<="),
    (PER_M_TITLE, "C++ batch, m = 16", "ratio", 1.0, "<="),
    ("Python call overhead (3 behaviors x 8 binary sensors)", "PolicyLearner.posterior", "us", 0.3, "<="),
    ("Python call overhead (3 behaviors x 8 binary sensors)", "PolicyLearner.act", "us", 0.3, "<="),
]


def target_of(network, engine):
    for t_network, prefix, key, bound, op in TARGETS:
        if network == t_network and (engine == prefix or engine.startswith(prefix + ", ")):
            return key, bound, op
    return None


def print_targets(table):
    for network, engine, key, bound, op in TARGETS:
        rows = [r for r in table if r["network"] == network and target_of(network, r["engine"]) == (key, bound, op)
                and r["engine"].startswith(engine)]
        if not rows:
            print(f"- target {network} / {engine} {key} {op} {bound}: not measured (engine skipped)")
        for row in rows:
            ok = row[key] <= bound if op == "<=" else row[key] >= bound
            unit = row.get("unit", "µs") if key == "us" else ("× m = 4 per row per behavior" if network == PER_M_TITLE
                                                               else "×" if network == SCALING_TITLE else "× ours")
            print(f"- target {network} / {row['engine']}: {row[key]:.4g} {unit} {op} {bound}: {'met' if ok else 'MISSED'}")


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="tiny repetition counts (for the test)")
    parser.add_argument("--json", help="also write the results to this file")
    args = parser.parse_args(argv)
    cfg = QUICK if args.quick else FULL
    rng = np.random.default_rng(20261214)
    behavior = behavior_spec(rng, max(cfg["call_rows"], cfg["cpp_rows"], cfg["numpy_call_rows"], cfg["agrum_rows"],
                                      cfg["pgmpy_rows"], CHECK_ROWS))
    poly = polytree_spec(rng, max(cfg["poly_call_rows"], cfg["poly_numpy_call_rows"], cfg["poly_agrum_rows"],
                                  cfg["poly_pgmpy_rows"], CHECK_ROWS))
    results = {"mode": "quick" if args.quick else "full", "table": [], "notes": [], "skipped": []}
    blas, blas_note = one_blas_thread()
    with blas:
        for title, spec, prefix in [("behavior (3 x 8 binary)", behavior, ""), ("20-node polytree", poly, "poly_")]:
            table, notes, skipped = bench_network(title, spec, cfg, prefix)
            results["table"] += table
            results["notes"] += [f"{title}: {n}" for n in notes]
            results["skipped"] += sorted(set(skipped) - set(results["skipped"]))
        results["table"] += bench_call_overhead(behavior, cfg)
        results["table"] += bench_behavior_counts(cfg, rng)
        results["table"] += bench_scaling(cfg, rng)
        table, notes, skipped = bench_scaling_agrum(cfg, rng)
        results["table"] += table
        results["notes"] += notes
        results["skipped"] += sorted(set(skipped) - set(results["skipped"]))
    results["notes"].append(f"numpy: {blas_note}")
    print(f"# belief network benchmark ({results['mode']} mode, {cfg['blocks']} blocks)")
    print_table(results["table"])
    for note in results["notes"]:
        print(f"- {note}")
    for why in results["skipped"]:
        print(f"- skipped rows: {why}")
    print_targets(results["table"])
    if args.json:
        write_rows(protocol_rows(results), Path(args.json))
    return results


def protocol_rows(results) -> list[dict]:
    """The bench/README.md protocol: one table per network; targets from TARGETS."""
    rows = []
    for r in results["table"]:
        target = target_of(r["network"], r["engine"])
        text = meets = None
        if target:
            key, bound, op = target
            unit = r.get("unit", "us") if key == "us" else ("x m = 4, per row per behavior" if r["network"] == PER_M_TITLE
                                                             else "x" if r["network"] == SCALING_TITLE else "x ours")
            text = f"{op} {bound:g} {unit}"
            meets = r[key] <= bound if op == "<=" else r[key] >= bound
        benchmark = r["network"] if r["network"].startswith("Python call") else f"belief network: {r['network']}"
        rows.append(row(benchmark, r["engine"], r.get("unit", "us"), [r["us_min"], r["us"], r["us_max"]],
                        ratio_to_ours=r["ratio"], target=text, meets_target=meets,
                        note="; ".join(filter(None, [r["note"], f"ratio against {r['vs']}"]))))
    for why in results["skipped"]:
        rows.append(row("belief network: skipped anchors", why, "us", [float("nan")], note="not importable"))
    return rows


if __name__ == "__main__":
    main()
    sys.exit(0)
