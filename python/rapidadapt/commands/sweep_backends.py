"""Where `rapidadapt sweep` runs its runs: `--backend processes|threads|dask`.

- ``processes`` (default): a spawn-context multiprocessing pool of ``--jobs`` worker processes.
- ``threads``: a thread pool of ``--jobs`` threads in this process. The C++ run releases the GIL
  (``ControlLoop.run_ticks``), so threads run on all cores.
- ``dask``: a ``dask.distributed`` cluster: ``--scheduler tcp://HOST:PORT`` connects to a running
  one (its workers need rapidadapt installed); without an address a ``LocalCluster`` of ``--jobs``
  single-threaded worker processes on this machine (loopback only).

Every backend calls the same task on the same payloads and the results are put back in payload
order, so the tables do not depend on the backend or on ``--jobs``.
"""
from __future__ import annotations

import json
import math
import multiprocessing
from typing import Any, Callable, Mapping, Sequence

import numpy as np

BACKENDS = ("processes", "threads", "dask")
UNITS = {"processes": "process(es)", "threads": "thread(s)", "dask": "dask worker(s)"}

Task = Callable[[Any], tuple[int, Any]]


def run_tasks(task: Task, payloads: Sequence[Any], backend: str, jobs: int, scheduler: str | None,
              done: Callable[[int, Any], None]) -> None:
    """Calls task(payload) -> (index, result) for every payload, on the backend; done(index, result)
    in this thread as each finishes (in any order)."""
    if backend not in BACKENDS:
        raise ValueError(f"--backend '{backend}' is unknown: allowed are {', '.join(BACKENDS)}")
    if scheduler is not None and backend != "dask":
        raise ValueError(f"--scheduler is for --backend dask (the backend is {backend}): add --backend dask")
    if backend == "dask":
        _dask(task, payloads, jobs, scheduler, done)
    elif jobs <= 1 or len(payloads) <= 1:
        for payload in payloads:
            done(*task(payload))
    elif backend == "threads":
        from concurrent.futures import ThreadPoolExecutor, as_completed

        with ThreadPoolExecutor(max_workers=min(jobs, len(payloads)), thread_name_prefix="sweep") as pool:
            for future in as_completed([pool.submit(task, p) for p in payloads]):
                done(*future.result())
    else:
        context = multiprocessing.get_context("spawn")
        with context.Pool(processes=min(jobs, len(payloads))) as pool:
            for index, result in pool.imap_unordered(task, payloads, chunksize=1):
                done(index, result)


def _dask(task: Task, payloads: Sequence[Any], jobs: int, scheduler: str | None,
          done: Callable[[int, Any], None]) -> None:
    try:
        from dask.distributed import Client, LocalCluster, as_completed
    except ImportError:
        raise ValueError("--backend dask needs dask.distributed: pip install 'rapidadapt[cluster]'") from None
    cluster = None
    try:
        if scheduler is None:
            cluster = LocalCluster(n_workers=max(1, min(jobs, len(payloads))), threads_per_worker=1, processes=True,
                                   host="127.0.0.1", dashboard_address=None)
            client = Client(cluster)
        else:
            try:
                client = Client(scheduler, timeout="20s")
            except OSError as e:
                raise ValueError(f"--scheduler {scheduler}: cannot reach the dask scheduler ({e})") from None
        with client:
            futures = client.map(task, list(payloads), pure=False)
            for future in as_completed(futures):
                done(*future.result())
                future.release()
    finally:
        if cluster is not None:
            cluster.close()


def run_switches(spec: Mapping[str, Any], samples_per_s: float = 4.0) -> list[Any]:
    """The switch measures of one run: ``runs.run_spec(spec).switches``, computed with less Python.

    For a learner with a sensor model (policy, state) run_spec stops the loop samples_per_s times a simulated second to sample
    the CPTs and store sizes for plots; a sweep needs only the stored data at the end of each
    period, i.e. at the end of the sampling chunk holding the period's last tick. This runs the
    loop straight to those points, so nearly all the time is spent in C++ without the GIL (the
    threads backend scales), and gives the same measures (tests/python/test_sweep_backends.py)."""
    from ..experiments import runs
    from .. import _core as core

    if spec["learner"]["kind"] not in ("policy", "state"):  # no sensor model: run_spec is one run already
        return runs.run_spec(spec, samples_per_s=samples_per_s).switches
    rate = float(spec["rate_hz"])
    ticks = int(round(float(spec["duration_s"]) * rate))
    if ticks == 0:
        return runs.run_spec(spec, samples_per_s=samples_per_s).switches
    scenario = core.Scenario.from_json(json.dumps(spec), str(spec.get("name", "<spec>")))
    loop, learner = scenario.loop, scenario.learner
    chunk = max(1, int(round(rate / samples_per_s)))  # run_spec's sampling chunk
    points = sorted({min(ticks, ((p.end - 1) // chunk + 1) * chunk) for p in runs.periods(spec, ticks)} | {ticks})
    kept = np.full(ticks, math.nan)
    parts, done = [], 0
    for point in points:
        parts.append(loop.run_ticks(point - done))
        kept[done:point] = learner.stored
        done = point
    log = {key: np.concatenate([p[key] for p in parts]) for key in parts[0]}
    return runs.measure(spec, log, kept)


def worker_count(backend: str, jobs: int, runs: int, scheduler: str | None) -> str:
    """For the "N runs on ..." line."""
    if backend == "dask" and scheduler is not None:
        return f"the dask cluster at {scheduler}"
    return f"{min(jobs, runs) if runs else jobs} {UNITS[backend]}"
