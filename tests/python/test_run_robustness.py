"""rapidadapt-run under faults (issue 19): SIGKILL then --resume gives an uninterrupted run's log,
SIGTERM during the resume replay, stdout on a full device, old run checkpoints, checkpoint
contents that do not fit the scenario."""
import json
import os
import signal
import subprocess
import time
from pathlib import Path

import pytest

import rapidadapt as ra
from rapidadapt.experiments.runs import load_spec
from model_files import open_checkpoint, seal
from process import run

DATA = Path(__file__).parent / "data"


def summary_without_timing(text):
    s = json.loads(text)
    for key in ("wall_s", "ticks_per_s", "executed_ticks"):
        s.pop(key)
    return s


def test_sigkill_then_resume_gives_the_log_of_a_run_that_never_stopped(run_exe, tmp_path):
    common = ["policy_static", "--rate", "200", "--duration", "60"]
    run(run_exe, *common, "--log", tmp_path / "straight.csv")
    log, ckpt = tmp_path / "killed.csv", tmp_path / "killed.ckpt"
    for round_ in range(2):  # killed twice: the second resume cuts a log that was resumed once already
        args = ["--resume", ckpt] if round_ else []
        proc = subprocess.Popen([run_exe, *common, "--pacing", "realtime", "--log", log, "--checkpoint", ckpt,
                                 "--checkpoint-every", "0.3", *args], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        mtime = ckpt.stat().st_mtime_ns if ckpt.exists() else 0
        while not (ckpt.exists() and ckpt.stat().st_mtime_ns != mtime):
            assert proc.poll() is None, "the run ended before a checkpoint"
            time.sleep(0.02)
        time.sleep(0.25)  # rows after the checkpoint, perhaps a torn one
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=10)
        held = ra.Run("policy_static", rate_hz=200, duration_s=60)
        held.resume(str(ckpt))
        assert 0 < held.ticks_done < 12000  # killed mid-run
    with open(log, "a") as f:
        f.write("59.5,1.25,3")  # a torn row with a time the checkpoint never reached
    run(run_exe, *common, "--resume", ckpt, "--log", log, "--checkpoint", ckpt)
    assert log.read_bytes() == (tmp_path / "straight.csv").read_bytes()


def test_resume_refuses_to_cut_a_file_that_is_not_the_runs_log(run_exe, tmp_path):
    run(run_exe, "policy_static", "--duration", 5, "--checkpoint", tmp_path / "a.ckpt")
    other = tmp_path / "notes.csv"
    other.write_text("these are not the rows of a run\n")
    proc = run(run_exe, "policy_static", "--duration", 10, "--resume", tmp_path / "a.ckpt", "--log", other, check=False)
    assert proc.returncode == 2 and "does not begin with this scenario's CSV header" in proc.stderr
    assert other.read_text() == "these are not the rows of a run\n"


