"""Resumable sweeps: run many simulation jobs, locally or on Dask, never losing a run.

A *job* is a mapping of its complete input (material, geometry, seed, ...); its key is
the SHA-256 of that input in canonical JSON together with the engine version
(:func:`job_key`), so the same input always maps to the same key and a changed input or
engine never reuses an old result. A *simulator* is any picklable callable
``simulator(params: dict) -> dict``: scalar values (int, float, bool, str) become columns
of the result table, arrays are saved in one file per run.

The :class:`ResultStore` is a directory::

    store/records/<key>.json   one record per job: status, params, scalar results, error,
                               attempts, runtime [s]; written atomically (tmp + rename)
    store/runs/<key>.npz       the arrays of a run (time series, final states), if any
    store/results.parquet      the table of all records, rebuilt from the records

Because a record is written (atomically) the moment its job ends, an interrupted sweep
(Ctrl-C, a killed worker, a reboot) loses at most the jobs that were running, and a
re-run of the same sweep skips every job whose record says ``ok``: none runs twice. A
job that raises is recorded with its error and retried once (``retries=1``); if it
fails again it stays in the store as ``failed`` with both errors, and the sweep report
lists it: nothing is dropped silently. A deterministic failure (an
:class:`~wheelloader.errors.InputError`: a bad geometry, a value out of range) is not
retried, since the same input fails the same way. Every attempt's error is kept in the
record (``errors``, also across a resumed sweep).

Shutdown: SIGTERM is turned into :class:`SweepInterrupted` (a ``KeyboardInterrupt``, as
Ctrl-C is) while a sweep runs; pool workers ignore SIGINT, so on either signal the
parent records the runs that have already finished, terminates the workers, rewrites
the table and raises: no worker is left running, no finished run is lost, and a re-run
resumes with the rest.

Execution: ``workers=1`` runs in this process; more workers use a local process pool
(``spawn``) sized so ``workers * threads_per_worker`` never exceeds the cores, each
worker limiting numba to its share of threads (``NUMBA_NUM_THREADS`` set before numba
loads). ``scheduler="local"`` starts a ``dask.distributed.LocalCluster``;
``scheduler="tcp://host:8786"`` connects to a running Dask scheduler; a
``distributed.Client`` may be passed as well. The store is always written by the
process that calls :func:`run_sweep`, so workers need no shared file system. A Dask
scheduler runs the code it is sent (pickled tasks, and it may send code back): connect
only to a scheduler you control.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import signal
import threading
import time
import traceback
from collections.abc import Callable, Iterable, Mapping, Sequence
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .. import __version__
from ..errors import InputError
from ..results import Result

__all__ = [
    "ENGINE_VERSION",
    "Job",
    "ResultStore",
    "SweepReport",
    "job_key",
    "plan_workers",
    "run_sweep",
    "available_cores",
    "SweepInterrupted",
]


class SweepInterrupted(KeyboardInterrupt):
    """A sweep stopped by SIGINT or SIGTERM after saving its finished runs; ``signum`` says which."""

    def __init__(self, signum: int = signal.SIGINT, message: str = "") -> None:
        self.signum = signum
        super().__init__(message or f"sweep interrupted by {signal.Signals(signum).name}")

ENGINE_VERSION = f"wheelloader-{__version__}"

Simulator = Callable[[dict], Mapping[str, Any]]


def _canonical(obj: Any) -> Any:
    """JSON-ready canonical form: sorted mappings, lists for tuples/arrays, floats by repr."""
    if isinstance(obj, Mapping):
        return {str(k): _canonical(v) for k, v in sorted(obj.items(), key=lambda kv: str(kv[0]))}
    if isinstance(obj, (list, tuple)):
        return [_canonical(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return [_canonical(v) for v in obj.tolist()]
    if isinstance(obj, (np.floating, float)):
        value = float(obj)
        if not math.isfinite(value):
            raise InputError(field="job input", value=value, allowed="finite numbers only")
        return float(repr(value)) if value != 0 else 0.0  # -0.0 and 0.0 are the same input
    if isinstance(obj, (np.integer,)):
        return int(obj)
    if isinstance(obj, (np.bool_,)):
        return bool(obj)
    if obj is None or isinstance(obj, (str, int, bool)):
        return obj
    raise InputError(field="job input", value=type(obj).__name__,
                     allowed="JSON-like values (mappings, lists, numbers, strings)")


def job_key(inputs: Mapping[str, Any], engine_version: str = ENGINE_VERSION) -> str:
    """SHA-256 (hex, 64 characters) of the complete job input plus the engine version."""
    text = json.dumps({"engine": engine_version, "input": _canonical(inputs)}, sort_keys=True,
                      separators=(",", ":"))
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


@dataclass(frozen=True)
class Job:
    """One simulation job: its complete input ``params`` and an optional human ``label``."""

    params: dict
    label: str = ""
    engine_version: str = ENGINE_VERSION
    key: str = field(init=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "params", dict(_canonical(self.params)))
        object.__setattr__(self, "key", job_key(self.params, self.engine_version))


def available_cores() -> int:
    """CPU cores this process may use (affinity mask where the OS has one)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - macOS/Windows
        return max(1, os.cpu_count() or 1)


