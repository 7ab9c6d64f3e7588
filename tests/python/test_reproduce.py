"""`rapidadapt reproduce`: every target end to end, figures recomputed from the logs, the thesis'
claims on the default settings, determinism and bad input."""
import json
import math
import subprocess
import sys

import numpy as np
import pytest

import rapidadapt as ra
from rapidadapt import cli
from rapidadapt.experiments import plots, reproduce, runs


@pytest.fixture(scope="module")
def short_results(tmp_path_factory):
    out = tmp_path_factory.mktemp("reproduce")
    assert cli.main(["reproduce", "all", "--short", "--quiet", "--out", str(out)]) == 0
    return out


@pytest.mark.parametrize("name", list(reproduce.TARGETS))
def test_every_target_writes_data_plots_and_report(short_results, name):
    folder = short_results / name
    report = (folder / "report.md").read_text()
    assert report.startswith("# ") and "| " in report
    figures = json.loads((folder / "figures.json").read_text(), parse_constant=_no_constant)  # strict JSON
    assert figures["target"] == name and figures["short"] is True
    assert list(folder.glob("*.csv")), "no data written"
    for csv in folder.glob("*.csv"):
        assert "inf" not in csv.read_text().lower().replace("informative", ""), f"{csv.name}: 'never' must be an empty cell"
    pngs = list(folder.glob("*.png"))
    assert pngs, "no plot written"
    for line in report.splitlines():  # every row of a measure table says why ours differs
        if line.startswith("| ") and not line.startswith("| measure") and "---" not in line and line.count(" | ") == 3:
            assert line.rstrip(" |").split(" | ")[-1].strip(), f"empty 'why' cell: {line}"
    for png in pngs:
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 5000
    assert name in (short_results / "report.md").read_text()


def _no_constant(name):
    raise ValueError(f"not strict JSON: {name}")


def _adaptation_from_columns(prior: np.ndarray, begin: int, end: int, label: int) -> int:
    """design.md §9 by hand, independent of the library: the first tick from which the new behavior is
    the unique largest prior up to the period's end (a tie is not adaptation)."""
    def chosen(row):
        others = [p for k, p in enumerate(row) if k != label]
        return row[label] > max(others)
    for i in range(begin, end):
        if all(chosen(prior[t]) for t in range(i, end)):
            return i - begin + 1
    return -1


def test_reported_figures_are_recomputed_from_the_csv(short_results):
    folder = short_results / "preference-corridor"
    figures = json.loads((folder / "figures.json").read_text())
    spec = json.loads((folder / "corridor_scenario.json").read_text())
    log = runs.read_log_csv(folder / "corridor_log.csv")
    rate = spec["rate_hz"]
    prior = log["prior"]
    for k, (when, what) in enumerate(spec["teacher"]["schedule"][1:], start=1):
        begin = int(round(when * rate))
        nxt = spec["teacher"]["schedule"][k + 1][0] if k + 1 < len(spec["teacher"]["schedule"]) else spec["duration_s"]
        ticks = _adaptation_from_columns(prior, begin, int(round(nxt * rate)), runs.BEHAVIOR_NAMES.index(what))
        assert ticks > 0
        assert figures["adaptation_s"][k - 1] == pytest.approx(ticks / rate, abs=1e-12)
    again = runs.measure(spec, log)  # the library's measures on the CSV give the JSON's figures
    assert [s.adaptation_s for s in again] == figures["adaptation_s"]


def test_policy_figures_are_recomputed_from_the_csv(short_results):
    folder = short_results / "policy-static"
    figures = json.loads((folder / "figures.json").read_text())
    spec = json.loads((folder / "policy_static_scenario.json").read_text())
    again = runs.measure(spec, runs.read_log_csv(folder / "policy_static_log.csv"))
    assert [s.adaptation_s for s in again] == [s["adaptation_s"] for s in figures["switches"]]


@pytest.fixture(scope="module")
def full_results(tmp_path_factory):
    out = tmp_path_factory.mktemp("full")
    for name in ("preference-corridor", "no-significance", "policy-static"):
        reproduce.reproduce(name, out, seed=1)
    return out


def test_corridor_defaults_significance_adapts_after_every_switch(full_results):
    figures = json.loads((full_results / "preference-corridor" / "figures.json").read_text())
    assert len(figures["adaptation_s"]) == 2
    for adaptation, rapidness in zip(figures["adaptation_s"], figures["rapidness"]):
        assert 0 < adaptation <= 1.0
        assert rapidness >= 20  # the thesis' figure, at least
    assert figures["kept_at_end"] <= 40  # bounded stores


def test_corridor_defaults_keep_all_does_not_adapt_within_40_s(full_results):
    figures = json.loads((full_results / "no-significance" / "figures.json").read_text())
    for s in figures["switches"]:
        assert s["adaptation_s"] is None or s["adaptation_s"] > 40  # null: never (strict JSON)
    assert figures["p_left_40s_after"] < 0.5


