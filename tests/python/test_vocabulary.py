"""One name per scenario across every command (design.md §7 "One vocabulary", issue 16): the
canonical '_' names, the '-' spellings and old names accepted as aliases, and "did you mean"
for a misspelt name, in the `rapidadapt` command, the Python API and rapidadapt-run."""
import json
import subprocess
from types import SimpleNamespace

import pytest

import rapidadapt as ra
from rapidadapt import vocabulary
from rapidadapt.cli import main
from rapidadapt.commands import reproduce_command
from rapidadapt.commands.run_command import resolve_spec
from rapidadapt.experiments import reproduce, runs


def test_scenario_names_are_canonical_and_their_spellings_resolve_to_them():
    names = ra.scenario_names()
    assert "policy_static" in names and "preference_tjunction" in names
    for name in names:
        assert "-" not in name and name == name.lower()
        hyphen = name.replace("_", "-")
        assert ra.canonical_scenario_name(hyphen) == name == vocabulary.scenario_name(hyphen)
        assert ra.Scenario(hyphen).name == name
        assert ra.Scenario(hyphen).to_json() == ra.Scenario(name).to_json()


def test_old_names_are_accepted_but_never_listed():
    aliases = dict(ra.scenario_aliases())
    assert aliases == {"preference_junction": "preference_tjunction"}
    assert not set(aliases) & set(ra.scenario_names())
    for old in ("preference_junction", "preference-junction"):
        assert ra.Scenario(old).name == "preference_tjunction"
        assert resolve_spec(old)["name"] == "preference_tjunction"  # run, sweep, animate, teach
    assert resolve_spec("policy-dynamic")["name"] == "policy_dynamic"


def test_a_misspelt_scenario_names_the_closest_one():
    with pytest.raises(ValueError, match=r"did you mean 'policy_static'\?"):
        ra.Scenario("policy_statc")
    with pytest.raises(ValueError, match=r"did you mean 'preference_tjunction'\?"):  # through the alias
        ra.scenario("preference-juncton")
    with pytest.raises(ValueError, match=r"unknown scenario 'polcy-dynamic' \(did you mean 'policy_dynamic'\?\)"):
        vocabulary.scenario_name("polcy-dynamic")
    assert ra.closest_scenario_name("zzzzzzzzzzzz") == ""
    assert ra.canonical_scenario_name("static_obstacle") == ""  # an arena, not a scenario


def test_run_takes_every_spelling_and_suggests_for_a_typo(tmp_path, capsys):
    out = tmp_path / "run"
    assert main(["run", "policy-static", "--duration", "1", "--no-plots", "--json", "--out", str(out)]) == 0
    assert json.loads(capsys.readouterr().out)["scenario"] == "policy_static"
    assert json.loads((out / "scenario.json").read_text())["name"] == "policy_static"
    assert main(["run", "policy_statc", "--duration", "1", "--no-plots", "--out", str(out)]) == 2
    assert "did you mean 'policy_static'?" in capsys.readouterr().err


def test_rule_names_take_either_spelling():
    assert runs.rule_spec("keep-all") == runs.rule_spec("keep_all") == {"kind": "keep_all"}
    with pytest.raises(ValueError, match=r"did you mean 'keep_all'\?"):
        runs.rule_spec("keep-al")


def test_reproduce_targets_are_the_scenario_names_and_keep_their_folders():
    targets = vocabulary.reproduce_targets()
    assert all("-" not in t for t in targets)
    for scenario in ("policy_static", "policy_dynamic", "preference_tjunction", "preference_corridor",
                     "preference_peoplebot"):
        assert scenario in targets and scenario in ra.scenario_names()
    assert vocabulary.reproduce_targets(include_extra=False) == [vocabulary.reproduce_target(t)
                                                                  for t in reproduce.TARGETS]
    # the folders are the experiments' own names, as before
    assert [vocabulary.reproduce_folder(t) for t in targets] == [*reproduce.TARGETS, *reproduce.EXTRA_TARGETS]
    assert vocabulary.reproduce_folder("policy_static") == "policy-static"
    assert vocabulary.reproduce_folder("preference_tjunction") == "preference-junction"
    for spelling in ("preference_tjunction", "preference-tjunction", "preference-junction", "preference_junction"):
        assert vocabulary.reproduce_target(spelling) == "preference_tjunction"
    assert vocabulary.reproduce_target("table-3.1") == "table_3.1"


