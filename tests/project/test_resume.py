"""``wheelloader run`` killed mid-sweep and started again: the same report numbers, no DEM run
done twice."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time

import pytest
from tiny_project import ROOT, TINY, write_project


def _records(out):
    folder = out / "work" / "static_calibration" / "store" / "records"
    return (
        {p.name: (p.stat().st_mtime_ns, p.read_text()) for p in folder.glob("*.json")}
        if folder.is_dir()
        else {}
    )


def _numbers(out):
    data = json.loads((out / "report.json").read_text())["results"]
    for stage in data.values():
        stage.pop("timing", None)
    cal = data["static_calibration"]["summary"]
    for key in ("wall_s", "files", "source"):
        cal.pop(key, None)
    return data


@pytest.mark.slow
@pytest.mark.timeout(900)
def test_killed_run_resumes_without_running_a_dem_run_twice(tiny_run, tmp_path):
    _, ref_out, ref = tiny_run
    # two workers, so runs are in flight in other processes when the group is killed
    project = write_project(tmp_path, TINY.replace("workers: 1", "workers: 2"))
    out = tmp_path / "out"
    env = {**os.environ, "PYTHONPATH": str(ROOT / "src")}
    cmd = [sys.executable, "-m", "wheelloader", "run", str(project), "--out", str(out), "--quiet"]
    proc = subprocess.Popen(
        cmd, env=env, start_new_session=True, stdout=subprocess.PIPE, stderr=subprocess.PIPE
    )
    t0 = time.monotonic()
    while len(_records(out)) < 2 and proc.poll() is None and time.monotonic() - t0 < 600:
        time.sleep(0.2)
    assert proc.poll() is None, "the run ended before it could be killed mid-sweep"
    os.killpg(proc.pid, signal.SIGKILL)  # the whole group: the CLI and its sweep workers
    proc.wait(timeout=60)
    done = _records(out)
    assert 2 <= len(done) < 8, "killed mid-sweep: some runs stored, not all"
    assert not (out / "report.html").exists()
    second = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=600)
    assert second.returncode == 0, second.stderr
    after = _records(out)
    # every run finished before the kill was kept as it was (same file, same time): none ran twice
    assert {k: after[k] for k in done} == done
    assert len(after) == 8
    assert all(json.loads(v)["attempts"] == 1 for _, v in after.values())
    # the same report numbers as the uninterrupted run of the same project (its runs in one process)
    assert _numbers(out) == _numbers(ref_out)
    assert set(after) == set(_records(ref_out))
