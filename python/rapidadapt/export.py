"""A run's tick log in robotics formats: MCAP (Foxglove, ROS 2 tooling) and Parquet (pandas, Arrow,
LeRobot-style tooling). ``rapidadapt export RUN_DIR --format mcap|parquet`` calls ``export()``.

Optional extra: ``pip install rapidadapt[export]`` (the pure-Python ``mcap`` package, ``pyarrow``,
``pandas``).

MCAP (``log.mcap``): JSON-encoded messages with JSON schemas (``jsonschema`` encoding), profile
"" (no ROS), log time = the tick's simulated time (ns from the run's start, at the start of the
tick). Channels, with the message count for a log of N ticks of which T taught:

==========================  ====================  =====  ============================================
topic                       schema                count  content
==========================  ====================  =====  ============================================
/arena                      foxglove.SceneUpdate  1      the arena's walls and obstacles (line list)
/robot/pose                 foxglove.PoseInFrame  N      x, y, heading (yaw quaternion) in "world"
/robot/scan                 foxglove.LaserScan    N      the range sensors (see below)
/rapidadapt/behavior        rapidadapt.Behavior   N      command, demonstrated, intended, alternative,
                                                         teaching, predicted, action (+ names),
                                                         collisions, states, ranges (sensor order);
                                                         asked, ask_reason with an ask rule
/rapidadapt/belief          rapidadapt.Belief     N      prior P(B) and Bel(B | s)
/rapidadapt/evidence        rapidadapt.Evidence   T      for each datum: demonstrated, prior_kept,
                                                         prior_change, kept[i], change[i] (kept or
                                                         discarded, and the change of confidence)
==========================  ====================  =====  ============================================

The laser scan: a LaserScan needs evenly spaced angles, and the default sensors (±90, ±50, ±30,
±10 degrees) are not, so the scan has one bin per multiple of the angles' greatest common step
(20 degrees there: 10 bins from -90 to 90); a bin with a sensor holds its range and intensity 1,
a bin without one range 0 and intensity 0 (colour by intensity, or filter it out, in Foxglove).
The scan's origin is the robot's centre, in "world" with the robot's pose (the sensors sit within
0.17 m of it). A layout with no common step (or two sensors at one angle) gets one bin per sensor
in angle order, evenly spread: the metadata record "rapidadapt" says ``scan_exact: false``.
Exact ranges, in sensor order, are in /rapidadapt/behavior. The metadata record "rapidadapt"
also holds the scenario (JSON) and the behavior names.

Parquet (``log.parquet``): one row per tick, the typed columns of ``rapidadapt.dataframe``
(``time`` float64, ``x, y, theta``, ``range0..n-1``, ``state0..n-1`` int32, ``command``,
``demonstrated``, ``intended``, ``alternative`` int32 with -1 for none, ``teaching``,
``prior_kept`` bool, ``prior_change`` float64, ``kept0..n-1`` bool, ``change0..n-1`` float64 with
NaN for not evaluated, ``prior0..m-1``, ``belief0..m-1`` float64, ``predicted``, ``action`` int32,
``collisions`` int64), then LeRobot-style columns: ``index``, ``frame_index``,
``episode_index`` (0: a run is one episode) int64, ``timestamp`` float32 (s) and
``observation.state`` (fixed-size list of n float32: the ranges). The file's key-value metadata
holds ``rapidadapt.scenario`` (JSON) and ``rapidadapt.columns`` (this layout).
"""
from __future__ import annotations

import json
import math
import os
from fractions import Fraction
from functools import reduce
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from . import _core as core
from .dataframe import LogLike, log_path, log_table
from .experiments import runs

FORMATS = ("mcap", "parquet")
TOPICS = ("/arena", "/robot/pose", "/robot/scan", "/rapidadapt/behavior", "/rapidadapt/belief",
          "/rapidadapt/evidence")

# --- JSON schemas ---------------------------------------------------------------------------
_TIME = {"type": "object", "title": "time", "properties": {"sec": {"type": "integer", "minimum": 0},
                                                            "nsec": {"type": "integer", "minimum": 0,
                                                                     "maximum": 999999999}}}
