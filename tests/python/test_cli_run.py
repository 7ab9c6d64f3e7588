"""`rapidadapt run`: end to end, its figures from its own log, determinism, and bad input."""
import json
import math
import subprocess
import sys

import pytest

import rapidadapt as ra
from rapidadapt.cli import main
from rapidadapt.commands.run_command import finite_or_none
from rapidadapt.experiments import runs


def _switches(spec, log, kept):
    return [finite_or_none(s.__dict__) for s in runs.measure(spec, log, kept)]


def test_run_writes_everything_and_the_summary_comes_back_from_log_csv(tmp_path, capsys):
    out = tmp_path / "run"
    assert main(["run", "preference_corridor", "--duration", "100", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "preference_corridor" in text and "adaptation_s" in text and "left" in text
    for name in ("log.csv", "summary.json", "scenario.json", "belief.png", "trajectory.png"):
        assert (out / name).stat().st_size > 0, name
    summary = json.loads((out / "summary.json").read_text())
    spec = json.loads((out / "scenario.json").read_text())
    assert spec["duration_s"] == 100.0 and summary["ticks"] == 2000
    assert len(summary["switches"]) == 1 and summary["switches"][0]["to"] == "left"
    assert math.isfinite(summary["switches"][0]["adaptation_s"])
    # every figure recomputed from the CSV alone
    log = runs.read_log_csv(out / "log.csv")
    kept, _ = runs.preference_counts(spec, log)
    assert _switches(spec, log, kept) == summary["switches"]
    assert summary["taught_ticks"] == int(log["teaching"].sum())
    assert summary["kept"] == kept[-1]
    # the resolved scenario runs again to the same log
    again = tmp_path / "again"
    assert main(["run", str(out / "scenario.json"), "--out", str(again), "--no-plots"]) == 0
    assert (again / "log.csv").read_bytes() == (out / "log.csv").read_bytes()


def test_run_json_policy_and_no_plots(tmp_path, capsys):
    out = tmp_path / "p"
    assert main(["run", "policy_static", "--duration", "70", "--seed", "3", "--json", "--no-plots",
                 "--out", str(out)]) == 0
    printed = json.loads(capsys.readouterr().out)
    assert printed["scenario"] == "policy_static" and printed["seed"] == 3 and printed["wall_s"] >= 0
    assert [s["to"] for s in printed["switches"]] == ["approach"]
    assert not (out / "belief.png").exists() and not (out / "trajectory.png").exists()
    summary = json.loads((out / "summary.json").read_text())
    assert {k: v for k, v in printed.items() if k != "wall_s"} == summary
    spec = json.loads((out / "scenario.json").read_text())
    log = runs.read_log_csv(out / "log.csv")
    # a policy learner's store size is not in the log: compare the rest
    recomputed = _switches(spec, log, None)
    for mine, theirs in zip(recomputed, summary["switches"]):
        assert {k: v for k, v in mine.items() if k != "kept"} == {k: v for k, v in theirs.items() if k != "kept"}


def test_same_seed_same_bytes_and_overrides_land_in_the_scenario(tmp_path):
    args = ["run", "policy_dynamic", "--duration", "20", "--seed", "7", "--rule", "window:22", "--rate", "10",
            "--no-plots"]
    assert main([*args, "--out", str(tmp_path / "a")]) == 0
    assert main([*args, "--out", str(tmp_path / "b")]) == 0
    for name in ("log.csv", "summary.json", "scenario.json"):
        assert (tmp_path / "a" / name).read_bytes() == (tmp_path / "b" / name).read_bytes(), name
    spec = json.loads((tmp_path / "a" / "scenario.json").read_text())
    assert spec["seed"] == 7 and spec["rate_hz"] == 10.0
    assert spec["learner"]["rule"] == {"kind": "window", "n": 22}
    sig = tmp_path / "s"
    assert main(["run", "preference_corridor", "--duration", "5", "--theta", "1e-4", "--u", "0.3",
                 "--criterion", "observed", "--no-plots", "--out", str(sig)]) == 0
    rule = json.loads((sig / "scenario.json").read_text())["learner"]["rule"]
    assert (rule["kind"], rule["theta"], rule["u"], rule["criterion"]) == ("significance", 1e-4, 0.3, "observed")


@pytest.mark.parametrize("extra, fragment", [
    (["--rule", "bogus"], "allowed are significance, keep_all, window:N, forgetting:DECAY"),
    (["--rule", "window:0"], "n must be >= 1"),
    (["--rule", "window:22", "--theta", "1e-4"], "only to the significance rule"),
])
def test_bad_rules_are_refused(tmp_path, capsys, extra, fragment):
    assert main(["run", "preference_corridor", "--duration", "5", "--out", str(tmp_path / "x"), *extra]) == 2
    err = capsys.readouterr().err
    assert err.startswith("rapidadapt: error:") and fragment in err
    assert not (tmp_path / "x").exists()


@pytest.mark.parametrize("extra", [["--theta", "1"], ["--theta", "0"], ["--theta", "x"], ["--u", "0.6"],
                                   ["--rate", "5000"], ["--duration", "-1"], ["--criterion", "maybe"],
                                   ["--seed", "-3"]])
def test_bad_values_are_argparse_errors(tmp_path, capsys, extra):
    with pytest.raises(SystemExit) as e:
        main(["run", "preference_corridor", "--out", str(tmp_path / "x"), *extra])
    assert e.value.code == 2
    assert "allowed" in capsys.readouterr().err or extra[0] in ("--theta", "--criterion")


def test_unknown_scenario_and_out_as_file(tmp_path, capsys):
    assert main(["run", "no_such_scenario", "--out", str(tmp_path / "x")]) == 2
    err = capsys.readouterr().err
    assert "no_such_scenario" in err and all(name in err for name in ra.scenario_names())
    a_file = tmp_path / "file.txt"
    a_file.write_text("not a folder")
    assert main(["run", "preference_corridor", "--duration", "5", "--out", str(a_file)]) == 2
    assert "is a file" in capsys.readouterr().err


def test_help_and_exit_status_in_a_subprocess(tmp_path):
    # the rapidadapt this Python imports (the installed package in CI; PYTHONPATH in a dev tree)
    proc = subprocess.run([sys.executable, "-m", "rapidadapt", "run", "nope_scenario", "--out", str(tmp_path / "x")],
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2
    assert proc.stderr.startswith("rapidadapt: error:") and "preference_corridor" in proc.stderr
    with pytest.raises(SystemExit) as e:
        main(["run", "--help"])
    assert e.value.code == 0


def test_theta_on_a_scenario_whose_rule_is_not_significance(tmp_path, capsys):
    spec = runs.with_overrides(runs.load_spec("preference_corridor"), rule="window:22", duration_s=5)
    path = tmp_path / "window.json"
    path.write_text(json.dumps(spec))
    assert main(["run", str(path), "--theta", "1e-4", "--out", str(tmp_path / "x")]) == 2
    assert "Window(22)" in capsys.readouterr().err
    assert main(["run", str(path), "--rule", "significance", "--theta", "1e-4", "--no-plots",
                 "--out", str(tmp_path / "y")]) == 0
    rule = json.loads((tmp_path / "y" / "scenario.json").read_text())["learner"]["rule"]
    assert rule["kind"] == "significance" and rule["theta"] == 1e-4
