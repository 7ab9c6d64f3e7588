#!/usr/bin/env python3
"""Belief-network query latency and batch throughput: rapidadapt against its anchors.

Networks (same for every engine, same evidence, answers checked equal before timing):
  behavior  the naive-Bayes behavior network of the thesis: B (3 behaviors) -> S1..S8 (binary),
            every sensor observed, query Bel(B).
  polytree  a 20-node random polytree (cardinalities 2-4, up to 3 parents, fixed seed), 8 variables
            observed, query Bel of a variable that is not the network's root: the C++ per-query
            API (set_evidence, belief) then runs both passes and makes every belief current; a
            query object (Python call and batch) runs one pass towards its target.
Engines: ours in C++ (per-query API, loop inside C++), ours from Python (one call per query, and one
batch call), plain numpy (per query and batched), pgmpy (BeliefPropagation, VariableElimination) and
pyAgrum (LazyPropagation) when importable.

Timing: B blocks; in every block each engine sweeps its rows once, engines interleaved, so the
ratios to ours are taken pair by pair inside a block. Reported: the median over blocks of µs per
query and of the per-block ratio to ours (per-query rows against ours per Python call, batched rows
against our batch, the C++ row against itself).

Usage: python3 bench/bench_network.py [--quick] [--json out.json]
"""
import argparse
import sys
import time
import warnings
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from protocol import row, write_rows  # noqa: E402

import rapidadapt as ra
from rapidadapt import _bench, _core

FULL = dict(blocks=7, cpp_rows=2000, cpp_repeats=50, call_rows=2000, batch_rows=100_000,
            numpy_call_rows=2000, numpy_batch_rows=100_000, pgmpy_rows=30, agrum_rows=500,
            poly_cpp_repeats=20, poly_call_rows=500, poly_batch_rows=5000, poly_numpy_call_rows=200,
            poly_numpy_batch_rows=2000, poly_pgmpy_rows=10, poly_agrum_rows=200)
QUICK = dict(blocks=2, cpp_rows=20, cpp_repeats=2, call_rows=20, batch_rows=200,
             numpy_call_rows=20, numpy_batch_rows=200, pgmpy_rows=2, agrum_rows=5,
             poly_cpp_repeats=2, poly_call_rows=10, poly_batch_rows=50, poly_numpy_call_rows=5,
             poly_numpy_batch_rows=20, poly_pgmpy_rows=2, poly_agrum_rows=5)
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


def behavior_spec(rng, rows):
    names = ["B"] + [f"S{i}" for i in range(1, 9)]
    cards = [3] + [2] * 8
    parents = [[]] + [[0]] * 8
    cpts = [random_rows(rng, (3,))] + [random_rows(rng, (3, 2)) for _ in range(8)]
    states = rng.integers(0, 2, size=(rows, 8)).astype(np.int64)
    return Spec(names, cards, parents, cpts, 0, list(range(1, 9)), states)


def polytree_spec(rng, rows, n=20):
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
    observed = sorted(int(v) for v in rng.choice(np.arange(1, n), size=8, replace=False))
    # Node 0 is our component root; query another unobserved node so both passes run.
    target = next(v for v in range(n - 1, 0, -1) if v not in observed)
    states = np.stack([rng.integers(0, cards[v], size=rows) for v in observed], axis=1).astype(np.int64)
    return Spec(names, cards, parents, cpts, target, observed, states)


# --- engines: each returns (setup, per-row function or batch function) ---------------------------

def numpy_behavior(spec):
    prior = spec.cpts[0]
    cols = np.stack([c.T for c in spec.cpts[1:]])  # (8, 2, 3): cols[i, s] = P(S_i = s | B)
    idx = np.arange(cols.shape[0])

    def call(row):
        p = prior * np.prod(cols[idx, row], axis=0)
        return p / p.sum()

    def batch(states):
        p = prior * np.prod(cols[idx, states], axis=1)
        return p / p.sum(axis=1, keepdims=True)

    return call, batch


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

    return call, batch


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


def agrum_engine(spec):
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
        ps = spec.parents[v]
        table = spec.cpts[v].reshape(-1, spec.cards[v])
        for r, config in enumerate(np.ndindex(*[spec.cards[p] for p in ps])):
            bn.cpt(name)[{spec.names[p]: int(s) for p, s in zip(ps, config)}] = table[r].tolist()
    ie = gum.LazyPropagation(bn)
    target = spec.names[spec.target]
    names = [spec.names[v] for v in spec.observed]

    def call(row):
        ie.setEvidence(dict(zip(names, (int(s) for s in row))))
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


