"""Issue 18: where the time goes in the goals bench/ misses, measured by profilers.

A miss is explained by a profile, not by a guess. Four measurements, each on the same work the
missed row times:

* the full control tick (rapidadapt-run, policy_dynamic and policy_static_thesis): `perf record`
  with call graphs (cpu-clock samples: this VM has no hardware counters), the inclusive share of
  the tick each part takes (physics and its Box2D phases, sensing, learning, inference, teacher),
  also as microseconds of the tick timed just before without the profiler;
* the confidence change on the vector path (real alpha in [1, 1e3], bench_confidence's <= 30 ns
  goal): the instructions one evaluation retires (valgrind's callgrind, counted inside the call
  the timed loop makes per row) against its time, so the goal becomes an instruction
  budget at the rate this CPU already retires them;
* the per-query cost on a large polytree (n = 10,000, 16 observed; bench_network's >= 20 x pyAgrum
  goal): the messages our schedule recomputes per query against the fewest any exact incremental
  pass must recompute (the edges joining the changed evidence to the target), and the CPT entries
  they read; with the time per query, ours and pyAgrum's, the ns per CPT entry the goal needs;
  and a perf profile of those queries by function;
* the per-variable costs that grow with n (build and full pass, n = 250 against 16,000): perf
  profiles at both sizes by function, as ns per variable, so the growth shows where it is.

Without perf (or where perf_event_paranoid forbids it) or valgrind the rows that need them are left
out and stderr says so; the work model rows need neither.
"""
from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from protocol import median, parse_args, row, write_rows  # noqa: E402

FULL = dict(tick_seconds=3000.0, tick_blocks=3, conf_rows=4000, conf_callgrind_reps=5, conf_blocks=7, conf_repeats=200,
            poly_n=10_000, poly_rows=400, poly_repeats=5, poly_blocks=5, agrum_rows=400,
            grow_sizes=(250, 16_000), grow_variables=4_000_000, perf_hz=10_000, tick_hz=5000, poly_perf_loops=200)
# Quick: 3000 s simulated at 2 kHz gives the run about 740 samples, about 90 % of them in the tick;
# at 300 s and 1 kHz it had about 60, and the tick's share swung from 44 to 70 % between runs.
QUICK = dict(tick_seconds=3000.0, tick_blocks=1, conf_rows=200, conf_callgrind_reps=1, conf_blocks=2, conf_repeats=5,
             poly_n=300, poly_rows=10, poly_repeats=1, poly_blocks=1, agrum_rows=10,
             grow_sizes=(250, 1000), grow_variables=4000, perf_hz=2000, tick_hz=2000, poly_perf_loops=5)
U = 0.5
CONF_TARGET_NS = 30.0  # bench_confidence's goal for alpha that are not small integers
AGRUM_RATIO = 20.0     # bench_network's goal at n = 10,000

# ------------------------------------------------------------------------------------------ tools


def perf_problem() -> str | None:
    """None when `perf record` works here, else why not."""
    if shutil.which("perf") is None:
        return "perf not found (Debian: linux-perf)"
    with tempfile.TemporaryDirectory() as tmp:
        done = subprocess.run(["perf", "record", "-q", "-o", str(Path(tmp) / "p.data"), "--", "true"],
                              capture_output=True, text=True)
    return None if done.returncode == 0 else f"perf record fails here: {done.stderr.strip()[:200]}"


LINE = re.compile(r"^\s*([\d.]+)%\s*\|(.*?)\s*\|\[(.)\]\s(.*)$")


