"""bench/run --quick runs every benchmark once with tiny repetition counts, so none rots. It checks
the protocol and that the answers agree, never a timing."""
import importlib.util
import json
import math
import os
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def quick_run(tmp_path_factory):
    missing = [m for m in ("river", "mpmath", "scipy", "matplotlib") if importlib.util.find_spec(m) is None]
    if missing:
        pytest.fail(f"the benchmarks need {missing}: install the extras with pip install .[test,plots,bench]")
    out = tmp_path_factory.mktemp("bench")
    env = dict(os.environ, PYTHON=sys.executable)
    done = subprocess.run([str(REPO / "bench" / "run"), "--quick", "--results", str(out / "results.md"),
                           "--json-dir", str(out)], cwd=REPO, env=env, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stdout + done.stderr
    rows = {p.stem: json.loads(p.read_text()) for p in out.glob("bench_*.json")}
    return out, rows


def by_benchmark(rows, prefix):
    return [r for r in rows if r["benchmark"].startswith(prefix)]


def test_every_module_wrote_protocol_rows(quick_run):
    out, rows = quick_run
    expected = {p.stem for p in (REPO / "bench").glob("bench_*.py")}
    assert set(rows) == expected
    for module, module_rows in rows.items():
        assert module_rows, module
        for r in module_rows:
            for key in ("median", "min", "max", "ratio_to_ours"):
                assert r[key] is None or (isinstance(r[key], float) and math.isfinite(r[key])), (module, r)
            if r["unit"] in ("ns", "us", "ms"):  # timings always exist
                assert r["median"] is not None and r["min"] <= r["median"] <= r["max"], r
            assert r["meets_target"] in (None, True, False) and (r["target"] is None) == (r["meets_target"] is None)


def test_results_md_has_a_table_per_benchmark(quick_run):
    out, rows = quick_run
    text = (out / "results.md").read_text()
    for section in ("## Machine", "## Versions", "CPU:", "numpy:", "scipy:", "river:", "mpmath:", "command:"):
        assert section in text
    for r in (r for module_rows in rows.values() for r in module_rows):
        assert f"### {r['benchmark']}" in text


def test_confidence_answers_agree(quick_run):
    rows = quick_run[1]["bench_confidence"]
    agreement = by_benchmark(rows, "agreement with scipy")[0]
    assert agreement["meets_target"] and agreement["max"] <= 1e-7
    accuracy = {r["implementation"]: r for r in by_benchmark(rows, "accuracy against mpmath")}
    assert accuracy["rapidadapt (closed form)"]["max"] <= 1e-12
    assert accuracy["scipy betainc difference, vectorized"]["max"] >= 0.5  # the subtraction lost every digit


def test_adaptation_rows_name_every_rule(quick_run):
    rows = quick_run[1]["bench_adaptation"]
    clean = by_benchmark(rows, "adaptation time after a switch, clean teacher")
    names = {r["implementation"].split(",")[0] for r in clean}
    assert {"significance", "KeepAll", "ADWIN-reset naive Bayes"} <= names
    assert any(n.startswith("Window(") for n in names) and any(n.startswith("Forgetting(") for n in names)
    ours = [r for r in clean if r["implementation"].startswith("significance")]
    assert all(r["max"] is not None for r in ours)  # adapted after every switch
    assert (quick_run[0] / "adaptation_vs_duration.png").stat().st_size > 0


def test_memory_stores_stay_bounded(quick_run):
    rows = quick_run[1]["bench_memory"]
    kept = {r["implementation"]: r["median"] for r in rows if "kept data" in r["implementation"]}
    assert kept["significance: kept data at the end"] < 1000 < kept["KeepAll: kept data at the end"]


def test_a_failed_module_says_why():
    import importlib
    import sys as _sys
    from pathlib import Path as _Path

    root = str(_Path(__file__).resolve().parents[2])
    if root not in _sys.path:
        _sys.path.insert(0, root)
    runner = importlib.import_module("bench.runner")
    error = ("exit status 1\nTraceback (most recent call last):\n  File \"bench/bench_network.py\", line 3\n"
             "ModuleNotFoundError: No module named 'pyAgrum'\n")
    assert runner.why_failed(error) == "exit status 1: ModuleNotFoundError: No module named 'pyAgrum'"
    assert runner.why_failed("timed out after 5 s") == "timed out after 5 s"


def test_quick_results_go_elsewhere():
    """bench/run --quick never overwrites the committed full bench/results.md (nor the full JSON)."""
    import importlib
    import sys as _sys

    if str(REPO) not in _sys.path:
        _sys.path.insert(0, str(REPO))
    runner = importlib.import_module("bench.runner")
    quick, full = runner.parse_args(["--quick"]), runner.parse_args([])
    assert full.results == REPO / "bench" / "results.md"
    assert quick.results != full.results and quick.json_dir != full.json_dir
    assert quick.results.parent.parent == REPO / "build"
    chosen = runner.parse_args(["--quick", "--results", "elsewhere.md", "--json-dir", "j"])
    assert chosen.results.name == "elsewhere.md" and chosen.json_dir.name == "j"


def test_profile_rows_explain_the_misses(quick_run):
    """bench_profile: the tick's parts, the confidence kernel's instruction budget, the polytree
    work model (ours never recomputes fewer messages than the fewest an exact pass needs)."""
    import shutil
    rows = quick_run[1]["bench_profile"]
    work = {r["implementation"]: r["median"] for r in by_benchmark(rows, "profile of a query on a large polytree") if "work" in r["benchmark"]}
    assert work["messages ours recomputes"] >= work["messages any exact incremental pass recomputes (paths changed -> target)"] > 0
    assert work["CPT entries those messages read, ours"] >= work["CPT entries, the fewest"] > 0
    if shutil.which("valgrind"):
        conf = {r["implementation"]: r["median"] for r in by_benchmark(rows, "profile of the confidence change")}
        per_eval = next(v for k, v in conf.items() if k.startswith("instructions per evaluation (m = 3)"))
        assert 50 < per_eval < 5000  # a real count of a real kernel, not a stub
    ticks = by_benchmark(rows, "profile of the full control tick")
    if ticks:  # perf works here
        parts = {r["implementation"]: r["median"] for r in ticks if r["unit"] == "%"}
        assert parts["the tick (ControlLoop::tick)"] == pytest.approx(100.0)
        assert all(0 < v <= 100.0 + 1e-9 for v in parts.values())


def test_idle_pacing_kernel_contract():
    """The realtime baseline paces the ticks it was asked for and refuses what it cannot do."""
    from rapidadapt import _bench
    late = _bench.time_idle_pacing(100.0, 0.2)
    assert late["ticks"] == 20 and late["max"] >= late["p99"] >= late["p50"] >= 0.0 and not late["realtime"]
    for bad, what in (((0.5, 1.0), "rate_hz"), ((20.0, 0.0), "seconds"), ((20.0, 1.0, -1.0), "spin_us"),
                      ((20.0, 1.0, 200.0, 100), "priority")):
        with pytest.raises(ValueError, match=what):
            _bench.time_idle_pacing(*bad)


def test_profile_work_model_against_brute_force():
    """message_work's fewest messages per query: an edge is needed exactly when cutting it separates
    the target from a changed variable (brute force over every edge, row by row)."""
    import sys as _sys
    import numpy as np
    _sys.path.insert(0, str(REPO / "bench"))
    import bench_network
    import bench_profile
    spec = bench_network.polytree_spec(np.random.default_rng(3), 12, n=30, observed=6)
    n = len(spec.cards)
    edges = [(p, v) for v in range(n) for p in spec.parents[v]]

    def reach(cut):
        adj = [[] for _ in range(n)]
        for e in edges:
            if e != cut:
                adj[e[0]].append(e[1])
                adj[e[1]].append(e[0])
        seen, todo = {spec.target}, [spec.target]
        while todo:
            for y in adj[todo.pop()]:
                if y not in seen:
                    seen.add(y)
                    todo.append(y)
        return seen

    cut_reach = {e: reach(e) for e in edges}
    total, last = 0, None
    for r in spec.states:
        changed = [v for k, v in enumerate(spec.observed) if last is None or r[k] != last[k]]
        last = r
        total += sum(1 for e in edges if any(v not in cut_reach[e] for v in changed))
    work = bench_profile.message_work(spec)
    assert work["fewest"] == pytest.approx(total / len(spec.states))
    assert work["ours"] >= work["fewest"]


def test_readme_bench_excerpt_is_computed_from_results():
    """Every figure of the README's performance excerpt is a cell of the committed
    bench/results.md: regenerating the block from it changes nothing."""
    import sys as _sys
    if str(REPO) not in _sys.path:
        _sys.path.insert(0, str(REPO))
    excerpt = importlib.import_module("bench.readme_excerpt")
    assert excerpt.update(REPO / "README.md", REPO / "bench" / "results.md", check=True), \
        "README's bench excerpt is stale: run python -m bench.readme_excerpt"


def test_readme_bench_excerpt_names_a_missing_row():
    import sys as _sys
    if str(REPO) not in _sys.path:
        _sys.path.insert(0, str(REPO))
    excerpt = importlib.import_module("bench.readme_excerpt")
    text = (REPO / "bench" / "results.md").read_text().replace("### world tick (8 ray casts", "### renamed (8 ray casts")
    with pytest.raises(KeyError, match="world tick"):
        excerpt.block(text)