def plan_workers(n_jobs: int, cores: int | None = None, threads_per_job: int = 1) -> tuple[int, int]:
    """Workers and numba threads per worker for ``n_jobs`` on ``cores``.

    One worker per ``threads_per_job`` cores (at most one per job); when there are fewer
    jobs than that, the spare cores go to the workers as extra threads. Always
    ``workers * threads <= cores`` (no oversubscription) and both are >= 1.
    """
    cores = available_cores() if cores is None else int(cores)
    if cores < 1:
        raise InputError(field="cores", value=cores, allowed="must be >= 1")
    if threads_per_job < 1:
        raise InputError(field="threads_per_job", value=threads_per_job, allowed="must be >= 1")
    workers = max(1, min(max(n_jobs, 1), cores // threads_per_job))
    threads = max(1, min(cores, max(threads_per_job, cores // workers)))
    return workers, threads


# ----------------------------------------------------------------------------- store
class ResultStore:
    """A directory of job records (JSON), run files (npz) and a Parquet table of results."""

    TABLE = "results.parquet"

    def __init__(self, directory: str | Path) -> None:
        self.directory = Path(directory)
        self.records_dir = self.directory / "records"
        self.runs_dir = self.directory / "runs"
        self.records_dir.mkdir(parents=True, exist_ok=True)
        self.runs_dir.mkdir(parents=True, exist_ok=True)

    # records -----------------------------------------------------------------
    def _record_path(self, key: str) -> Path:
        return self.records_dir / f"{key}.json"

    def get(self, key: str) -> dict | None:
        """The record of job ``key``, or None if it never ran."""
        path = self._record_path(key)
        if not path.exists():
            return None
        return json.loads(path.read_text(encoding="utf-8"))

    def records(self) -> list[dict]:
        """All records, sorted by finish time."""
        out = [json.loads(p.read_text(encoding="utf-8")) for p in self.records_dir.glob("*.json")]
        return sorted(out, key=lambda r: (r.get("finished_at", 0.0), r["key"]))

    def keys(self, status: str | None = None) -> set[str]:
        """Keys of the stored records, optionally only those with ``status``."""
        return {r["key"] for r in self.records() if status is None or r["status"] == status}

    def put(self, record: dict, arrays: Mapping[str, np.ndarray] | None = None) -> None:
        """Store one record (atomically: a crash leaves the old record or the new one)."""
        key = record["key"]
        if arrays:
            tmp = self.runs_dir / f".{key}.tmp.npz"
            np.savez_compressed(tmp, **{k: np.asarray(v) for k, v in arrays.items()})
            os.replace(tmp, self.runs_dir / f"{key}.npz")
            record = {**record, "run_file": f"runs/{key}.npz"}
        tmp = self.records_dir / f".{key}.tmp"
        tmp.write_text(json.dumps(record, sort_keys=True), encoding="utf-8")
        os.replace(tmp, self._record_path(key))

    def load_arrays(self, key: str) -> dict[str, np.ndarray]:
        """The arrays saved with job ``key`` (empty if none)."""
        path = self.runs_dir / f"{key}.npz"
        if not path.exists():
            return {}
        with np.load(path) as data:
            return {k: data[k] for k in data.files}

    # table -------------------------------------------------------------------
    def table(self):
        """All records as a pandas DataFrame: key, status, attempts, runtime_s, error,
        ``param.<name>`` for each input and one column per scalar result."""
        import pandas as pd

        rows = []
        for r in self.records():
            row = {"key": r["key"], "label": r.get("label", ""), "status": r["status"],
                   "attempts": r["attempts"], "runtime_s": r.get("runtime_s", float("nan")),
                   "error": r.get("error", "")}
            for k, v in _flatten(r.get("params", {}), "param.").items():
                row[k] = v
            row.update(r.get("results", {}))
            rows.append(row)
        return pd.DataFrame(rows)

    def write_table(self) -> Path:
        """Rebuild ``results.parquet`` from the records (atomically) and return its path."""
        df = self.table()
        path = self.directory / self.TABLE
        tmp = self.directory / f".{self.TABLE}.tmp"
        df.to_parquet(tmp, index=False)
        os.replace(tmp, path)
        return path


def _flatten(d: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    out: dict[str, Any] = {}
    for k, v in d.items():
        if isinstance(v, Mapping):
            out.update(_flatten(v, f"{prefix}{k}."))
        elif isinstance(v, list):
            out[f"{prefix}{k}"] = json.dumps(v)
        else:
            out[f"{prefix}{k}"] = v
    return out


# ----------------------------------------------------------------------------- execution
def _limit_threads(threads: int) -> None:
    """Limit numba/BLAS threads in a fresh worker (before numba is imported there)."""
    for var in ("NUMBA_NUM_THREADS", "OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ[var] = str(threads)


def _split_results(results: Mapping[str, Any]) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    scalars: dict[str, Any] = {}
    arrays: dict[str, np.ndarray] = {}
    for k, v in results.items():
        if isinstance(v, np.ndarray) and v.ndim > 0:
            arrays[k] = v
        elif isinstance(v, (list, tuple)):
            arrays[k] = np.asarray(v)
        else:
            scalars[k] = _canonical(v) if not isinstance(v, float) or math.isfinite(v) else None
    return scalars, arrays


def execute_job(simulator: Simulator, params: dict, threads: int | None = None) -> dict:
    """Run one job and capture its outcome; never raises for an error of the simulation.

    Returns ``{"ok": bool, "results": dict, "arrays": dict, "error": str, "runtime_s": s}``.
    KeyboardInterrupt and SystemExit propagate (an interrupt is not a failed job).
    """
    if threads is not None:
        try:
            import sys

            if "numba" in sys.modules:
                import numba

                numba.set_num_threads(max(1, min(int(threads), numba.config.NUMBA_NUM_THREADS)))
        except Exception:  # noqa: BLE001 - a thread limit is an optimisation, not a requirement
            pass
    start = time.perf_counter()
    try:
        results = simulator(dict(params))
        if not isinstance(results, Mapping):
            raise TypeError(f"simulator returned {type(results).__name__}, expected a mapping")
        scalars, arrays = _split_results(results)
        return {"ok": True, "results": scalars, "arrays": arrays, "error": "",
                "runtime_s": time.perf_counter() - start}
    except Exception as exc:  # noqa: BLE001 - every failure is recorded, never swallowed
        tb = traceback.format_exception_only(type(exc), exc)[-1].strip()
        # an InputError fails the same way on every attempt: not worth a retry
        return {"ok": False, "results": {}, "arrays": {}, "error": tb,
                "runtime_s": time.perf_counter() - start, "deterministic": isinstance(exc, InputError)}


def _pool_worker_init(threads: int) -> None:
    _limit_threads(threads)
    # Ctrl-C reaches the whole process group: the parent alone decides, then terminates us
    signal.signal(signal.SIGINT, signal.SIG_IGN)


class _SignalsAsInterrupt:
    """While installed (main thread only), SIGTERM raises :class:`SweepInterrupted` like SIGINT."""

    def __init__(self) -> None:
        self._old: dict[int, Any] = {}

    def install(self) -> None:
        if threading.current_thread() is threading.main_thread():
            for signum in (signal.SIGTERM, signal.SIGINT):
                self._old[signum] = signal.signal(signum, self._raise)

    @staticmethod
    def _raise(signum: int, frame: Any) -> None:
        raise SweepInterrupted(signum)

    def restore(self) -> None:
        for signum, handler in self._old.items():
            signal.signal(signum, handler)
        self._old.clear()


@dataclass(frozen=True)
class SweepReport(Result):
    """What a sweep did. Counts of jobs; ``failed`` lists the keys that failed twice; ``wall_s`` [s].
    ``to_dict()`` leaves the store out."""

    _dict_exclude = ("store",)

    total: int
    skipped: int
    executed: int
    succeeded: int
    retried: int
    failed: list[str]
    wall_s: float
    workers: int
    threads_per_worker: int
    store: ResultStore = field(repr=False)

    def table(self):
        """The store's result table (pandas DataFrame)."""
        return self.store.table()



class _Progress:
    def __init__(self, total: int, enabled: bool, description: str) -> None:
        self._bar = None
        if enabled and total > 0:
            from rich.progress import (
                BarColumn,
                MofNCompleteColumn,
                Progress,
                TextColumn,
                TimeElapsedColumn,
                TimeRemainingColumn,
            )

            self._bar = Progress(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(),
                                 TimeElapsedColumn(), TextColumn("ETA"), TimeRemainingColumn(),
                                 transient=False)
            self._bar.start()
            self._task = self._bar.add_task(description, total=total)

    def advance(self) -> None:
        if self._bar is not None:
            self._bar.advance(self._task)

    def close(self) -> None:
        if self._bar is not None:
            self._bar.stop()


def run_sweep(
    jobs: Iterable[Job | Mapping[str, Any]],
    simulator: Simulator,
    store: ResultStore | str | Path,
    *,
    workers: int | None = None,
    threads_per_worker: int | None = None,
    scheduler: Any = None,
    retries: int = 1,
    rerun_failed: bool = False,
    progress: bool = True,
    description: str = "jobs",
) -> SweepReport:
    """Run every job not yet finished in ``store``; return a :class:`SweepReport`.

    ``jobs`` are :class:`Job` objects or plain input mappings (duplicates are run once).
    ``workers``: 1 = in this process; None = :func:`plan_workers` over the available
    cores with ``threads_per_worker`` (default 1) numba threads each. ``scheduler``:
    None (local), ``"local"`` (a Dask LocalCluster with ``workers`` processes), a Dask
    scheduler address ``"tcp://host:port"`` or a ``distributed.Client``. ``retries``:
    how often a failed job is run again (default once). Jobs that failed ``1 + retries``
    times in an earlier sweep are not re-run unless ``rerun_failed``.
    """
    if retries < 0:
        raise InputError(field="retries", value=retries, allowed="must be >= 0")
    store = store if isinstance(store, ResultStore) else ResultStore(store)
    unique: dict[str, Job] = {}
    for j in jobs:
        job = j if isinstance(j, Job) else Job(dict(j))
        unique.setdefault(job.key, job)
    max_attempts = 1 + retries
    pending: list[tuple[Job, int]] = []  # (job, attempts already made)
    skipped = 0
    errors: dict[str, list[str]] = {}
    for job in unique.values():
        rec = store.get(job.key)
        if rec is not None and rec["status"] != "ok":
            # the errors of earlier attempts (earlier sweeps) stay in the record
            errors[job.key] = list(rec.get("errors") or ([rec["error"]] if rec.get("error") else []))
        if rec is None:
            pending.append((job, 0))
        elif rec["status"] == "ok":
            skipped += 1
        elif rec["status"] == "failed" and not rerun_failed:
            skipped += 1
        else:  # an attempt failed but the sweep stopped before its retry, or rerun_failed
            made = 0 if rec["status"] == "failed" else int(rec["attempts"])
            pending.append((job, made))
    threads_per_job = 1 if threads_per_worker is None else int(threads_per_worker)
    n_workers, threads = plan_workers(len(pending), threads_per_job=threads_per_job)
    if workers is not None:
        if int(workers) < 1:
            raise InputError(field="workers", value=workers, allowed="must be >= 1")
        n_workers = int(workers)
        if threads_per_worker is None:
            threads = max(1, available_cores() // n_workers)

    state = {"executed": 0, "succeeded": 0, "retried": 0, "failed": []}
    bar = _Progress(len(pending), progress, description)
    start = time.perf_counter()

    def finish(job: Job, attempts: int, outcome: dict) -> bool:
        """Record an outcome; True if the job should be run again."""
        state["executed"] += 1
        base = {"key": job.key, "label": job.label, "params": job.params,
                "engine_version": job.engine_version, "attempts": attempts,
                "runtime_s": outcome["runtime_s"], "finished_at": time.time()}
        if outcome["ok"]:
            store.put({**base, "status": "ok", "results": outcome["results"], "error": ""},
                      outcome["arrays"])
            state["succeeded"] += 1
            bar.advance()
            return False
        errors.setdefault(job.key, []).append(outcome["error"])
        again = attempts < max_attempts and not outcome.get("deterministic", False)
        store.put({**base, "status": "error" if again else "failed", "results": {},
                   "error": " | ".join(errors[job.key]), "errors": errors[job.key]})
        if again:
            state["retried"] += 1
        else:
            state["failed"].append(job.key)
            bar.advance()
        return again

    guard = _SignalsAsInterrupt()
    try:
        guard.install()
        if scheduler is not None:
            _run_dask(pending, simulator, scheduler, n_workers, threads, finish)
        elif n_workers == 1:
            queue = list(pending)
            while queue:
                job, made = queue.pop(0)
                if finish(job, made + 1, execute_job(simulator, job.params, threads)):
                    queue.insert(0, (job, made + 1))
        else:
            _run_pool(pending, simulator, n_workers, threads, finish)
    finally:
        guard.restore()
        bar.close()
        with _deferred_signals():  # a second signal must not leave a half-written table
            store.write_table()
    return SweepReport(total=len(unique), skipped=skipped, executed=state["executed"],
                       succeeded=state["succeeded"], retried=state["retried"], failed=state["failed"],
                       wall_s=time.perf_counter() - start, workers=n_workers,
                       threads_per_worker=threads, store=store)


def _run_pool(pending: Sequence[tuple[Job, int]], simulator: Simulator, n_workers: int, threads: int,
              finish: Callable[[Job, int, dict], bool]) -> None:
    import multiprocessing as mp

    queue = list(pending)
    while queue:
        pool = ProcessPoolExecutor(max_workers=n_workers, mp_context=mp.get_context("spawn"),
                                   initializer=_pool_worker_init, initargs=(threads,))
        futures = {pool.submit(execute_job, simulator, job.params, threads): (job, made)
                   for job, made in queue}
        queue = _collect(pool, futures, finish)
        pool.shutdown(wait=True)


def _collect(pool: ProcessPoolExecutor, futures: dict, finish: Callable[[Job, int, dict], bool]
             ) -> list[tuple[Job, int]]:
    """Record every future as it finishes; return the jobs to run again. On an interrupt, record
    what has finished, stop the workers (no orphans) and re-raise."""
    again: list[tuple[Job, int]] = []
    recorded: set[Any] = set()

    def record(fut: Any) -> None:
        job, made = futures[fut]
        recorded.add(fut)
        try:
            outcome = fut.result()
        except BrokenProcessPool:
            outcome = {"ok": False, "results": {}, "arrays": {},
                       "error": "worker process died (BrokenProcessPool)", "runtime_s": 0.0}
        if finish(job, made + 1, outcome):
            again.append((job, made + 1))

    try:
        remaining = set(futures)
        while remaining:
            done, remaining = wait(remaining, return_when=FIRST_COMPLETED)
            for fut in done:
                record(fut)
    except BaseException:
        with _deferred_signals():
            for fut in futures:
                if fut not in recorded and fut.done() and not fut.cancelled():
                    try:
                        record(fut)
                    except Exception:  # noqa: BLE001 - a broken future: nothing to save
                        pass
            _terminate_pool(pool)
        raise
    return again


class _deferred_signals:  # noqa: N801 - used as a context manager
    """Ignore SIGINT/SIGTERM for the few milliseconds the store is written and workers stopped."""

    def __enter__(self) -> None:
        self._old = {}
        if threading.current_thread() is threading.main_thread():
            for signum in (signal.SIGTERM, signal.SIGINT):
                self._old[signum] = signal.signal(signum, signal.SIG_IGN)

    def __exit__(self, *exc: Any) -> None:
        for signum, handler in self._old.items():
            signal.signal(signum, handler)


def _terminate_pool(pool: ProcessPoolExecutor) -> None:
    """Cancel the queued jobs and terminate the running workers, waiting until they are gone."""
    processes = list(getattr(pool, "_processes", {}).values())
    pool.shutdown(wait=False, cancel_futures=True)
    for proc in processes:
        if proc.is_alive():
            proc.terminate()
    for proc in processes:
        proc.join(timeout=5)
        if proc.is_alive():
            proc.kill()
            proc.join(timeout=5)


def _run_dask(pending: Sequence[tuple[Job, int]], simulator: Simulator, scheduler: Any, n_workers: int,
              threads: int, finish: Callable[[Job, int, dict], bool]) -> None:
    from distributed import Client, LocalCluster, as_completed

    own_client = None
    cluster = None
    if isinstance(scheduler, Client):
        client = scheduler
    elif scheduler == "local":
        cluster = LocalCluster(n_workers=n_workers, threads_per_worker=1, processes=True,
                               dashboard_address=None, env={"NUMBA_NUM_THREADS": str(threads)})
        client = own_client = Client(cluster)
    elif isinstance(scheduler, str) and scheduler.startswith(("tcp://", "tls://", "inproc://")):
        client = own_client = Client(scheduler)
    else:
        raise InputError(field="scheduler", value=scheduler,
                         allowed="'local', a Dask address such as 'tcp://host:8786', or a Client")
    try:
        futures = {}
        submitted = []
        for job, made in pending:
            fut = client.submit(execute_job, simulator, job.params, threads, pure=False)
            futures[fut.key] = (job, made)
            submitted.append(fut)
        ac = as_completed(submitted)
        for fut in ac:
            job, made = futures.pop(fut.key)
            try:
                outcome = fut.result()
            except Exception as exc:  # noqa: BLE001 - e.g. KilledWorker: a failed attempt
                outcome = {"ok": False, "results": {}, "arrays": {}, "error": f"{type(exc).__name__}: {exc}",
                           "runtime_s": 0.0}
            if finish(job, made + 1, outcome):
                new = client.submit(execute_job, simulator, job.params, threads, pure=False)
                futures[new.key] = (job, made + 1)
                ac.add(new)
    finally:
        if own_client is not None:
            own_client.close()
        if cluster is not None:
            cluster.close()