def bench_network(title, spec, cfg, prefix):
    """Returns rows: dicts with engine, mode, us (median), ratio (median of per-block ratios)."""
    c = lambda key: cfg[(prefix + key) if (prefix + key) in cfg else key]  # noqa: E731
    net = spec.ours()
    names = [spec.names[v] for v in spec.observed]
    target = spec.names[spec.target]
    query = net.query(target, names)
    states = spec.states
    reference = query(states[:CHECK_ROWS])
    notes, skipped = [], []

    np_call, np_batch = numpy_behavior(spec) if prefix == "" else numpy_polytree(spec, c("numpy_batch_rows"))
    check("numpy per query", [np_call(r) for r in states[:CHECK_ROWS]], reference, notes)
    check("numpy batched", np_batch(states[:CHECK_ROWS]), reference, notes)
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
    batch_rows = {"ours, Python batch": c("batch_rows"), "numpy, batched": c("numpy_batch_rows")}
    big = np.resize(states, (max(batch_rows.values()), states.shape[1]))
    samples = {k: [] for k in ["ours, C++"] + list(per_call) + list(batch_rows)}
    cpp_rows = states[:c("cpp_rows")]
    for _ in range(cfg["blocks"]):
        samples["ours, C++"].append(_bench.time_single_queries(net, target, names, cpp_rows, c("cpp_repeats")) / 1e3)
        for label, call in per_call.items():
            samples[label].append(time_rows(call, states[:rows_for[label]]))
        samples["ours, Python batch"].append(time_batch(query, big[:batch_rows["ours, Python batch"]]))
        samples["numpy, batched"].append(time_batch(np_batch, big[:batch_rows["numpy, batched"]]))

    def ref_of(label):
        if label == "ours, C++":
            return "ours, C++"
        return "ours, Python batch" if label in batch_rows else "ours, Python call"

    table = []
    for label, ts in samples.items():
        ref = samples[ref_of(label)]
        ratios = [t / r for t, r in zip(ts, ref)]
        table.append(dict(network=title, engine=label, us=float(np.median(ts)), us_min=float(np.min(ts)),
                          us_max=float(np.max(ts)), ratio=float(np.median(ratios)), vs=ref_of(label)))
    return table, notes, skipped


def print_table(table):
    print("| network | engine | median µs/query | ratio to ours (pair by pair) | ours = |")
    print("|---|---|---:|---:|---|")
    for row in table:
        print(f"| {row['network']} | {row['engine']} | {row['us']:.4g} | {row['ratio']:.3g}× | {row['vs']} |")


# The targets: (network, engine, "us" or "ratio", bound, "<=" or ">=").
TARGETS = [
    ("behavior (3 x 8 binary)", "ours, C++", "us", 0.1, "<="),
    ("behavior (3 x 8 binary)", "ours, Python call", "us", 1.0, "<="),
    ("behavior (3 x 8 binary)", "pyAgrum LazyPropagation", "ratio", 100.0, ">="),
    ("behavior (3 x 8 binary)", "ours, Python batch", "us", 0.05, "<="),
    ("behavior (3 x 8 binary)", "numpy, batched", "ratio", 5.0, ">="),
    ("20-node polytree", "ours, C++", "us", 10.0, "<="),
]


def print_targets(table):
    found = {(row["network"], row["engine"]): row for row in table}
    for network, engine, key, bound, op in TARGETS:
        row = found.get((network, engine))
        if row is None:
            print(f"- target {network} / {engine} {key} {op} {bound}: not measured (engine skipped)")
            continue
        ok = row[key] <= bound if op == "<=" else row[key] >= bound
        unit = "µs" if key == "us" else "× ours"
        print(f"- target {network} / {engine}: {row[key]:.4g} {unit} {op} {bound}: {'met' if ok else 'MISSED'}")


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="tiny repetition counts (for the test)")
    parser.add_argument("--json", help="also write the results to this file")
    args = parser.parse_args(argv)
    cfg = QUICK if args.quick else FULL
    rng = np.random.default_rng(20261214)
    behavior = behavior_spec(rng, max(cfg["call_rows"], cfg["cpp_rows"], cfg["numpy_call_rows"], CHECK_ROWS))
    poly = polytree_spec(rng, max(cfg["poly_call_rows"], cfg["poly_numpy_call_rows"], CHECK_ROWS))
    results = {"mode": "quick" if args.quick else "full", "table": [], "notes": [], "skipped": []}
    for title, spec, prefix in [("behavior (3 x 8 binary)", behavior, ""), ("20-node polytree", poly, "poly_")]:
        table, notes, skipped = bench_network(title, spec, cfg, prefix)
        results["table"] += table
        results["notes"] += [f"{title}: {n}" for n in notes]
        results["skipped"] += sorted(set(skipped) - set(results["skipped"]))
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
    targets = {(n, e): (key, bound, op) for n, e, key, bound, op in TARGETS}
    rows = []
    for r in results["table"]:
        target = targets.get((r["network"], r["engine"]))
        text = meets = None
        if target:
            key, bound, op = target
            text = f"{op} {bound:g} {'us' if key == 'us' else 'x ours'}"
            meets = r[key] <= bound if op == "<=" else r[key] >= bound
        rows.append(row(f"belief network: {r['network']}", r["engine"], "us", [r["us_min"], r["us"], r["us_max"]],
                        ratio_to_ours=r["ratio"], target=text, meets_target=meets, note=f"ratio against {r['vs']}"))
    for why in results["skipped"]:
        rows.append(row("belief network: skipped anchors", why, "us", [float("nan")], note="not importable"))
    return rows


if __name__ == "__main__":
    main()
    sys.exit(0)
