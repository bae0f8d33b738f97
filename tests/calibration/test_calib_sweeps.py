"""Sweep runner and result store: keys, resume after a kill, retry once, pool and Dask."""

from __future__ import annotations

import hashlib
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import calib_standins as standins
import numpy as np
import pandas as pd
import pytest

from wheelloader.calibration.sweeps import (
    ENGINE_VERSION,
    Job,
    ResultStore,
    job_key,
    plan_workers,
    run_sweep,
)
from wheelloader.errors import InputError

HERE = Path(__file__).parent


def test_job_key_is_sha256_of_canonical_input() -> None:
    params = {"b": 2.0, "a": [1, 2], "seed": 3}
    text = json.dumps({"engine": ENGINE_VERSION, "input": {"a": [1, 2], "b": 2.0, "seed": 3}},
                      sort_keys=True, separators=(",", ":"))
    assert job_key(params) == hashlib.sha256(text.encode()).hexdigest()
    assert job_key({"seed": 3, "a": (1, 2), "b": np.float64(2.0)}) == job_key(params)  # order, types
    assert job_key({**params, "b": 2.0000001}) != job_key(params)
    assert job_key(params, engine_version="other") != job_key(params)
    with pytest.raises(InputError, match="finite"):
        job_key({"x": float("nan")})