_VEC3 = {"type": "object", "properties": {k: {"type": "number"} for k in "xyz"}}
_QUAT = {"type": "object", "properties": {k: {"type": "number"} for k in "xyzw"}}
_POSE = {"type": "object", "properties": {"position": _VEC3, "orientation": _QUAT}}
_COLOR = {"type": "object", "properties": {k: {"type": "number"} for k in "rgba"}}
_NUMBERS = {"type": "array", "items": {"type": "number"}}
_INTEGERS = {"type": "array", "items": {"type": "integer"}}
_NULLABLE_NUMBERS = {"type": "array", "items": {"type": ["number", "null"]}}


def _schema(title: str, description: str, properties: Mapping[str, Any]) -> bytes:
    return json.dumps({"$schema": "https://json-schema.org/draft/2020-12/schema", "title": title, "description":
                       description, "type": "object", "properties": dict(properties)}).encode()


_LINE = {"type": "object", "properties": {
    "type": {"type": "integer", "description": "0 LINE_STRIP, 1 LINE_LOOP, 2 LINE_LIST"}, "pose": _POSE,
    "thickness": {"type": "number"}, "scale_invariant": {"type": "boolean"},
    "points": {"type": "array", "items": _VEC3}, "color": _COLOR, "colors": {"type": "array", "items": _COLOR},
    "indices": _INTEGERS}}
_ENTITY = {"type": "object", "properties": {
    "timestamp": _TIME, "frame_id": {"type": "string"}, "id": {"type": "string"}, "lifetime": _TIME,
    "frame_locked": {"type": "boolean"}, "metadata": {"type": "array"},
    **{k: {"type": "array"} for k in ("arrows", "cubes", "spheres", "cylinders", "triangles", "texts", "models")},
    "lines": {"type": "array", "items": _LINE}}}

SCHEMAS: dict[str, bytes] = {
    "foxglove.SceneUpdate": _schema("foxglove.SceneUpdate", "An update to the entities displayed in a 3D scene", {
        "deletions": {"type": "array"}, "entities": {"type": "array", "items": _ENTITY}}),
    "foxglove.PoseInFrame": _schema("foxglove.PoseInFrame", "A timestamped pose for an object in a frame", {
        "timestamp": _TIME, "frame_id": {"type": "string"}, "pose": _POSE}),
    "foxglove.LaserScan": _schema("foxglove.LaserScan", "A single scan from a planar laser range-finder", {
        "timestamp": _TIME, "frame_id": {"type": "string"}, "pose": _POSE, "start_angle": {"type": "number"},
        "end_angle": {"type": "number"}, "ranges": _NUMBERS, "intensities": _NUMBERS}),
    "rapidadapt.Behavior": _schema("rapidadapt.Behavior", "One control tick: the joystick, the teacher's datum "
                                   "and the behavior applied (-1: none; design.md §3)", {
        "timestamp": _TIME, "command": {"type": "integer"}, "demonstrated": {"type": "integer"},
        "intended": {"type": "integer"}, "alternative": {"type": "integer"}, "teaching": {"type": "boolean"},
        "predicted": {"type": "integer"}, "action": {"type": "integer"}, "action_name": {"type": "string"},
        "collisions": {"type": "integer"}, "states": _INTEGERS, "ranges": _NUMBERS,
        "asked": {"type": "boolean", "description": "the robot asked (runs with an ask rule only)"},
        "ask_reason": {"type": "integer", "description": "0 none, 1 unfamiliar, 2 ambiguous, 3 contradicted"}}),
    "rapidadapt.Belief": _schema("rapidadapt.Belief", "The learner's prior P(B) and Bel(B | s) after the tick", {
        "timestamp": _TIME, "prior": _NUMBERS, "belief": _NUMBERS}),
    "rapidadapt.Evidence": _schema("rapidadapt.Evidence", "One datum offered to the evidence stores: kept or "
                                   "discarded, and its change of confidence (null: not evaluated)", {
        "timestamp": _TIME, "demonstrated": {"type": "integer"}, "prior_kept": {"type": "boolean"},
        "prior_change": {"type": ["number", "null"]}, "kept": {"type": "array", "items": {"type": "boolean"}},
        "change": _NULLABLE_NUMBERS}),
}
CHANNEL_SCHEMAS = dict(zip(TOPICS, ("foxglove.SceneUpdate", "foxglove.PoseInFrame", "foxglove.LaserScan",
                                    "rapidadapt.Behavior", "rapidadapt.Belief", "rapidadapt.Evidence")))


