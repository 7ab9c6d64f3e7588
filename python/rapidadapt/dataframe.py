"""The tick log as flat typed columns, and as a pandas DataFrame (``ra.to_dataframe``).

One column per scalar field and one per element of an array field, named as in ``log.csv``
(``runs.log_columns``): ``time``, ``x, y, theta`` (pose), ``range0..n-1``, ``state0..n-1``,
``command``, ``demonstrated``, ``intended``, ``alternative``, ``teaching``, ``prior_kept``,
``prior_change``, ``kept0..n-1``, ``change0..n-1``, ``prior0..m-1``, ``belief0..m-1``,
``predicted``, ``action``, ``collisions`` (design.md §7, "The log"), and ``asked``, ``ask_reason``
in the logs of runs with an ask rule (design.md §4.12), with these dtypes:

=====================================================  ========  =====================================
columns                                                dtype     meaning of special values
=====================================================  ========  =====================================
time, x, y, theta, range*, prior_change, change*,      float64   NaN: not evaluated (no datum)
prior*, belief*
state*, command, demonstrated, intended, alternative,  int32     -1: none
predicted, action, ask_reason
teaching, prior_kept, kept*, asked                     bool
collisions                                             int64     cumulative count
=====================================================  ========  =====================================

The same columns, from the dict of ``ControlLoop.run``/``run_ticks``/``step`` or from a run folder's
``log.csv``, have the same dtypes; the export to Parquet (``rapidadapt.export``) writes them.
"""
from __future__ import annotations

import os
from pathlib import Path
from typing import Any, Mapping, Union

import numpy as np

from .experiments import runs

LogLike = Union[Mapping[str, Any], str, "os.PathLike[str]"]

_FLOAT_FIELDS = ("time", "pose", "ranges", "prior_change", "change", "prior", "belief")
_INT_FIELDS = ("states", "command", "demonstrated", "intended", "alternative", "predicted", "action", "ask_reason")
_BOOL_FIELDS = ("teaching", "prior_kept", "kept", "asked")
_INT64_FIELDS = ("collisions",)


def field_dtype(field: str) -> np.dtype | None:
    """The dtype of a log field's columns (None: a field this table does not know, kept as it is)."""
    if field in _FLOAT_FIELDS:
        return np.dtype(np.float64)
    if field in _INT_FIELDS:
        return np.dtype(np.int32)
    if field in _BOOL_FIELDS:
        return np.dtype(np.bool_)
    if field in _INT64_FIELDS:
        return np.dtype(np.int64)
    return None


def log_path(source: str | os.PathLike[str]) -> Path:
    """A run folder (``rapidadapt run --out DIR``) or a log CSV file -> the CSV file."""
    path = Path(source)
    if path.is_dir():
        path = path / "log.csv"
    if not path.is_file():
        raise FileNotFoundError(f"{source}: no log here: give a run folder with log.csv (rapidadapt run --out DIR) "
                                f"or a log.csv file")
    return path


def column_dtype(name: str) -> np.dtype | None:
    """The dtype of a flat column (``x``, ``state3``, ``belief0``, ``prior_kept``, ...)."""
    if name in ("x", "y", "theta"):
        return np.dtype(np.float64)
    for field, prefix in runs.LOG_MATRICES.items():
        if isinstance(prefix, str) and name.startswith(prefix) and name[len(prefix):].isdigit():
            return field_dtype(field)
    return field_dtype(name)


def _read_csv_columns(path: Path) -> dict[str, np.ndarray] | None:
    """log.csv as flat columns in the file's order, read by pyarrow's CSV reader (exact for the
    %.17g numbers, several times faster than numpy's); None without pyarrow."""
    try:
        import pyarrow as pa
        import pyarrow.csv as pa_csv
    except ImportError:
        return None
    with open(path) as f:
        names = f.readline().strip().split(",")
    table = pa_csv.read_csv(path, convert_options=pa_csv.ConvertOptions(column_types={n: pa.float64() for n in names}))
    return {name: table.column(name).to_numpy() for name in names}


def load_log(source: LogLike) -> dict[str, np.ndarray]:
    """The log's fields (one numpy array per field) from a dict or a run folder / log.csv."""
    if isinstance(source, Mapping):
        return {k: np.asarray(v) for k, v in source.items()}
    return runs.read_log_csv(log_path(source))


def log_table(source: LogLike) -> dict[str, np.ndarray]:
    """The flat typed columns (module doc), in the order of ``log.csv``."""
    if not isinstance(source, Mapping):
        flat = _read_csv_columns(log_path(source))
        if flat is not None:
            return {name: _typed(name, column, column_dtype(name)) for name, column in flat.items()}
    log = load_log(source)
    order: list[str] | None = None
    if not isinstance(source, Mapping):
        with open(log_path(source)) as f:
            order = f.readline().strip().split(",")
    lengths = {k: len(v) for k, v in log.items()}
    if len(set(lengths.values())) > 1:
        raise ValueError(f"the log's fields have different lengths: {lengths}")
    columns: dict[str, np.ndarray] = {}
    for field, values in log.items():
        values = np.asarray(values)
        dtype = field_dtype(field)
        if values.ndim > 2:
            raise ValueError(f"log field '{field}' has {values.ndim} dimensions: give 1-D or 2-D arrays")
        for name, column in runs.log_columns({field: values}).items():
            columns[name] = _typed(name, np.asarray(column), dtype)
    if order is not None:  # the CSV's column order (read_log_csv groups the fields)
        columns = {name: columns[name] for name in [*(c for c in order if c in columns),
                                                     *(c for c in columns if c not in order)]}
    return columns


def _typed(name: str, column: np.ndarray, dtype: np.dtype | None) -> np.ndarray:
    if dtype is not None and column.dtype != dtype:
        if dtype.kind in "ib" and column.dtype.kind == "f":
            if not np.all(np.isfinite(column)) or np.any(column != np.round(column)):
                raise ValueError(f"log column '{name}' holds non-integers: it should be {dtype}")
        column = column.astype(dtype)
    return np.ascontiguousarray(column)


def to_dataframe(log: LogLike) -> "Any":
    """The log as a pandas DataFrame: one row per tick (index ``tick``), one column per scalar field
    and one per element of the array fields (``x, y, theta``, ``state0..7``, ``belief0..m-1``, ...),
    with the dtypes of the module doc. ``log`` is the dict from ``ControlLoop.run`` (or
    ``run_ticks``/``step``/``drain``), a run folder (``rapidadapt run --out DIR``) or a log.csv file.

    (``pd.DataFrame(loop.run(...))`` fails: pose, ranges, states, ... are 2-D arrays.)"""
    import pandas as pd

    columns = log_table(log)
    n = len(next(iter(columns.values()))) if columns else 0
    frame = pd.DataFrame(columns, index=pd.RangeIndex(n, name="tick"), copy=False)
    return frame