@pytest.fixture
def ran(monkeypatch):
    """reproduce.reproduce replaced by a recorder: which folder each spelling runs."""
    calls = []

    def fake(name, out, seed=1, short=False, seeds=5):
        calls.append(name)
        return SimpleNamespace(headline=f"{name}: ok")

    monkeypatch.setattr(reproduce, "reproduce", fake)
    return calls


@pytest.mark.parametrize("spelling, folder", [
    ("policy_static", "policy-static"), ("policy-static", "policy-static"),
    ("preference_tjunction", "preference-junction"), ("preference-junction", "preference-junction"),
    ("preference_junction", "preference-junction"), ("fig_3.9", "fig-3.9"), ("fig-3.9", "fig-3.9"),
    ("no_significance", "no-significance"), ("interactive", "interactive"),
])
def test_reproduce_command_accepts_every_spelling(ran, spelling, folder, tmp_path, capsys):
    assert main(["reproduce", spelling, "--out", str(tmp_path), "--jobs", "1"]) == 0
    assert ran == [folder]
    assert f"{tmp_path / folder / 'report.md'}" in capsys.readouterr().out


def test_reproduce_all_runs_every_folder_once(ran, tmp_path, monkeypatch):
    monkeypatch.setattr(reproduce, "write_index", lambda sections, out, *a: out / "report.md")
    assert main(["reproduce", "all", "--out", str(tmp_path), "--jobs", "1", "--quiet"]) == 0
    assert ran == list(reproduce.TARGETS)


def test_reproduce_refuses_a_misspelt_target_naming_the_closest_and_the_canonical_names(ran, tmp_path, capsys):
    assert main(["reproduce", "polcy-static", "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert "unknown experiment 'polcy-static' (did you mean 'policy_static'?)" in err
    allowed = err.split("allowed are ", 1)[1]
    assert "preference_tjunction" in allowed and "policy-static" not in allowed and "preference-junction" not in allowed
    assert main(["reproduce", "preference-juncton", "--out", str(tmp_path)]) == 2
    assert "did you mean 'preference_tjunction'?" in capsys.readouterr().err
    assert ran == []


def test_reproduce_help_lists_the_canonical_names(capsys):
    with pytest.raises(SystemExit):
        main(["reproduce", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    listed = text.split("an experiment, or 'all': ", 1)[1]
    assert "policy_static" in listed and "preference_tjunction" in listed and "policy-static" not in listed


def test_a_misspelt_command_names_the_closest(capsys):
    assert main(["reprodcue", "all"]) == 2
    err = capsys.readouterr().err
    assert "unknown command 'reprodcue' (did you mean 'reproduce'?)" in err and "sweep" in err
    assert main(["zzzzzzzz"]) == 2
    assert "did you mean" not in capsys.readouterr().err


def _exe(run_exe, *args):
    return subprocess.run([run_exe, *args], capture_output=True, text=True, timeout=120)


def test_rapidadapt_run_takes_the_spellings_and_the_aliases(run_exe):
    for spelling, name in (("policy-static", "policy_static"), ("preference_junction", "preference_tjunction"),
                           ("preference-junction", "preference_tjunction")):
        proc = _exe(run_exe, spelling, "--print-scenario")
        assert proc.returncode == 0, proc.stderr
        assert json.loads(proc.stdout)["name"] == name
    proc = _exe(run_exe, "preference-corridor", "--duration=1", "--json")
    assert proc.returncode == 0, proc.stderr
    assert json.loads(proc.stdout)["scenario"] == "preference_corridor"


def test_rapidadapt_run_lists_only_canonical_names_and_suggests_one(run_exe):
    listed = _exe(run_exe, "--list").stdout.split()
    assert listed == ra.scenario_names()
    proc = _exe(run_exe, "preference-juncton", "--duration", "1")
    assert proc.returncode == 2 and "did you mean 'preference_tjunction'?" in proc.stderr
    proc = _exe(run_exe, "policy_dynamc")
    assert proc.returncode == 2 and "did you mean 'policy_dynamic'?" in proc.stderr