# --- the run ---------------------------------------------------------------------------------
def load_run(source: LogLike, spec: Mapping[str, Any] | None = None) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
    """The flat typed columns (rapidadapt.dataframe) and the scenario of a run folder (log.csv,
    scenario.json), or of a log dict and its spec."""
    columns = log_table(source)
    if spec is None:
        if isinstance(source, Mapping):
            raise ValueError("a log dict needs its scenario: pass spec= (the scenario as a dict)")
        folder = log_path(source).parent
        path = folder / "scenario.json"
        if not path.is_file():
            raise FileNotFoundError(f"{folder}: no scenario.json beside log.csv (rapidadapt run writes both)")
        spec = json.loads(path.read_text())
    return columns, dict(spec)


def _scenario_world(spec: Mapping[str, Any]) -> core.World:
    return core.Scenario.from_json(json.dumps({**spec, "duration_s": 0.0}), str(spec.get("name", "<spec>"))).world


def scan_layout(angles_deg: list[float]) -> tuple[float, float, int, list[int], bool]:
    """(start, end in radians, bins, the bin of each sensor, exact): evenly spaced bins at the
    angles' greatest common step; one bin per sensor (not exact) when there is none."""
    n = len(angles_deg)
    order = sorted(range(n), key=lambda i: angles_deg[i])
    exact_angles = [Fraction(a).limit_denominator(1000) for a in angles_deg]
    if n == 1:
        a = math.radians(angles_deg[0])
        return a, a, 1, [0], True
    distinct = len(set(exact_angles)) == n and all(abs(float(f) - a) < 1e-9 for f, a in zip(exact_angles, angles_deg))
    if distinct:
        lo = min(exact_angles)
        step = reduce(math.gcd, [int((a - lo) * 1000) for a in exact_angles]) / 1000
        bins = int(round(float(max(exact_angles) - lo) / step)) + 1 if step > 0 else 0
        if 0 < bins <= 721:
            index = [int(round(float(a - lo) / step)) for a in exact_angles]
            return math.radians(float(lo)), math.radians(float(max(exact_angles))), bins, index, True
    index = [0] * n
    for k, i in enumerate(order):
        index[i] = k
    return math.radians(min(angles_deg)), math.radians(max(angles_deg)), n, index, False