def test_policy_static_the_robots_own_actions_follow_the_new_policy(full_results):
    figures = json.loads((full_results / "policy-static" / "figures.json").read_text())
    auto = figures["levels"]["learners"]["state"]["summary"]["autonomy"]
    assert min(auto["informative_ticks"]["per_seed"]) > 50  # the robot drove itself where the policies disagree
    assert min(auto["agreement"]["per_seed"]) >= 0.95       # on every seed, after the handover
    assert min(auto["within_1m"]["per_seed"]) >= 0.5        # approach: it stays at the box
    assert math.isfinite(figures["switches"][0]["adaptation_s"])
    own = figures["old_design"]["own_actions"]  # the old design, beside it
    assert own["informative_ticks"] > 0


def test_same_seed_same_files(tmp_path):
    for run in ("a", "b"):
        reproduce.reproduce("policy-dynamic", tmp_path / run, seed=3, short=True)
        reproduce.reproduce("preference-junction", tmp_path / run, seed=3, short=True)
    for name in ("policy-dynamic/policy_dynamic_log.csv", "policy-dynamic/figures.json",
                 "preference-junction/junction_log.csv"):
        assert (tmp_path / "a" / name).read_bytes() == (tmp_path / "b" / name).read_bytes()
    other = tmp_path / "c"
    reproduce.reproduce("policy-dynamic", other, seed=4, short=True)
    assert (other / "policy-dynamic/policy_dynamic_log.csv").read_bytes() != \
        (tmp_path / "a/policy-dynamic/policy_dynamic_log.csv").read_bytes()


def test_bad_input_gives_clear_errors(tmp_path, capsys):
    assert cli.main(["reproduce", "fig-9.9", "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert "unknown experiment 'fig-9.9'" in err and "preference_corridor" in err and "all" in err
    with pytest.raises(SystemExit) as e:
        cli.main(["reproduce", "table-3.1", "--seed", "-1"])
    assert e.value.code == 2
    assert "seed -1 is out of range" in capsys.readouterr().err
    blocker = tmp_path / "file"
    blocker.write_text("keep me")
    assert cli.main(["reproduce", "table-3.1", "--out", str(blocker)]) == 2
    assert "is a file" in capsys.readouterr().err
    assert blocker.read_text() == "keep me"


def test_main_job_without_arguments(tmp_path):
    done = subprocess.run([sys.executable, "-m", "rapidadapt"], cwd=tmp_path, capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert "preference-corridor: → left settle" in done.stdout and "rapidness by settle" in done.stdout
    assert (tmp_path / "results" / "preference-corridor" / "corridor_belief.png").is_file()


def test_a_replay_of_the_demonstrations_equals_a_run_in_the_world():
    """table-3.1 and the literal-rule rows replay the logged demonstrations through a fresh learner
    instead of running the world again: the preference learner sees only the label, so both agree."""
    spec = runs.scaled(reproduce.two_behaviors(reproduce.Context(None, seed=2), 60.0), 0.2)
    world = runs.run_spec(spec)
    for overrides in ({"theta": 1e-2}, {"u": 0.2}, {"criterion": "observed", "liveness": False}):
        again = runs.run_spec(runs.with_overrides(spec, **overrides))
        replayed = reproduce.replay(world, **overrides).result
        assert np.array_equal(replayed.log["prior"], again.log["prior"])
        assert np.array_equal(replayed.log["prior_kept"], again.log["prior_kept"])
        assert replayed.switches == again.switches


def test_trajectory_backgrounds_replay_the_world_at_the_time_drawn():
    spec = runs.scaled(runs.load_spec("policy_dynamic"), 0.2)
    r = runs.run_spec(spec)
    n = len(r.log["time"])
    snaps = plots.world_at(r, [n // 2, n])
    # the log's pose is the one at the start of a tick: after n // 2 ticks the world is at tick n // 2's
    assert snaps[0].pose == pytest.approx(tuple(r.log["pose"][n // 2]), abs=1e-12)
    assert snaps[1].pose[:2] == pytest.approx(tuple(r.log["pose"][-1][:2]), abs=0.05)  # one tick on
    # the wanderers moved between the two snapshots
    assert not np.allclose(snaps[0].wanderer_tracks[-1], snaps[1].wanderer_tracks[-1])


def test_ties_are_not_adaptation():
    prior = np.array([[0.0, 0.2, 0.8], [0.0, 0.5, 0.5], [0.0, 0.6, 0.4]])
    assert list(runs.unique_argmax(prior)) == [2, -1, 1]
    assert ra.adaptation_ticks(runs.unique_argmax(prior), 0, 3, 1) == 3
