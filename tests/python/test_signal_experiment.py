import csv
import math
import subprocess
import sys

import numpy as np

from rapidadapt import cli, signal_experiment


def test_thesis_switching_scenario():
    result = signal_experiment.run()
    by_rule = {}
    for s in result.switches:
        by_rule.setdefault(s.rule, []).append(s)
    sig = by_rule["significance"]
    assert [s.switch for s in sig] == ["forward->left", "left->right"]
    for s in sig:
        assert 0 < s.adaptation_s <= 0.6
        assert s.rapidness >= 100
        assert s.stored < 40
    for s in by_rule["KeepAll"]:
        assert math.isinf(s.adaptation_s) and s.rapidness == 0.0


def test_measures_are_recomputed_from_the_trace():
    result = signal_experiment.run(period_s=30)
    trace, ticks = result.traces["significance"], 30 * 20
    choice = trace["choice"]
    first_good = next(i for i in range(ticks, 2 * ticks) if (choice[i:2 * ticks] == 1).all())
    assert result.switches[0].adaptation_s == (first_good - ticks + 1) / 20


def test_deterministic():
    a, b = signal_experiment.run(period_s=10), signal_experiment.run(period_s=10)
    assert a.switches == b.switches
    np.testing.assert_array_equal(a.traces["significance"]["prior"], b.traces["significance"]["prior"])


def test_cli_prints_the_table_and_writes_outputs(tmp_path, capsys):
    assert cli.main(["signal", "--period", "20", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "adaptation [s]" in out and "significance" in out and "KeepAll" in out
    rows = list(csv.DictReader((tmp_path / "signal_switching.csv").open()))
    assert len(rows) == 8 and {r["rule"] for r in rows} >= {"significance", "KeepAll"}
    assert (tmp_path / "signal_prior.png").stat().st_size > 10_000


def test_cli_bad_values_exit_2_with_a_message(capsys):
    assert cli.main(["signal", "--theta", "2", "--out", ""]) == 2
    assert "0 < theta < 1" in capsys.readouterr().err
    proc = subprocess.run([sys.executable, "-m", "rapidadapt", "signal", "--bogus"], capture_output=True, text=True)
    assert proc.returncode == 2 and "unrecognized arguments: --bogus" in proc.stderr


def test_cli_exits_quietly_when_its_reader_goes_away(tmp_path):
    proc = subprocess.Popen([sys.executable, "-m", "rapidadapt", "signal", "--out", str(tmp_path)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    proc.stdout.close()  # like `rapidadapt | head -0`
    err = proc.stderr.read().decode()
    assert proc.wait(timeout=60) == 0 and "Traceback" not in err