def _arena_message(world: core.World, ns: int) -> bytes:
    segments = np.asarray(world.arena.static_segments(), dtype=float).reshape(-1, 4)
    points = []
    for x0, y0, x1, y1 in segments.tolist():
        points += [{"x": x0, "y": y0, "z": 0.0}, {"x": x1, "y": y1, "z": 0.0}]
    identity = {"position": {"x": 0.0, "y": 0.0, "z": 0.0}, "orientation": {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0}}
    entity = {"timestamp": {"sec": ns // 10**9, "nsec": ns % 10**9}, "frame_id": "world", "id": "arena",
              "lifetime": {"sec": 0, "nsec": 0}, "frame_locked": False, "metadata": [],
              "arrows": [], "cubes": [], "spheres": [], "cylinders": [], "triangles": [], "texts": [], "models": [],
              "lines": [{"type": 2, "pose": identity, "thickness": 0.03, "scale_invariant": False, "points": points,
                         "color": {"r": 0.2, "g": 0.2, "b": 0.2, "a": 1.0}, "colors": [], "indices": []}]}
    return json.dumps({"deletions": [], "entities": [entity]}).encode()


def _columns(columns: Mapping[str, np.ndarray], prefix: str) -> list[str]:
    return sorted((c for c in columns if c.startswith(prefix) and c[len(prefix):].isdigit()),
                  key=lambda c: int(c[len(prefix):]))


class _Json:
    """JSON text for every tick at once, built by Arrow's string kernels (the numbers are Arrow's
    shortest round-trip form: the same doubles come back)."""

    def __init__(self) -> None:
        import pyarrow as pa
        import pyarrow.compute as pc

        self.pa, self.pc = pa, pc

    def text(self, values: Any) -> Any:
        return self.pc.cast(self.pa.array(values), self.pa.string())

    def nullable(self, values: np.ndarray) -> Any:
        return self.pc.if_else(self.pa.array(np.isnan(values)), "null", self.text(values))

    def list(self, arrays: list[Any]) -> list[Any]:
        parts: list[Any] = ["["]
        for k, a in enumerate(arrays):
            parts += ([","] if k else []) + [a]
        return parts + ["]"]

    def join(self, parts: list[Any]) -> "_Parts":
        return _Parts(parts)


class _Parts:
    """A JSON message of every tick as its pieces (literal text and columns of text), joined only
    once, straight into the MCAP records (one pass over the bytes)."""

    def __init__(self, parts: list[Any]) -> None:
        merged: list[Any] = []
        for part in parts:  # adjacent literals as one
            if isinstance(part, str) and merged and isinstance(merged[-1], str):
                merged[-1] += part
            else:
                merged.append(part)
        self.parts = merged

    def joined(self) -> Any:
        import pyarrow.compute as pc

        return pc.binary_join_element_wise(*self.parts, "")

    def lengths(self, n: int) -> np.ndarray:
        import pyarrow.compute as pc

        total = np.zeros(n, dtype=np.int64)
        for part in self.parts:
            total += len(part.encode()) if isinstance(part, str) else pc.binary_length(part).to_numpy()
        return total

    def binary(self) -> list[Any]:
        import pyarrow as pa

        return [pa.scalar(p.encode(), pa.large_binary()) if isinstance(p, str) else p.cast(pa.large_binary())
                for p in self.parts]


def _messages(columns: Mapping[str, np.ndarray], bins: int, index: list[int], start: float, end: float,
              names: list[str]) -> dict[str, tuple[np.ndarray, Any]]:
    """topic -> (the ticks it has a message on (bool mask), the JSON message of every tick)."""
    j = _Json()
    n = len(columns["time"])
    ns = np.round(columns["time"] * 1e9).astype(np.int64)
    stamp = ['{"timestamp":{"sec":', j.text(ns // 1_000_000_000), ',"nsec":', j.text(ns % 1_000_000_000), "},"]
    half = columns["theta"] / 2.0
    pose = ['"frame_id":"world","pose":{"position":{"x":', j.text(columns["x"]), ',"y":', j.text(columns["y"]),
            ',"z":0},"orientation":{"x":0,"y":0,"z":', j.text(np.sin(half)), ',"w":', j.text(np.cos(half)), "}}"]
    range_names = _columns(columns, "range")
    ranges = [j.text(columns[c]) for c in range_names]
    zero = j.text(np.zeros(n))
    scan_bins: list[Any] = [zero] * bins
    for i, b in enumerate(index):
        scan_bins[b] = ranges[i]
    intensity = ["0"] * bins
    for b in index:
        intensity[b] = "1"
    scan = [',"start_angle":' + repr(start) + ',"end_angle":' + repr(end) + ',"ranges":', *j.list(scan_bins),
            ',"intensities":[' + ",".join(intensity) + "]}"]
    action = columns["action"]
    action_names = np.array([*names, "none"], dtype=object)[np.where((action >= 0) & (action < len(names)), action, len(names))]
    behavior = [*stamp]
    for k, key in enumerate(("command", "demonstrated", "intended", "alternative")):
        behavior += [("" if k == 0 else ",") + f'"{key}":', j.text(columns[key])]
    behavior += [',"teaching":', j.text(columns["teaching"]), ',"predicted":', j.text(columns["predicted"]),
                 ',"action":', j.text(action), ',"action_name":"', j.text(action_names.astype(str)), '","collisions":',
                 j.text(columns["collisions"]), ',"states":', *j.list([j.text(columns[c]) for c in _columns(columns, "state")]),
                 ',"ranges":', *j.list(ranges)]
    if "asked" in columns and "ask_reason" in columns:  # runs with an ask rule (design.md §4.12)
        behavior += [',"asked":', j.text(columns["asked"]), ',"ask_reason":', j.text(columns["ask_reason"])]
    behavior.append("}")
    belief = [*stamp, '"prior":', *j.list([j.text(columns[c]) for c in _columns(columns, "prior")]),
              ',"belief":', *j.list([j.text(columns[c]) for c in _columns(columns, "belief")]), "}"]
    taught = columns["demonstrated"] >= 0
    evidence = [*stamp, '"demonstrated":', j.text(columns["demonstrated"]), ',"prior_kept":',
                j.text(columns["prior_kept"]), ',"prior_change":', j.nullable(columns["prior_change"]),
                ',"kept":', *j.list([j.text(columns[c]) for c in _columns(columns, "kept")]),
                ',"change":', *j.list([j.nullable(columns[c]) for c in _columns(columns, "change")]), "}"]
    every = np.ones(n, dtype=bool)
    return {"/robot/pose": (every, j.join([*stamp, *pose, "}"])),
            "/robot/scan": (every, j.join([*stamp, *pose, *scan])),
            "/rapidadapt/behavior": (every, j.join(behavior)),
            "/rapidadapt/belief": (every, j.join(belief)),
            "/rapidadapt/evidence": (taught, j.join(evidence))}


class _PackedIndex:
    """A MessageIndex record already packed (the mcap writer calls write(stream))."""

    def __init__(self, blob: bytes) -> None:
        self.blob = blob

    def write(self, stream: Any) -> None:
        stream.write(self.blob)


class _BulkChunk:
    """Stands in for the mcap writer's chunk builder for one chunk built in bulk."""

    def __init__(self, data: bytes, count: int, start: int, end: int, indices: dict[int, _PackedIndex]) -> None:
        self.data, self.num_messages = data, count
        self.message_start_time, self.message_end_time = start, end
        self.message_indices = indices
        self.count = len(data)

    def end(self) -> bytes:
        return self.data

    def reset(self) -> None:
        pass


_RECORD = np.dtype([("op", "u1"), ("length", "<u8"), ("channel", "<u2"), ("sequence", "<u4"), ("log_time", "<u8"),
                    ("publish_time", "<u8")])  # an MCAP Message record's 31-byte header


def _add_bulk(writer: Any, channels: list[int], ns: np.ndarray, data: list[Any], masks: list[np.ndarray],
              chunk_size: int, bulk: bool = True) -> None:
    """Adds the messages of every tick k (channel c: data[c][k] where masks[c][k]) in tick order,
    in chunks of about chunk_size bytes. The records are packed by numpy and Arrow and handed to
    the writer's own chunk finalization (compression, CRC, chunk index, statistics), with message
    indexes packed here; a writer without those internals gets one add_message call per message."""
    import pyarrow as pa
    import pyarrow.compute as pc

    n = len(ns)
    finalize = getattr(writer, "_Writer__finalize_chunk", None)
    statistics = getattr(writer, "_Writer__statistics", None)
    builder = getattr(writer, "_Writer__chunk_builder", None)
    if not bulk or finalize is None or statistics is None or builder is None:
        items = [d.joined().to_pylist() for d in data]
        sequence = [0] * len(channels)
        for k, t in enumerate(ns.tolist()):
            for c, channel in enumerate(channels):
                if masks[c][k]:
                    writer.add_message(channel, t, items[c][k].encode(), t, sequence[c])
                    sequence[c] += 1
        return
    empty = pa.scalar(b"", pa.large_binary())  # 64-bit offsets: a log of any length
    sizes = np.zeros((n, len(channels)), dtype=np.int64)
    parts = []
    for c, (channel, message, mask) in enumerate(zip(channels, data, masks)):
        lengths = message.lengths(n)
        header = np.zeros(n, dtype=_RECORD)
        header["op"], header["length"], header["channel"] = 0x05, lengths + 22, channel
        header["sequence"] = np.maximum(np.cumsum(mask) - 1, 0)
        header["log_time"], header["publish_time"] = ns, ns
        head = pa.Array.from_buffers(pa.binary(_RECORD.itemsize), n, [None, pa.py_buffer(header.tobytes())])
        head = head.cast(pa.large_binary())
        if mask.all():
            parts += [head, *message.binary()]
        else:
            keep = pa.array(mask)
            payload = message.joined().cast(pa.large_binary())
            parts += [pc.if_else(keep, head, empty), pc.if_else(keep, payload, empty)]
        sizes[:, c] = np.where(mask, lengths + 9 + 22, 0)
    ticks = pc.binary_join_element_wise(*parts, empty)  # every tick's records, back to back
    values = ticks.buffers()[2]
    base = int(np.frombuffer(ticks.buffers()[1], dtype=np.int64)[ticks.offset]) if n else 0
    starts = np.concatenate([[0], np.cumsum(sizes.sum(axis=1))])  # each tick's first byte
    within = np.cumsum(sizes, axis=1) - sizes                      # each record's offset in its tick
    chunk_of = starts[:-1] // max(1, chunk_size)
    bounds = [0, *(np.flatnonzero(np.diff(chunk_of)) + 1).tolist(), n]
    entry = np.dtype([("t", "<u8"), ("o", "<u8")])
    index_head = np.dtype([("op", "u1"), ("length", "<u8"), ("channel", "<u2"), ("bytes", "<u4")])
    for a, b in zip(bounds[:-1], bounds[1:]):
        if a == b:
            continue
        chunk = values[base + int(starts[a]):base + int(starts[b])].to_pybytes()
        indices, count = {}, 0
        for c, channel in enumerate(channels):
            mask = masks[c][a:b]
            k = int(mask.sum())
            if not k:
                continue
            entries = np.empty(k, dtype=entry)
            entries["t"] = ns[a:b][mask]
            entries["o"] = (starts[a:b] - starts[a] + within[a:b, c])[mask]
            head = np.zeros(1, dtype=index_head)
            head["op"], head["length"], head["channel"], head["bytes"] = 0x04, 6 + 16 * k, channel, 16 * k
            indices[channel] = _PackedIndex(head.tobytes() + entries.tobytes())
            statistics.channel_message_counts[channel] += k
            count += k
        start, end = int(ns[a:b].min()), int(ns[a:b].max())
        writer._Writer__chunk_builder = _BulkChunk(chunk, count, start, end, indices)
        try:
            finalize()
        finally:
            writer._Writer__chunk_builder = builder
        statistics.message_start_time = start if statistics.message_count == 0 else \
            min(statistics.message_start_time, start)
        statistics.message_end_time = max(statistics.message_end_time, end)
        statistics.message_count += count


def export_mcap(source: LogLike, path: str | os.PathLike[str], spec: Mapping[str, Any] | None = None,
                compression: str = "zstd", chunk_size: int = 4 * 1024 * 1024, bulk: bool = True) -> Path:
    """Writes the run's log as MCAP (module doc for the channels); returns the path. compression:
    zstd, lz4 or none. bulk=False adds the messages one by one through mcap's Writer.add_message
    (about 20 times slower; the same messages)."""
    from mcap.writer import CompressionType, Writer

    columns, spec = load_run(source, spec)
    world = _scenario_world(spec)
    angles = list(world.config.sensors.angles_deg)
    start, end, bins, index, exact = scan_layout(angles)
    n = len(columns["time"])
    names = [runs.behavior_name(b) for b in range(int(spec["learner"]["behaviors"]))]
    kinds = {"zstd": CompressionType.ZSTD, "lz4": CompressionType.LZ4, "none": CompressionType.NONE}
    if compression not in kinds:
        raise ValueError(f"compression '{compression}' is unknown: allowed are {', '.join(kinds)}")
    messages = _messages(columns, bins, index, start, end, names) if n else {}
    ns = np.round(columns["time"] * 1e9).astype(np.int64)
    first = int(ns[0]) if n else 0
    path = Path(path)
    with open(path, "wb") as f:
        writer = Writer(f, compression=kinds[compression], chunk_size=chunk_size)
        writer.start(profile="", library=f"rapidadapt {core.__version__}")
        schema_ids = {name: writer.register_schema(name=name, encoding="jsonschema", data=data)
                      for name, data in SCHEMAS.items()}
        ch = {topic: writer.register_channel(topic=topic, message_encoding="json", schema_id=schema_ids[schema])
              for topic, schema in CHANNEL_SCHEMAS.items()}
        writer.add_metadata("rapidadapt", {"scenario": json.dumps(spec, sort_keys=True), "behaviors": json.dumps(names),
                                           "sensor_angles_deg": json.dumps(angles), "scan_exact": json.dumps(exact),
                                           "ticks": str(n)})
        writer.add_message(ch["/arena"], log_time=first, data=_arena_message(world, first), publish_time=first,
                           sequence=0)
        writer.flush()
        if messages:
            topics = list(messages)
            _add_bulk(writer, [ch[t] for t in topics], ns, [messages[t][1] for t in topics],
                      [messages[t][0] for t in topics], chunk_size, bulk)
        writer.finish()
    return path


# --- Parquet ---------------------------------------------------------------------------------
PARQUET_EXTRA = ("index", "frame_index", "episode_index", "timestamp", "observation.state")


def parquet_table(source: LogLike, spec: Mapping[str, Any] | None = None) -> Any:
    """The log as a pyarrow Table (module doc for the columns)."""
    import pyarrow as pa

    columns = log_table(source)
    n = len(columns["time"]) if "time" in columns else 0
    arrays = {name: pa.array(values) for name, values in columns.items()}
    ticks = np.arange(n, dtype=np.int64)
    arrays["index"] = pa.array(ticks)
    arrays["frame_index"] = pa.array(ticks)
    arrays["episode_index"] = pa.array(np.zeros(n, dtype=np.int64))
    arrays["timestamp"] = pa.array(np.asarray(columns["time"], dtype=np.float32))
    range_names = [c for c in columns if c.startswith("range") and c[5:].isdigit()]
    flat = np.column_stack([columns[c] for c in range_names]).astype(np.float32).reshape(-1) if range_names else \
        np.zeros(0, np.float32)
    arrays["observation.state"] = pa.FixedSizeListArray.from_arrays(pa.array(flat), max(1, len(range_names))) \
        if range_names else pa.nulls(n)
    metadata = {"rapidadapt.columns": __doc__.split("Parquet (``log.parquet``): ", 1)[1].strip()}
    if spec is not None:
        metadata["rapidadapt.scenario"] = json.dumps(dict(spec), sort_keys=True)
    return pa.table(arrays, metadata=metadata)


def export_parquet(source: LogLike, path: str | os.PathLike[str], spec: Mapping[str, Any] | None = None) -> Path:
    """Writes the run's log as Parquet, one row per tick (module doc for the columns); returns the path."""
    import pyarrow.parquet as pq

    if spec is None and not isinstance(source, Mapping):
        scenario = log_path(source).parent / "scenario.json"
        spec = json.loads(scenario.read_text()) if scenario.is_file() else None
    path = Path(path)
    pq.write_table(parquet_table(source, spec), path, compression="zstd")
    return path


def export(run_dir: str | os.PathLike[str], format: str = "mcap", out: str | os.PathLike[str] | None = None) -> Path:
    """Exports a run folder (``rapidadapt run --out DIR``: log.csv, scenario.json) as ``format``
    (mcap or parquet) to ``out`` (default DIR/log.mcap or DIR/log.parquet); returns the path."""
    if format not in FORMATS:
        raise ValueError(f"format '{format}' is unknown: allowed are {', '.join(FORMATS)}")
    folder = log_path(run_dir).parent
    target = Path(out) if out is not None else folder / f"log.{format}"
    if format == "mcap":
        return export_mcap(run_dir, target)
    return export_parquet(run_dir, target)