@pytest.mark.parametrize("n_jobs,cores,tpj", [(10, 2, 1), (1, 2, 1), (3, 16, 4), (100, 7, 2), (0, 4, 1)])
def test_plan_workers_never_oversubscribes(n_jobs: int, cores: int, tpj: int) -> None:
    workers, threads = plan_workers(n_jobs, cores=cores, threads_per_job=tpj)
    assert workers >= 1 and threads >= 1
    assert workers * threads <= cores
    assert workers == max(1, min(max(n_jobs, 1), cores // tpj))


def test_serial_sweep_stores_scalars_and_arrays(tmp_path: Path) -> None:
    jobs = [Job({"x": x, "z": 1.0}) for x in (0.5, 1.0, 2.0)] + [Job({"x": 1.0, "z": 1.0})]
    report = run_sweep(jobs, standins.quadratic, tmp_path, workers=1, progress=False)
    assert (report.total, report.executed, report.succeeded) == (3, 3, 3)  # duplicate run once
    df = pd.read_parquet(tmp_path / "results.parquet")
    assert df["key"].is_unique and len(df) == 3
    got = dict(zip(df["param.x"], df["y"], strict=True))
    assert got == {0.5: pytest.approx(2.75), 1.0: pytest.approx(5.0), 2.0: pytest.approx(14.0)}
    arrays = ResultStore(tmp_path).load_arrays(jobs[2].key)
    np.testing.assert_allclose(arrays["series"], np.linspace(0, 2.0, 5))
    again = run_sweep(jobs, standins.quadratic, tmp_path, workers=1, progress=False)
    assert (again.skipped, again.executed) == (3, 0)


def test_killed_sweep_resumes_with_exactly_the_remaining_jobs(tmp_path: Path) -> None:
    store_dir = tmp_path / "store"
    log1 = tmp_path / "calls1.log"
    n = 8
    script = (
        f"import sys; sys.path.insert(0, {str(HERE)!r})\n"
        "import calib_standins as s\n"
        "from wheelloader.calibration.sweeps import run_sweep\n"
        f"jobs = [{{'x': i, 'log': {str(log1)!r}, 'sleep': 0.25}} for i in range({n})]\n"
        f"run_sweep(jobs, s.logged_slow, {str(store_dir)!r}, workers=1, progress=False)\n"
    )
    proc = subprocess.Popen([sys.executable, "-c", script])
    store = ResultStore(store_dir)
    deadline = time.time() + 60
    while len(store.keys("ok")) < 3 and time.time() < deadline and proc.poll() is None:
        time.sleep(0.05)
    os.kill(proc.pid, signal.SIGKILL)  # a crash: no cleanup, no table rewrite
    proc.wait()
    finished = store.keys("ok")
    assert 3 <= len(finished) < n
    # restart with the same inputs (same keys: the log path is part of the input)
    jobs = [Job({"x": i, "log": str(log1), "sleep": 0.25}) for i in range(n)]
    log_before = log1.read_text().split()
    report = run_sweep(jobs, standins.logged_slow, store_dir, workers=1, progress=False)
    rerun = [int(x) for x in log1.read_text().split()[len(log_before):]]
    expected = sorted(int(j.params["x"]) for j in jobs if j.key not in finished)
    assert sorted(rerun) == expected  # exactly the unfinished ones, each once
    assert report.executed == n - len(finished) and report.skipped == len(finished)
    df = pd.read_parquet(store_dir / "results.parquet")
    assert len(df) == n and df["key"].is_unique and (df["status"] == "ok").all()
    np.testing.assert_allclose(df.sort_values("param.x")["y"], np.arange(n) ** 2.0)


def test_ctrl_c_keeps_finished_runs(tmp_path: Path) -> None:
    calls = []

    def interrupted(params: dict) -> dict:
        calls.append(params["x"])
        if len(calls) == 4:
            raise KeyboardInterrupt
        return {"y": params["x"] * 2.0}

    jobs = [{"x": float(i)} for i in range(6)]
    with pytest.raises(KeyboardInterrupt):
        run_sweep(jobs, interrupted, tmp_path, workers=1, progress=False)
    assert len(pd.read_parquet(tmp_path / "results.parquet")) == 3  # table rewritten on the way out
    calls.clear()
    report = run_sweep(jobs, interrupted, tmp_path, workers=1, progress=False)
    assert sorted(calls) == [3.0, 4.0, 5.0] and report.executed == 3


def test_failing_job_is_recorded_and_retried_once(tmp_path: Path) -> None:
    jobs = [{"x": x, "marker_dir": str(tmp_path)} for x in (1, 3, 5)]
    store = tmp_path / "store"
    report = run_sweep(jobs, standins.flaky, store, workers=1, progress=False)
    df = ResultStore(store).table().set_index("param.x")
    assert df.loc[1, "status"] == "ok" and df.loc[1, "attempts"] == 1
    assert df.loc[5, "status"] == "ok" and df.loc[5, "attempts"] == 2 and df.loc[5, "y"] == 25.0
    assert df.loc[3, "status"] == "failed" and df.loc[3, "attempts"] == 2
    assert df.loc[3, "error"].count("diverged at step 42") == 2
    assert report.retried == 2 and report.failed == [Job(jobs[1]).key]
    again = run_sweep(jobs, standins.flaky, store, workers=1, progress=False)
    assert again.executed == 0 and again.skipped == 3  # a twice-failed job is not silently re-run
    forced = run_sweep(jobs, standins.flaky, store, workers=1, progress=False, rerun_failed=True)
    assert forced.executed == 2 and forced.failed == [Job(jobs[1]).key]
    with pytest.raises(InputError, match="retries"):
        run_sweep(jobs, standins.flaky, store, retries=-1)


def test_process_pool_matches_serial_and_limits_numba_threads(tmp_path: Path) -> None:
    jobs = [{"x": float(x)} for x in range(6)]
    serial = run_sweep(jobs, standins.report_threads, tmp_path / "a", workers=1, progress=False)
    pool = run_sweep(jobs, standins.report_threads, tmp_path / "b", workers=2, threads_per_worker=1,
                     progress=False)
    assert pool.workers == 2 and pool.threads_per_worker == 1
    a = serial.table().sort_values("key").reset_index(drop=True)
    b = pool.table().sort_values("key").reset_index(drop=True)
    assert list(a["key"]) == list(b["key"])
    np.testing.assert_array_equal(a["y"], b["y"])
    assert set(b["numba_threads"]) == {"1"}  # set in each worker before numba loads


def test_dask_local_cluster_matches_local_runner(tmp_path: Path) -> None:
    pytest.importorskip("distributed")
    jobs = [{"x": float(x), "z": 0.5, "seed": 1} for x in range(5)]
    local = run_sweep(jobs, standins.quadratic, tmp_path / "local", workers=1, progress=False)
    dask = run_sweep(jobs, standins.quadratic, tmp_path / "dask", workers=2, scheduler="local",
                     progress=False)
    assert dask.succeeded == 5
    a = local.table().sort_values("key").reset_index(drop=True)
    b = dask.table().sort_values("key").reset_index(drop=True)
    assert list(a["key"]) == list(b["key"])
    np.testing.assert_array_equal(a["y"], b["y"])
    np.testing.assert_array_equal(ResultStore(tmp_path / "dask").load_arrays(Job(jobs[2]).key)["series"],
                                  np.linspace(0.0, 2.0, 5))
    with pytest.raises(InputError, match="scheduler"):
        run_sweep([{"x": 9.0}], standins.quadratic, tmp_path / "bad", scheduler="nonsense")


def test_deterministic_failure_is_not_retried_and_errors_survive_a_resume(tmp_path: Path) -> None:
    jobs = [{"x": x} for x in (1, 2, 4)]
    report = run_sweep(jobs, standins.bad_geometry, tmp_path, workers=1, retries=1, progress=False)
    df = pd.read_parquet(tmp_path / "results.parquet").set_index("param.x")
    assert df.loc[2, "status"] == "failed" and df.loc[2, "attempts"] == 1  # InputError: one attempt
    assert df.loc[4, "status"] == "failed" and df.loc[4, "attempts"] == 2  # RuntimeError: retried
    assert report.retried == 1 and sorted(report.failed) == sorted(Job(j).key for j in jobs[1:])
    # a rerun of the failed jobs keeps the earlier attempts' errors beside the new ones
    run_sweep(jobs, standins.bad_geometry, tmp_path, workers=1, retries=1, rerun_failed=True,
              progress=False)
    rec = ResultStore(tmp_path).get(Job(jobs[2]).key)
    assert len(rec["errors"]) == 4 and all("diverged" in e for e in rec["errors"])
    assert len(ResultStore(tmp_path).get(Job(jobs[1]).key)["errors"]) == 2


def _children(pid: int) -> set[int]:
    """Every descendant process of ``pid`` (from /proc)."""
    parents: dict[int, int] = {}
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                stat = (entry / "stat").read_text()
            except OSError:
                continue
            parents[int(entry.name)] = int(stat.rsplit(")", 1)[1].split()[1])
    out, frontier = set(), {pid}
    while frontier:
        frontier = {p for p, pp in parents.items() if pp in frontier} - out
        out |= frontier
    return out


@pytest.mark.skipif(not Path("/proc").exists(), reason="needs /proc to list child processes")
def test_sigterm_stops_pool_workers_and_keeps_finished_runs(tmp_path: Path) -> None:
    store_dir = tmp_path / "store"
    n = 12
    script = (
        f"import sys; sys.path.insert(0, {str(HERE)!r})\n"
        "import calib_standins as s\n"
        "from wheelloader.calibration.sweeps import run_sweep\n"
        f"jobs = [{{'x': i, 'sleep': 0.4}} for i in range({n})]\n"
        f"run_sweep(jobs, s.slow_square, {str(store_dir)!r}, workers=2, progress=False)\n"
    )
    err_file = tmp_path / "stderr.txt"  # a file, not a pipe: orphans holding it cannot block us
    with err_file.open("w") as err_fh:
        proc = subprocess.Popen([sys.executable, "-c", script], stderr=err_fh)
    store = ResultStore(store_dir)
    deadline = time.time() + 120
    while len(store.keys("ok")) < 2 and time.time() < deadline and proc.poll() is None:
        time.sleep(0.05)
    children = _children(proc.pid)
    assert children, "the pool had no worker processes"
    os.kill(proc.pid, signal.SIGTERM)
    proc.wait(timeout=60)
    assert proc.returncode != 0 and "SweepInterrupted" in err_file.read_text()
    time.sleep(0.5)
    alive = {c for c in children if Path(f"/proc/{c}").exists()
             and "Z" not in (Path(f"/proc/{c}/stat").read_text().rsplit(")", 1)[1].split()[:1])}
    for c in alive:  # do not leave them behind even when the check fails
        os.kill(c, signal.SIGKILL)
    assert alive == set(), f"processes left running: {alive}"
    finished = store.keys("ok")
    df = pd.read_parquet(store_dir / "results.parquet")  # the table was rewritten on the way out
    assert set(df["key"]) == finished and 2 <= len(finished) < n
    assert (df["y"] == df["param.x"] ** 2.0).all()
    # the rerun runs exactly the others
    jobs = [Job({"x": i, "sleep": 0.4}) for i in range(n)]
    again = run_sweep(jobs, standins.slow_square, store_dir, workers=1, progress=False)
    assert again.skipped == len(finished) and again.executed == n - len(finished)