def test_sigterm_during_the_resume_replay_exits_0_and_saves(run_exe, tmp_path):
    big = tmp_path / "big.ckpt"
    run(run_exe, "policy_static", "--duration", 10000, "--checkpoint", big)  # 200000 ticks to replay
    out = tmp_path / "out.ckpt"
    proc = subprocess.Popen([run_exe, "policy_static", "--duration", "10100", "--pacing", "realtime", "--resume", big,
                             "--checkpoint", out], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    time.sleep(0.3)  # inside the replay (it takes about as long as the run that wrote it)
    proc.send_signal(signal.SIGTERM)
    stdout, stderr = proc.communicate(timeout=120)
    assert proc.returncode == 0, stderr
    assert "policy_static" in stdout
    resumed = ra.Run("policy_static", duration_s=10100)
    resumed.resume(str(out))
    assert 200000 < resumed.ticks_done < 200000 + 200  # stopped right after the replay


@pytest.mark.skipif(not os.path.exists("/dev/full"), reason="needs /dev/full")
def test_a_summary_that_cannot_be_written_is_an_error(run_exe, tmp_path):
    with open("/dev/full", "w") as full:
        proc = subprocess.run([run_exe, "policy_static", "--duration", "2", "--json"], stdout=full, stderr=subprocess.PIPE,
                              text=True, timeout=60)
    assert proc.returncode == 2 and "cannot write to stdout" in proc.stderr


@pytest.mark.parametrize("fixture, scenario, duration", [
    ("run_format1_policy_static.ckpt", "policy_static", 20),
    ("run_format1_preference_corridor.ckpt", "preference_corridor", 160),
])
def test_a_format_1_checkpoint_resumes_exactly(run_exe, tmp_path, fixture, scenario, duration):
    """Checkpoints written before run-length columns (format 1, one character per tick) still load;
    the resumed run equals one that never stopped, its new checkpoint byte for byte too."""
    assert "format" not in open_checkpoint(DATA / fixture)[1]
    spec = load_spec(scenario)
    if spec["learner"]["kind"] == "state":  # format 1 predates the generalizer's options: the defaults then
        spec["learner"].update(distance="levels", mirror=[], temperature=0.0, generalizer="nearest", mapped_expert=True,
                               recall_by_generalizer=False)
    (tmp_path / "scenario.json").write_text(json.dumps(spec))
    scenario_file = tmp_path / "scenario.json"
    straight = run(run_exe, scenario_file, "--duration", duration, "--json", "--checkpoint", tmp_path / "straight.ckpt")
    resumed = run(run_exe, scenario_file, "--duration", duration, "--json", "--resume", DATA / fixture,
                  "--checkpoint", tmp_path / "resumed.ckpt")
    assert summary_without_timing(resumed.stdout) == summary_without_timing(straight.stdout)
    if scenario == "preference_corridor":
        assert (tmp_path / "resumed.ckpt").read_bytes() == (tmp_path / "straight.ckpt").read_bytes()
    else:  # format 1 predates the StateLearner's cell birth ticks (its lag rule): all else is equal
        assert without_births(tmp_path / "resumed.ckpt") == without_births(tmp_path / "straight.ckpt")
    assert open_checkpoint(tmp_path / "resumed.ckpt")[1]["format"] == 2


def without_births(path):
    """A run checkpoint's payload with the StateLearner model's per-cell "born" ticks removed."""
    _, payload = open_checkpoint(path)
    header, model = payload.pop("model").split("\n", 1)
    learner = json.loads(model)
    for slot in learner["slots"]:
        for cell in slot["modes"]:
            if cell is not None:
                cell.pop("born", None)
    return header.split()[2], payload, learner


def test_a_long_runs_checkpoint_grows_with_changes_not_ticks(run_exe, tmp_path):
    run(run_exe, "policy_dynamic", "--duration", 2500, "--checkpoint", tmp_path / "long.ckpt")  # 50000 ticks
    _, payload = open_checkpoint(tmp_path / "long.ckpt")
    assert payload["ticks"] == 50000
    assert len(payload["actions"]["runs"]) < 50000 / 2  # was one character per tick and column


@pytest.fixture
def checkpoint(run_exe, tmp_path):
    path = tmp_path / "run.ckpt"
    run(run_exe, "policy_static", "--duration", 10, "--checkpoint", path)
    return path


@pytest.mark.parametrize("change, message", [
    (lambda p: p.update(taught=-1000), "field 'taught' is -1000; allowed are whole numbers in [0, 200]"),
    (lambda p: p.update(taught=201), "field 'taught' is 201; allowed are whole numbers in [0, 200]"),
    (lambda p: p.update(ticks=250), "field 'actions' holds 200 ticks, 'ticks' says 250"),
    (lambda p: p.update(ticks=-1), "field 'ticks' is -1"),
    (lambda p: p.update(format=3), "has run checkpoint format 3; this build reads formats 1 and 2"),
    (lambda p: p["actions"].update(runs="#"), "field 'actions': a run-length column holds the character 35"),
    (lambda p: p["actions"].update(values=9), "field 'actions.values' is 9"),
    (lambda p: p.update(measures=[]), "field 'measures': the measures hold 0 switches; the scenario has 1"),
    (lambda p: p.pop("model"), "the run checkpoint has no 'model'"),
])
def test_checkpoint_contents_that_do_not_fit_are_refused(checkpoint, run_exe, tmp_path, change, message):
    type_name, payload = open_checkpoint(checkpoint)
    change(payload)
    bad = tmp_path / "bad.ckpt"
    seal(bad, type_name, payload)
    proc = run(run_exe, "policy_static", "--duration", 20, "--resume", bad, check=False)
    assert proc.returncode == 2 and message in proc.stderr, proc.stderr
    with pytest.raises(ra.CheckpointError, match="bad.ckpt"):
        ra.Run("policy_static", duration_s=20).resume(str(bad))


def test_a_model_whose_rule_differs_from_the_scenarios_is_refused(checkpoint, run_exe, tmp_path):
    spec = json.loads(run(run_exe, "policy_static", "--print-scenario").stdout)
    spec["learner"]["rule"] = {"kind": "window", "n": 9}
    (tmp_path / "window.json").write_text(json.dumps(spec))
    run(run_exe, tmp_path / "window.json", "--duration", 10, "--checkpoint", tmp_path / "window.ckpt")
    type_name, payload = open_checkpoint(checkpoint)
    payload["model"] = open_checkpoint(tmp_path / "window.ckpt")[1]["model"]
    seal(tmp_path / "bad.ckpt", type_name, payload)
    proc = run(run_exe, "policy_static", "--duration", 20, "--resume", tmp_path / "bad.ckpt", check=False)
    assert proc.returncode == 2
    assert "the model does not fit the scenario: learner.rule is Window(n=9" in proc.stderr, proc.stderr
