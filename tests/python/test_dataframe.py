"""ra.to_dataframe: one column per scalar and per array element, typed, from a run's dict or folder."""
import numpy as np
import pytest

pd = pytest.importorskip("pandas")

import rapidadapt as ra  # noqa: E402
from rapidadapt.cli import main  # noqa: E402
from rapidadapt.experiments import runs  # noqa: E402


def test_the_dict_of_a_run_becomes_a_typed_frame():
    loop = ra.scenario("policy_static", seed=2)
    log = loop.run(5.0)
    with pytest.raises(ValueError):
        pd.DataFrame(log)  # what a user tries first: the 2-D fields
    df = ra.to_dataframe(log)
    n = len(log["time"])
    assert df.shape[0] == n == 100 and df.index.name == "tick"
    m, s = log["belief"].shape[1], log["states"].shape[1]
    expected = ["time", "x", "y", "theta", *(f"range{i}" for i in range(s)), *(f"state{i}" for i in range(s)),
                "command", "demonstrated", "intended", "alternative", "teaching", "prior_kept", "prior_change",
                *(f"kept{i}" for i in range(s)), *(f"change{i}" for i in range(s)),
                *(f"prior{j}" for j in range(m)), *(f"belief{j}" for j in range(m)), "predicted", "action",
                "collisions"]
    assert list(df.columns) == expected
    dtypes = df.dtypes.to_dict()
    assert all(dtypes[c] == np.float64 for c in ("time", "x", "theta", "range0", "prior_change", "change7",
                                                 "prior0", f"belief{m - 1}"))
    assert all(dtypes[c] == np.int32 for c in ("state0", "state7", "command", "demonstrated", "intended",
                                               "alternative", "predicted", "action"))
    assert all(dtypes[c] == np.bool_ for c in ("teaching", "prior_kept", "kept0", "kept7"))
    assert dtypes["collisions"] == np.int64
    np.testing.assert_array_equal(df[[f"belief{j}" for j in range(m)]].to_numpy(), log["belief"])
    np.testing.assert_array_equal(df[["x", "y", "theta"]].to_numpy(), log["pose"])
    np.testing.assert_array_equal(df["state3"].to_numpy(), log["states"][:, 3])
    np.testing.assert_array_equal(df["kept5"].to_numpy(), log["kept"][:, 5])


def test_a_run_folder_gives_the_same_frame_as_the_runs_dict(tmp_path, capsys):
    out = tmp_path / "run"
    assert main(["run", "preference_corridor", "--seed", "3", "--duration", "20", "--no-plots", "--out", str(out)]) == 0
    capsys.readouterr()
    spec = runs.with_overrides(runs.load_spec("preference_corridor"), seed=3, duration_s=20)
    from_dict = ra.to_dataframe(runs.run_spec(spec).log)
    for source in (out, out / "log.csv", str(out)):
        pd.testing.assert_frame_equal(ra.to_dataframe(source), from_dict)
    assert from_dict["belief2"].dtype == np.float64 and from_dict["teaching"].dtype == np.bool_


def test_step_and_bad_sources():
    loop = ra.scenario("policy_static", seed=1)
    df = ra.to_dataframe(loop.step())
    assert df.shape[0] == 1 and df["state0"].dtype == np.int32
    with pytest.raises(FileNotFoundError, match="log.csv"):
        ra.to_dataframe("/nonexistent/run")
    with pytest.raises(ValueError, match="different lengths"):
        ra.to_dataframe({"time": np.zeros(3), "action": np.zeros(2, dtype=np.int32)})
    with pytest.raises(ValueError, match="non-integers"):
        ra.to_dataframe({"action": np.array([0.5, 1.0])})
