"""`rapidadapt export`: MCAP read back with mcap's reader (channels, schemas, counts, values) and
Parquet read back with pandas, both compared with log.csv read by the csv module."""
import csv
import json
import math

import numpy as np
import pytest

pytest.importorskip("mcap")
pytest.importorskip("pyarrow")
pd = pytest.importorskip("pandas")

from mcap.reader import make_reader  # noqa: E402

from rapidadapt import export  # noqa: E402
from rapidadapt.cli import main  # noqa: E402


def csv_columns(path):
    """log.csv as name -> list of floats, parsed with the csv module alone."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    return {name: [float(r[i]) for r in body] for i, name in enumerate(header)}


@pytest.fixture(scope="module", params=["policy_static", "preference_corridor"])
def run_dir(request, tmp_path_factory):
    out = tmp_path_factory.mktemp(request.param)
    assert main(["run", request.param, "--seed", "4", "--duration", "30", "--no-plots", "--out", str(out)]) == 0
    return out


def test_mcap_has_the_documented_channels_counts_and_values(run_dir, capsys):
    assert main(["export", str(run_dir), "--format", "mcap"]) == 0
    assert "wrote" in capsys.readouterr().out
    path = run_dir / "log.mcap"
    log = csv_columns(run_dir / "log.csv")
    n = len(log["time"])
    taught = sum(1 for d in log["demonstrated"] if d >= 0)
    with open(path, "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        topics = {c.topic: summary.schemas[c.schema_id].name for c in summary.channels.values()}
        assert topics == {"/arena": "foxglove.SceneUpdate", "/robot/pose": "foxglove.PoseInFrame",
                          "/robot/scan": "foxglove.LaserScan", "/rapidadapt/behavior": "rapidadapt.Behavior",
                          "/rapidadapt/belief": "rapidadapt.Belief", "/rapidadapt/evidence": "rapidadapt.Evidence"}
        assert all(c.message_encoding == "json" for c in summary.channels.values())
        assert all(s.encoding == "jsonschema" and json.loads(s.data)["title"] == s.name for s in summary.schemas.values())
        counts = {summary.channels[k].topic: v for k, v in summary.statistics.channel_message_counts.items()}
        assert counts == {"/arena": 1, "/robot/pose": n, "/robot/scan": n, "/rapidadapt/behavior": n,
                          "/rapidadapt/belief": n, "/rapidadapt/evidence": taught}
        metadata = {m.name: m.metadata for m in reader.iter_metadata()}
        assert json.loads(metadata["rapidadapt"]["scenario"])["seed"] == 4
        assert json.loads(metadata["rapidadapt"]["scan_exact"]) is True
        messages = {}
        for schema, channel, message in reader.iter_messages():
            messages.setdefault(channel.topic, []).append((message.log_time, json.loads(message.data)))
    ns = [round(t * 1e9) for t in log["time"]]
    pose = messages["/robot/pose"]
    assert [t for t, _ in pose] == ns
    for k in (0, n // 2, n - 1):
        t, m = pose[k]
        assert m["timestamp"] == {"sec": ns[k] // 10**9, "nsec": ns[k] % 10**9} and m["frame_id"] == "world"
        assert m["pose"]["position"]["x"] == log["x"][k] and m["pose"]["position"]["y"] == log["y"][k]
        q = m["pose"]["orientation"]
        assert math.isclose(2 * math.atan2(q["z"], q["w"]), log["theta"][k], abs_tol=1e-12)
        scan = messages["/robot/scan"][k][1]
        assert math.isclose(scan["start_angle"], -math.pi / 2) and math.isclose(scan["end_angle"], math.pi / 2)
        assert len(scan["ranges"]) == 10  # 20-degree bins from -90 to 90: the sensors at ±90, ±50, ±30, ±10
        angles = [90, 50, 30, 10, -10, -30, -50, -90]
        for i, a in enumerate(angles):
            assert scan["ranges"][(a + 90) // 20] == log[f"range{i}"][k]
        assert [scan["intensities"][(a + 90) // 20] for a in angles] == [1.0] * 8 and sum(scan["intensities"]) == 8
        behavior = messages["/rapidadapt/behavior"][k][1]
        for key in ("command", "demonstrated", "intended", "alternative", "predicted", "action", "collisions"):
            assert behavior[key] == log[key][k]
        assert behavior["teaching"] == bool(log["teaching"][k])
        assert behavior["states"] == [log[f"state{i}"][k] for i in range(8)]
        assert behavior["ranges"] == [log[f"range{i}"][k] for i in range(8)]
        belief = messages["/rapidadapt/belief"][k][1]
        assert belief["prior"] == [log[f"prior{j}"][k] for j in range(3)]
        assert belief["belief"] == [log[f"belief{j}"][k] for j in range(3)]
    taught_ticks = [k for k in range(n) if log["demonstrated"][k] >= 0]
    evidence = messages["/rapidadapt/evidence"]
    assert [t for t, _ in evidence] == [ns[k] for k in taught_ticks]
    for (t, m), k in zip(evidence, taught_ticks):
        assert m["prior_kept"] == bool(log["prior_kept"][k]) and m["demonstrated"] == log["demonstrated"][k]
        assert m["kept"] == [bool(log[f"kept{i}"][k]) for i in range(8)]
        for value, expected in zip([m["prior_change"], *m["change"]], [log["prior_change"][k], *(log[f"change{i}"][k] for i in range(8))]):
            assert (value is None and math.isnan(expected)) or value == expected
    arena = messages["/arena"][0][1]["entities"][0]["lines"][0]
    assert arena["type"] == 2 and len(arena["points"]) >= 8 and len(arena["points"]) % 2 == 0


def test_parquet_reads_back_equal_to_the_csv(run_dir, capsys):
    out = run_dir / "other.parquet"
    assert main(["export", str(run_dir), "--format", "parquet", "--out", str(out)]) == 0
    capsys.readouterr()
    df = pd.read_parquet(out)
    log = csv_columns(run_dir / "log.csv")
    n = len(log["time"])
    assert len(df) == n
    assert list(df.columns)[:len(log)] == list(log)
    for name, values in log.items():
        column = df[name]
        if name.startswith(("teaching", "prior_kept", "kept")):
            assert column.dtype == bool
        elif name.startswith(("state", "command", "demonstrated", "intended", "alternative", "predicted", "action")):
            assert column.dtype == np.int32
        elif name == "collisions":
            assert column.dtype == np.int64
        else:
            assert column.dtype == np.float64
        np.testing.assert_array_equal(column.to_numpy(dtype=float), np.asarray(values), err_msg=name)
    assert df["index"].tolist() == list(range(n)) and (df["episode_index"] == 0).all()
    assert df["timestamp"].dtype == np.float32
    np.testing.assert_array_equal(np.stack(df["observation.state"].to_numpy()),
                                  np.array([log[f"range{i}"] for i in range(8)], dtype=np.float32).T)
    import pyarrow.parquet as pq
    meta = pq.read_schema(out).metadata
    assert json.loads(meta[b"rapidadapt.scenario"])["seed"] == 4 and b"one row per tick" in meta[b"rapidadapt.columns"]


def test_scan_layout_and_errors(tmp_path):
    assert export.scan_layout([90, 50, 30, 10, -10, -30, -50, -90])[2:] == (10, [9, 7, 6, 5, 4, 3, 2, 0], True)
    start, end, bins, index, exact = export.scan_layout([0, 0.3, 45])
    assert (bins, exact) == (151, True) and index == [0, 1, 150]
    assert export.scan_layout([0, 0, 10])[2:] == (3, [0, 1, 2], False)
    with pytest.raises(ValueError, match="allowed are mcap, parquet"):
        export.export(tmp_path, "csv")
    with pytest.raises(FileNotFoundError, match="log.csv"):
        export.export(tmp_path, "mcap")
    assert main(["export", str(tmp_path)]) == 2


def test_mcap_in_many_chunks_and_message_by_message_holds_the_same_messages(run_dir, tmp_path):
    """The bulk path (records packed by numpy/Arrow, chunks finalized by mcap's writer) against
    mcap's own add_message, in small chunks with each compression; CRCs checked on reading."""
    def messages(path):
        with open(path, "rb") as f:
            reader = make_reader(f, validate_crcs=True)
            summary = reader.get_summary()
            out = [(c.topic, m.log_time, m.publish_time, m.sequence, m.data) for _, c, m in reader.iter_messages()]
            return out, summary

    reference, _ = messages(export.export_mcap(run_dir, tmp_path / "slow.mcap", bulk=False, chunk_size=50_000))
    for compression in ("zstd", "lz4", "none"):
        got, summary = messages(export.export_mcap(run_dir, tmp_path / f"{compression}.mcap", chunk_size=50_000,
                                                   compression=compression))
        assert got == reference
        assert len(summary.chunk_indexes) > 5
        assert all(set(ci.message_index_offsets) for ci in summary.chunk_indexes[1:])
    ticks = [t for topic, t, *_ in reference if topic == "/rapidadapt/belief"]
    assert ticks == sorted(ticks) and [s for topic, _, _, s, _ in reference if topic == "/robot/pose"] == list(range(len(ticks)))
    # the reader's message indexes: reading one channel over a time range
    with open(tmp_path / "zstd.mcap", "rb") as f:
        reader = make_reader(f)
        try:
            some = list(reader.iter_messages(topics=["/rapidadapt/evidence"], starting_at=ticks[100],
                                             ending_before=ticks[200]))
        except TypeError:  # mcap before the inclusive/exclusive names
            some = list(reader.iter_messages(topics=["/rapidadapt/evidence"], start_time=ticks[100],
                                             end_time=ticks[200]))
    expected = [r for r in reference if r[0] == "/rapidadapt/evidence" and ticks[100] <= r[1] < ticks[200]]
    assert [m.data for _, _, m in some] == [r[4] for r in expected] and expected


def test_a_run_with_an_ask_rule_keeps_asked_and_its_reason(tmp_path, capsys):
    import rapidadapt as ra

    out = tmp_path / "ask"
    assert main(["run", "policy_static", "--ask", "--seed", "2", "--duration", "20", "--no-plots", "--out", str(out)]) == 0
    capsys.readouterr()
    df = ra.to_dataframe(out)
    assert df["asked"].dtype == bool and df["ask_reason"].dtype == np.int32 and df["asked"].any()
    path = export.export(out, "mcap")
    with open(path, "rb") as f:
        behavior = [json.loads(m.data) for _, c, m in make_reader(f).iter_messages(topics=["/rapidadapt/behavior"])]
    assert [b["asked"] for b in behavior] == df["asked"].tolist()
    assert [b["ask_reason"] for b in behavior] == df["ask_reason"].tolist()
    table = pd.read_parquet(export.export(out, "parquet"))
    assert table["asked"].tolist() == df["asked"].tolist()