def perf_samples(cmd: list[str], hz: int) -> list[tuple[float, str, str, str]]:
    """(share %, dso, '.' user or 'k' kernel, symbol) of cmd's cpu-clock samples, largest first."""
    with tempfile.TemporaryDirectory() as tmp:
        data = str(Path(tmp) / "perf.data")
        subprocess.run(["perf", "record", "-q", "-F", str(hz), "-o", data, "--", *cmd], check=True,
                       stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        out = subprocess.run(["perf", "report", "-i", data, "--no-children", "--sort", "dso,sym", "--stdio", "-q",
                              "-t", "|", "--percent-limit", "0"], check=True, capture_output=True, text=True).stdout
    found = []
    for line in out.splitlines():
        m = LINE.match(line)
        if m:
            found.append((float(m.group(1)), m.group(2).strip(), m.group(3), m.group(4).strip()))
    if not found:
        raise SystemExit(f"bench_profile: perf report gave no samples for {cmd}")
    return found


def grouped(samples, rules) -> dict[str, tuple[float, list[tuple[float, str]]]]:
    """Shares summed by the first rule (group, predicate(dso, kind, symbol)) that matches; each
    group with its three largest symbols."""
    groups: dict[str, list] = {name: [0.0, []] for name, _ in rules}
    for share, dso, kind, sym in samples:
        name = next(n for n, match in rules if match(dso, kind, sym))
        groups[name][0] += share
        groups[name][1].append((share, sym))
    return {n: (s, sorted(syms, reverse=True)[:3]) for n, (s, syms) in groups.items() if s > 0}


def short(sym: str) -> str:
    sym = re.sub(r"\(.*", "", sym)  # no argument lists
    return sym if len(sym) <= 60 else sym[:57] + "..."


def top_note(syms) -> str:
    return "largest: " + ", ".join(f"{short(s)} {p:.1f} %" for p, s in syms)


def worker_cmd(*args) -> list[str]:
    return [sys.executable, str(Path(__file__).resolve()), "--worker", *map(str, args)]


# -------------------------------------------------------------------------- 1. the control tick

def has(*words):
    return lambda dso, kind, sym: any(w in sym for w in words)


# Inclusive shares (a function with everything it calls) of the tick's parts, as perf's call graphs
# (DWARF unwinding: Debian's Box2D has no frame pointers) give them. "a › b": b is inside a.
TICK_PARTS = [
    ("the tick (ControlLoop::tick)", "rapidadapt::ControlLoop::tick"),
    ("physics (World::step: 3 Box2D Steps)", "rapidadapt::World::step"),
    ("physics › b2World::Solve (islands, contact solver, body and fixture sync)", "b2World::Solve"),
    ("physics › b2World::Solve › b2Body::SynchronizeFixtures (AABBs of the moved bodies)", "b2Body::SynchronizeFixtures"),
    ("physics › b2World::SolveTOI (time of impact)", "b2World::SolveTOI"),
    ("physics › b2ContactManager::Collide (narrow phase)", "b2ContactManager::Collide"),
    ("physics › b2ContactManager::FindNewContacts (broad phase)", "b2ContactManager::FindNewContacts"),
    ("sensing (World::sense_now: 8 ray casts)", "rapidadapt::World::sense_now"),
    ("learning (ControlLoop::observe: the demonstration)", "rapidadapt::ControlLoop::observe"),
    ("learning › EvidenceStore::offer (the keeping rule)", "rapidadapt::EvidenceStore::offer"),
    ("inference (StateLearner::posterior)", "rapidadapt::StateLearner::posterior"),
    ("inference › StateLearner::expand_tree_node (the tree's splits, grown as queries reach them)",
     "rapidadapt::StateLearner::expand_tree_node"),
    ("inference (PolicyLearner::posterior_unchecked)", "rapidadapt::PolicyLearner::posterior_unchecked"),
    ("teacher (Teacher::command)", "rapidadapt::Teacher::command"),
]
CHILDREN = re.compile(r"^\s*([\d.]+)%\s*\|\s*([\d.]+)%\s*\|\[(.)\]\s(.*)$")


def inclusive_shares(cmd: list[str], hz: int) -> dict[str, float]:
    """Symbol -> inclusive share (%) of cmd's cpu-clock samples, from DWARF call graphs."""
    with tempfile.TemporaryDirectory() as tmp:
        data = str(Path(tmp) / "perf.data")
        subprocess.run(["perf", "record", "-q", "-F", str(hz), "--call-graph", "dwarf,16384", "-o", data, "--", *cmd],
                       check=True, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        out = subprocess.run(["perf", "report", "-i", data, "--children", "--sort", "sym", "--stdio", "-q", "-t", "|",
                              "-g", "none", "--percent-limit", "0.1"], check=True, capture_output=True, text=True).stdout
    shares: dict[str, float] = {}
    for line in out.splitlines():
        m = CHILDREN.match(line)
        if m:
            sym = re.sub(r"\(.*", "", m.group(4).strip())
            shares[sym] = shares.get(sym, 0.0) + float(m.group(1))
    return shares


def executable() -> str:
    for c in (os.environ.get("RAPIDADAPT_RUN"), Path(sys.executable).parent / "rapidadapt-run",
              shutil.which("rapidadapt-run")):
        if c and Path(c).exists():
            return str(c)
    raise SystemExit("bench_profile: rapidadapt-run not found (set RAPIDADAPT_RUN)")


def tick_us(exe: str, scenario: str, seconds: float) -> float:
    proc = subprocess.run([exe, scenario, "--duration", str(seconds), "--json", "--no-progress"],
                          capture_output=True, text=True, check=True)
    return 1e6 / json.loads(proc.stdout)["ticks_per_s"]


def tick_rows(cfg) -> list[dict]:
    exe, rows = executable(), []
    for scenario in ("policy_dynamic", "policy_static_thesis"):
        us = [tick_us(exe, scenario, cfg["tick_seconds"]) for _ in range(cfg["tick_blocks"])]
        tick = median(us)
        shares = inclusive_shares([exe, scenario, "--duration", str(cfg["tick_seconds"]), "--no-progress"], cfg["tick_hz"])
        whole = shares.get(TICK_PARTS[0][1])
        if not whole:
            named = any(not sym.startswith("0x") for sym in shares if "rapidadapt" in sym)
            raise SystemExit(f"bench_profile: no samples in ControlLoop::tick for {scenario}" +
                             ("" if named else f" ({exe} shows no rapidadapt symbols: is it stripped? "
                                               "set RAPIDADAPT_RUN to an unstripped build)"))
        name = f"profile of the full control tick, {scenario}, rapidadapt-run (perf call graphs: share of the tick)"
        rows.append(row(name, "the tick, timed without the profiler", "us", us,
                        note=f"{cfg['tick_seconds']:g} s simulated; the tick is {whole:.0f} % of the run's samples"))
        for label, sym in TICK_PARTS:
            share = 100.0 * shares.get(sym, 0.0) / whole
            if share >= 0.5:
                rows.append(row(name, label, "%", [share], note=f"≈ {share / 100 * tick:.2f} µs of the tick"))
    return rows


# ----------------------------------------------------------------- 2. the confidence change


def conf_inputs(n: int):
    rng = np.random.default_rng(18)
    return rng.uniform(1.0, 1e3, (n, 3)), rng.integers(0, 3, n)


def worker_confidence(n: int, reps: int) -> None:
    from rapidadapt import _bench
    alpha, j = conf_inputs(n)
    _bench.time_confidence_change_ns(alpha, j, U, reps, "automatic")


def callgrind_instructions(n: int, reps: int) -> float:
    """Instructions retired per call of confidence_change_unchecked (what the evidence store calls
    once per offered datum, and the timing loop once per row), from callgrind with collection on
    inside that function only, over n * reps calls."""
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "cg.out"
        subprocess.run(["valgrind", "--tool=callgrind", f"--callgrind-out-file={out}",
                        "--toggle-collect=rapidadapt::confidence_change_unchecked*",
                        *worker_cmd("confidence", n, reps)], check=True, capture_output=True, text=True)
        text = out.read_text()
    m = re.search(r"^summary:\s+(\d+)", text, re.M) or re.search(r"^totals:\s+(\d+)", text, re.M)
    if not m or int(m.group(1)) == 0:
        raise SystemExit("bench_profile: callgrind counted no instructions in confidence_change_unchecked")
    return int(m.group(1)) / (n * reps)


def confidence_rows(cfg) -> list[dict]:
    from rapidadapt import _bench
    if shutil.which("valgrind") is None:
        print("bench_profile: valgrind not found (Debian: valgrind); the confidence rows are left out", file=sys.stderr)
        return []
    n = cfg["conf_rows"]
    per_eval = callgrind_instructions(n, cfg["conf_callgrind_reps"])
    alpha, j = conf_inputs(n)
    ns = [_bench.time_confidence_change_ns(alpha, j, U, cfg["conf_repeats"], "automatic")
          for _ in range(cfg["conf_blocks"])]
    rate = per_eval / median(ns)
    budget = CONF_TARGET_NS * rate
    ghz = nominal_ghz()
    ipc = f"; at the nominal {ghz:g} GHz, {rate / ghz:.2f} per cycle" if ghz else ""
    name = "profile of the confidence change, real alpha in [1, 1e3] (callgrind: instructions against time)"
    path = next((p for p in ("avx2", "baseline") if p in _bench.confidence_paths()), "log")
    return [
        row(name, f"instructions per evaluation (m = 3), {path} path", "instructions", [per_eval],
            note="inside confidence_change_unchecked (the call the timed loop makes per row), per call"),
        row(name, "time per evaluation, same rows, no profiler", "ns", ns),
        row(name, "instructions retired per ns", "1/ns", [rate], note=f"instructions / time{ipc}"),
        row(name, f"instructions per evaluation that <= {CONF_TARGET_NS:g} ns allows at this rate", "instructions",
            [budget], note=f"{100 * (1 - budget / per_eval):.0f} % fewer than the kernel retires now"),
    ]


def nominal_ghz() -> float | None:
    try:
        text = Path("/proc/cpuinfo").read_text()
    except OSError:
        return None
    m = re.search(r"model name.*@\s*([\d.]+)GHz", text) or None
    if m:
        return float(m.group(1))
    m = re.search(r"cpu MHz\s*:\s*([\d.]+)", text)
    return round(float(m.group(1)) / 1000.0, 2) if m else None


# ------------------------------------------------------------------- 3. large polytree queries

def polytree(n: int, rows: int):
    import bench_network
    return bench_network.polytree_spec(np.random.default_rng(n), rows, n=n, observed=bench_network.SCALING_OBSERVED)


def message_work(spec) -> dict[str, float]:
    """Per query (row after row, evidence changed only where it differs), the messages our schedule
    recomputes (belief_network.hpp: the upward path of each changed variable to its component's
    root, variable 0 here, then the downward path from the root to the target) against the fewest
    any exact incremental pass needs (the edges on the paths from the changed variables to the
    target), and the CPT entries each reads (the message on edge u -> x reads x's CPT)."""
    n = len(spec.cards)
    adj = [[] for _ in range(n)]
    child = {}
    for v, ps in enumerate(spec.parents):
        for p in ps:
            adj[v].append(p)
            adj[p].append(v)
            child[(min(v, p), max(v, p))] = v
    up = [-1] * n
    seen = [False] * n
    seen[0] = True
    order = [0]
    for x in order:
        for y in adj[x]:
            if not seen[y]:
                seen[y], up[y] = True, x
                order.append(y)
    entries = [int(np.prod([spec.cards[p] for p in spec.parents[v]] + [spec.cards[v]])) for v in range(n)]

    def path(a):
        out = set()
        while up[a] >= 0:
            out.add((min(a, up[a]), max(a, up[a])))
            a = up[a]
        return out

    to_target = path(spec.target)
    paths = {v: path(v) for v in spec.observed}
    totals = dict(ours=0, fewest=0, ours_entries=0, fewest_entries=0, changed=0)
    last = None
    for r in spec.states:
        changed = [v for k, v in enumerate(spec.observed) if last is None or r[k] != last[k]]
        last = r
        if not changed:
            continue
        up_edges = set().union(*(paths[v] for v in changed))
        ours = up_edges | to_target
        fewest = set().union(*(paths[v] ^ to_target for v in changed))
        totals["ours"] += len(ours)
        totals["fewest"] += len(fewest)
        totals["ours_entries"] += sum(entries[child[e]] for e in ours)
        totals["fewest_entries"] += sum(entries[child[e]] for e in fewest)
        totals["changed"] += len(changed)
    rows = len(spec.states)
    return {k: v / rows for k, v in totals.items()}


NETWORK_RULES = [
    ("messages: pi(x), the CPT times the parents' pi messages (compute_pi)", has("compute_pi")),
    ("messages: lambda to a parent (send_lambda)", has("send_lambda")),
    ("messages: CPT rows times lambda(x) (compute_row_weights)", has("compute_row_weights")),
    ("messages: pi to a child (send_pi)", has("send_pi")),
    ("messages: lambda(x), the children's product (compute_lambda)", has("compute_lambda")),
    ("schedule: stale paths, settle, evidence (update_upward, send_up, settle, set_evidence)",
     has("update_upward", "send_up", "send_down", "settle", "set_evidence", "changed", "write_evidence", "nested_parents")),
    ("the rest of the timed call (compile before the loop, the loop's own code)", lambda dso, kind, sym: "_bench" in dso and kind != "k"),
    ("Python start-up and the rest (not in the timed loop)", lambda dso, kind, sym: True),
]

BUILD_RULES = [
    ("kernel (page faults of fresh memory, start-up)", lambda dso, kind, sym: kind == "k"),
    ("name lookups (the name -> index hash table, string compares)", has("_Hashtable", "index", "unordered_map", "memcmp", "_Hash_bytes")),
    ("allocation (malloc, free)", has("malloc", "free", "_int_", "operator new", "operator delete", "memalign",
                                      "unlink_chunk", "consolidate")),
    ("add_edge (union-find, edge lists)", has("add_edge", "find_set")),
    ("set_cpt (shape check, copy)", has("set_cpt", "cpt_shape", "check_cpt")),
    ("add_variable", has("add_variable")),
    ("compile (schedule, buffers)", has("compile", "build_schedule", "allocate")),
    ("copies and fills", has("memmove", "memcpy", "memset", "_M_fill", "copy")),
    ("other in the timed build", lambda dso, kind, sym: "_bench" in dso or dso.startswith("libc") or dso.startswith("libstdc")),
    ("Python start-up and the rest (not in the timed loop)", lambda dso, kind, sym: True),
]


def worker_queries(n: int, rows: int, repeats: int, loops: int) -> None:
    from rapidadapt import _bench
    spec = polytree(n, rows)
    net = spec.ours()
    names = [spec.names[v] for v in spec.observed]
    per_query = [_bench.time_single_queries(net, spec.names[spec.target], names, spec.states, repeats)
                 for _ in range(loops)]
    print(json.dumps(per_query))


def worker_build(n: int, loops: int) -> None:
    from rapidadapt import _bench
    spec = polytree(n, 1)
    plain = (spec.cards, spec.parents, [np.ascontiguousarray(c, dtype=float).ravel() for c in spec.cpts])
    print(json.dumps(sum(_bench.time_network_build(*plain, loops))))  # one call: the lists convert once


def worker_full(n: int, loops: int) -> None:
    from rapidadapt import _bench
    spec = polytree(n, 1)
    net = spec.ours()
    print(json.dumps(_bench.time_full_passes(net, spec.names[spec.target], loops) / n))


def polytree_rows(cfg, perf_ok: bool) -> list[dict]:
    import bench_network
    from rapidadapt import _bench
    n = cfg["poly_n"]
    spec = polytree(n, cfg["poly_rows"])
    work = message_work(spec)
    net = spec.ours()
    names = [spec.names[v] for v in spec.observed]
    target = spec.names[spec.target]
    call, why = bench_network.agrum_engine(spec)
    ours, agrum = [], []
    for _ in range(cfg["poly_blocks"]):
        ours.append(_bench.time_single_queries(net, target, names, spec.states, cfg["poly_repeats"]))
        if call is not None:
            agrum.append(bench_network.time_rows(call, spec.states) * 1e3)
    name = f"profile of a query on a large polytree, n = {n:,}, 16 observed (work per query)"
    per_msg, per_entry = median(ours) / work["ours"], median(ours) / work["ours_entries"]
    rows = [
        row(name, "changed evidence variables per query", "variables", [work["changed"]]),
        row(name, "messages ours recomputes", "messages", [work["ours"]],
            note=f"{work['ours'] / work['fewest']:.3f} x the fewest; {per_msg:.1f} ns per message"),
        row(name, "messages any exact incremental pass recomputes (paths changed -> target)", "messages", [work["fewest"]]),
        row(name, "CPT entries those messages read, ours", "entries", [work["ours_entries"]],
            note=f"{per_entry:.2f} ns per entry"),
        row(name, "CPT entries, the fewest", "entries", [work["fewest_entries"]]),
        row(name, "ours per-query API (C++)", "ns", ours),
    ]
    if agrum:
        need = median(agrum) / AGRUM_RATIO
        rows += [
            row(name, "pyAgrum LazyPropagation from Python (as bench_network runs it)", "ns", agrum),
            row(name, f"ns per CPT entry the >= {AGRUM_RATIO:g} x pyAgrum goal allows, on the fewest messages", "ns",
                [need / work["fewest_entries"]],
                note=f"{need:,.0f} ns per query; ours {per_entry:.2f} ns per entry on its own messages"),
        ]
    else:
        print(f"bench_profile: {why}; the pyAgrum rows are left out", file=sys.stderr)
    if perf_ok:
        samples = perf_samples(worker_cmd("queries", n, cfg["poly_rows"], cfg["poly_repeats"], cfg["poly_perf_loops"]), cfg["perf_hz"])
        pname = f"profile of a query on a large polytree, n = {n:,}, 16 observed (perf: share of cpu-clock samples)"
        for group, (share, syms) in grouped(samples, NETWORK_RULES).items():
            rows.append(row(pname, group, "%", [share], note=top_note(syms)))
        rows += growth_rows(cfg)
    return rows


def growth_rows(cfg) -> list[dict]:
    """ns per variable by function at the smallest and largest n, build and full pass."""
    rows = []
    for kind, rules, worker in (("build (add_variable, add_edge, set_cpt) and compile", BUILD_RULES, "build"),
                                ("full pass (every evidence changed)", NETWORK_RULES, "full")):
        name = f"profile of the per-variable cost that grows with n, {kind} (perf, ns per variable)"
        for n in cfg["grow_sizes"]:
            loops = max(1, cfg["grow_variables"] // n)
            with tempfile.TemporaryDirectory() as tmp:
                out = Path(tmp) / "times.json"
                cmd = worker_cmd(worker, n, loops) + ["--out", str(out)]
                samples = perf_samples(cmd, cfg["perf_hz"])
                times = json.loads(out.read_text())
            per_var = float(times)
            groups = {g: v for g, v in grouped(samples, rules).items() if not g.startswith("Python")}
            timed = sum(share for share, _ in groups.values())
            for group, (share, syms) in groups.items():
                # The timed part's ns per variable, split by the shares of the timed code's groups.
                rows.append(row(name, f"{group}, n = {n:,}", "ns", [per_var * share / timed], note=top_note(syms)))
            what = "builds and compiles" if worker == "build" else "full passes"
            rows.append(row(name, f"total per variable, n = {n:,}", "ns", [per_var], note=f"mean of {loops} {what}"))
    return rows


# --------------------------------------------------------------------------------------- main

WORKERS = {"confidence": worker_confidence, "queries": worker_queries, "build": worker_build, "full": worker_full}


def run_worker(argv: list[str]) -> int:
    """`bench_profile.py --worker NAME ARGS... [--out FILE]`: the profiled process."""
    out = None
    if "--out" in argv:
        k = argv.index("--out")
        out, argv = argv[k + 1], argv[:k] + argv[k + 2:]
    name, args = argv[0], [int(a) for a in argv[1:]]
    if out is None:
        WORKERS[name](*args)
        return 0
    import contextlib
    import io
    buffer = io.StringIO()
    with contextlib.redirect_stdout(buffer):
        WORKERS[name](*args)
    Path(out).write_text(buffer.getvalue())
    return 0


def main() -> int:
    if len(sys.argv) > 1 and sys.argv[1] == "--worker":
        return run_worker(sys.argv[2:])
    args = parse_args(__doc__.splitlines()[0])
    cfg = QUICK if args.quick else FULL
    problem = perf_problem()
    if problem:
        print(f"bench_profile: {problem}; the perf profiles are left out", file=sys.stderr)
    rows = (tick_rows(cfg) if problem is None else []) + confidence_rows(cfg) + polytree_rows(cfg, problem is None)
    write_rows(rows, args.json)
    return 0


if __name__ == "__main__":
    sys.exit(main())
