"""The robot that asks (design.md §4.12): the ask rule through the bindings, scenario JSON fields,
`rapidadapt run --ask`, resume of an asking run, unchanged logs when nobody asks, and the
interactive experiment in its short setting."""
import json

import numpy as np
import pytest

import rapidadapt as ra
from rapidadapt.cli import main
from rapidadapt.experiments import interactive, runs


def asking(name, gate="thesis", **teacher):
    spec = runs.load_spec(name)
    spec = interactive.asking_spec(spec, gate, **teacher)
    return spec


def test_no_ask_rule_leaves_the_log_and_scenario_as_they_were():
    spec = runs.load_spec("policy_static")
    assert "ask" not in spec and "answers" not in spec["teacher"]
    log = ra.Scenario("policy_static", duration_s=5).loop.run_ticks(100)
    assert "asked" not in log and "ask_reason" not in log


def test_asking_teacher_gives_data_only_when_asked():
    spec = asking("policy_static")
    spec["duration_s"] = 30
    scenario = ra.Scenario.from_json(json.dumps(spec))
    assert isinstance(scenario.teacher, ra.AskingTeacher)
    assert scenario.ask_rule is not None
    log = scenario.loop.run_ticks(600)
    asked, teaching = log["asked"].astype(bool), log["teaching"].astype(bool)
    assert asked[0] and log["ask_reason"][0] == 1  # an empty learner: unfamiliar
    assert not (teaching & ~asked).any()  # no correction mode: data only on asked ticks
    assert teaching.sum() < len(teaching)
    # the robot drives itself when nobody answers
    assert (log["command"][~teaching] == -1).all()


def test_response_delay_and_correction():
    base = ra.PolicyTeacher()
    teacher = ra.AskingTeacher(base, response_delay_s=0.2, correction=0.0, seed=1)
    world = ra.World("static_obstacle", seed=1)
    teacher.robot_request(True, 0)
    assert teacher.command(0.0, world) is None and teacher.requests == 1
    teacher.command(0.1, world)
    assert teacher.command(0.2, world) is not None and teacher.answered
    with pytest.raises(ValueError, match="correction"):
        ra.AskingTeacher(base, correction=1.5)


def test_scenario_fields_are_checked():
    spec = asking("preference_corridor")
    spec["ask"]["tau"] = 2
    with pytest.raises(ValueError, match="ask.tau"):
        ra.Scenario.from_json(json.dumps(spec))
    spec = asking("preference_corridor")
    spec["ask"]["often"] = 1
    with pytest.raises(ValueError, match="often"):
        ra.Scenario.from_json(json.dumps(spec))
    spec = runs.load_spec("preference_corridor")
    spec["teacher"]["answers"] = "sometimes"
    with pytest.raises(ValueError, match="answers"):
        ra.Scenario.from_json(json.dumps(spec))


def test_ask_rule_from_python():
    learner = ra.PreferenceLearner(3)
    rule = ra.AskRule(ra.AskConfig(budget=0.0), learner)
    assert rule.decide(learner)["reason"] == "unfamiliar"
    for _ in range(40):
        learner.observe(1)
    assert not rule.decide(learner)["ask"]
    rule.observe(learner, None, 1, 2)
    assert rule.decide(learner)["reason"] == "contradicted"
    assert learner.evidence() == learner.store.total
    assert 0.99 < learner.confidence() <= 1.0


def test_resume_of_an_asking_run_is_exact(tmp_path):
    spec = asking("policy_static", correction=0.1)
    spec["duration_s"] = 20
    path = tmp_path / "ask.json"
    path.write_text(json.dumps(spec))
    whole = ra.Run(str(path))
    whole.execute(log=str(tmp_path / "whole.csv"), checkpoint=str(tmp_path / "whole.ckpt"))
    spec["duration_s"] = 10
    (tmp_path / "half.json").write_text(json.dumps(spec))
    half = ra.Run(str(tmp_path / "half.json"))
    half.execute(log=str(tmp_path / "resumed.csv"), checkpoint=str(tmp_path / "half.ckpt"))
    resumed = ra.Run(str(path))
    resumed.resume(str(tmp_path / "half.ckpt"))
    resumed.execute(log=str(tmp_path / "resumed.csv"), checkpoint=str(tmp_path / "resumed.ckpt"))
    assert (tmp_path / "whole.csv").read_text() == (tmp_path / "resumed.csv").read_text()
    assert (tmp_path / "whole.csv").read_text().splitlines()[0].endswith(",asked,ask_reason")
    assert whole.summary()["asked_ticks"] == resumed.summary()["asked_ticks"] > 0


def test_cli_run_ask(tmp_path, capsys):
    assert main(["run", "preference_corridor", "--duration", "20", "--ask", "--no-plots", "--out", str(tmp_path)]) == 0
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["asked_ticks"] > 0
    log = runs.read_log_csv(tmp_path / "log.csv")
    assert log["asked"].dtype == bool and "ask_reason" in log
    assert main(["run", "policy_static", "--correction", "0.1", "--no-plots", "--out", str(tmp_path)]) == 2


def test_interactive_measures_and_short_experiment(tmp_path):
    figures = interactive.experiment(tmp_path, seeds=(1,), short=True, scenarios=("preference_corridor",))
    rows = figures["scenarios"]["preference_corridor"]["rows"]
    assert set(interactive.GATES) <= set(rows)
    always, ours = rows["always"], rows["thesis"]
    assert ours[0]["demonstrations"][0] < always[0]["demonstrations"][0]
    assert always[0]["requests"][0] == 0
    files = interactive.write_outputs(figures, tmp_path)
    assert all(f.exists() for f in files) and (tmp_path / "preference_corridor_asks.png").exists()
    assert figures["done_when"][0]["scenario"] == "preference_corridor"


def test_readme_tables_are_what_reproduce_interactive_writes(tmp_path):
    """The README's two tables of 'The robot that asks' are the report's, from a full run."""
    import re
    import subprocess
    import sys
    from pathlib import Path

    done = subprocess.run([sys.executable, "-m", "rapidadapt", "reproduce", "interactive", "--out", str(tmp_path)],
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    report = (tmp_path / "interactive" / "report.md").read_text()
    readme = (Path(__file__).resolve().parents[2] / "README.md").read_text()
    section = readme[readme.index("## The robot that asks"):]
    tables = re.findall(r"(\| scenario \|.*?)\n\n", report + "\n\n", re.S)
    assert len(tables) == 2
    for table in tables:
        assert table in section


def test_first_visits_late_recomputed_from_the_log_by_brute_force():
    """new_states_late against a count that shares nothing with it: for each tick of a change's
    last third, search every earlier tick of a period of the same policy for the same state."""
    spec = runs.with_overrides(runs.load_spec("policy_dynamic"), seed=3)
    result = runs.run_spec(spec)
    got = interactive.new_states_late(result)
    states = np.asarray(result.log["states"])
    n = len(states)
    ps = runs.periods(spec, n)
    policy_of = np.full(n, "", dtype=object)
    for p in ps:
        policy_of[p.begin:p.end] = p.label
    expected = []
    for p in ps[1:]:
        late = p.end - (p.end - p.begin) // 3
        firsts = 0
        for t in range(late, p.end):
            earlier = np.flatnonzero(policy_of[:t] == p.label)
            firsts += not (states[earlier] == states[t]).all(axis=1).any()
        expected.append(firsts / (p.end - late))
    assert got == pytest.approx(expected, abs=0)
    assert len(got) == 2 and max(got) > 0  # the wanderers bring new states even late in a period
