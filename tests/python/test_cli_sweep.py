"""`rapidadapt sweep`: the grid, its tables and plot; the same tables on 1 or 2 processes; bad values
refused before anything runs."""
import csv
import math
import statistics

import pytest

from rapidadapt.cli import main
from rapidadapt.experiments import runs


def read(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def test_grid_tables_plot_and_jobs_do_not_matter(tmp_path, capsys):
    args = ["sweep", "preference_corridor", "--theta", "1e-6,1e-4", "--u", "0.5,0.3", "--seeds", "1,2",
            "--duration", "100"]
    assert main([*args, "--jobs", "1", "--out", str(tmp_path / "one")]) == 0
    assert main([*args, "--jobs", "2", "--out", str(tmp_path / "two"), "--no-plots"]) == 0
    assert "4 grid point(s) x 2 seed(s) = 8 runs" in capsys.readouterr().out
    one, two = tmp_path / "one", tmp_path / "two"
    assert (one / "sweep.csv").read_bytes() == (two / "sweep.csv").read_bytes()
    assert (one / "sweep_summary.csv").read_bytes() == (two / "sweep_summary.csv").read_bytes()
    assert (one / "sweep.png").stat().st_size > 0 and not (two / "sweep.png").exists()
    rows = read(one / "sweep.csv")
    assert len(rows) == 4 * 2 * 1  # grid points x seeds x switches (one switch within 100 s)
    assert {(r["theta"], r["u"]) for r in rows} == {("1e-06", "0.5"), ("1e-06", "0.3"), ("0.0001", "0.5"),
                                                   ("0.0001", "0.3")}
    assert {r["seed"] for r in rows} == {"1", "2"} and {r["to"] for r in rows} == {"left"}
    # a row is the run's own measure
    spec = runs.with_overrides(runs.load_spec("preference_corridor"), seed=2, duration_s=100, theta=1e-4, u=0.3)
    expected = runs.run_spec(spec).switches[0]
    row = next(r for r in rows if (r["theta"], r["u"], r["seed"]) == ("0.0001", "0.3", "2"))
    assert float(row["adaptation_s"]) == expected.adaptation_s and int(row["wrong_stable"]) == expected.wrong_stable
    summary = read(one / "sweep_summary.csv")
    assert len(summary) == 4 and all(s["switches"] == "2" for s in summary)
    for s in summary:
        times = [float(r["adaptation_s"]) for r in rows if (r["theta"], r["u"]) == (s["theta"], s["u"])]
        assert float(s["median_adaptation_s"]) == statistics.median(times)
        assert float(s["fraction_adapted"]) == sum(math.isfinite(t) for t in times) / len(times)


def test_rules_rates_and_criteria_keep_the_rest_of_the_scenario(tmp_path, capsys):
    out = tmp_path / "s"
    assert main(["sweep", "policy_static", "--rate", "20,10", "--criterion", "decision,observed", "--seed", "4",
                 "--duration", "70", "--jobs", "1", "--out", str(out)]) == 0
    rows = read(out / "sweep_summary.csv")
    assert [(r["rate_hz"], r["criterion"]) for r in rows] == [("20.0", "decision"), ("20.0", "observed"),
                                                            ("10.0", "decision"), ("10.0", "observed")]
    assert all(r["theta"] == "1e-06" and r["u"] == "0.5" and r["seeds"] == "1" for r in rows)
    # policy schedules count ticks: at 10 Hz the switch (tick 1200) comes after 70 s
    assert [r["switches"] for r in rows] == ["1", "1", "0", "0"]
    out2 = tmp_path / "r"
    assert main(["sweep", "preference_corridor", "--rule", "significance,window:22,keep_all", "--duration", "100",
                 "--jobs", "1", "--out", str(out2)]) == 0
    rules = [r["rule"] for r in read(out2 / "sweep_summary.csv")]
    assert rules == ["significance", "Window(22)", "KeepAll"]
    assert (out2 / "sweep.png").stat().st_size > 0


@pytest.mark.parametrize("extra, fragment", [
    (["--theta", "0"], "0 < theta < 1"),
    (["--theta", "1e-6,1"], "0 < theta < 1"),
    (["--theta", "abc"], "not a number"),
    (["--theta", ""], "empty"),
    (["--theta", "1e-6,"], "empty"),
    (["--u", "0.6"], "0 < u <= 0.5"),
    (["--rate", "0.5"], "1 <= rate <= 1000"),
    (["--rate", "20,2000"], "1 <= rate <= 1000"),
    (["--criterion", "decision,maybe"], "allowed are decision, observed"),
    (["--seeds", "1,2.5"], "not a seed"),
    (["--seeds", "1,1"], "twice"),
    (["--rule", "window"], "allowed are significance"),
    (["--rule", "window:22", "--theta", "1e-4"], "only to the significance rule"),
    (["--seed", "1", "--seeds", "2,3"], "both given"),
    (["--jobs", "0"], "--jobs 0"),
])
def test_bad_values_refused_before_any_run(tmp_path, capsys, extra, fragment):
    out = tmp_path / "never"
    assert main(["sweep", "preference_corridor", "--out", str(out), *extra]) == 2
    err = capsys.readouterr().err
    assert err.startswith("rapidadapt: error:") and fragment in err, err
    assert not out.exists()


def test_unknown_scenario_out_file_and_help(tmp_path, capsys):
    assert main(["sweep", "nope", "--theta", "1e-6", "--out", str(tmp_path / "x")]) == 2
    assert "preference_corridor" in capsys.readouterr().err
    a_file = tmp_path / "f"
    a_file.write_text("")
    assert main(["sweep", "preference_corridor", "--duration", "5", "--out", str(a_file)]) == 2
    assert "is a file" in capsys.readouterr().err
    with pytest.raises(SystemExit) as e:
        main(["sweep", "--help"])
    assert e.value.code == 0
