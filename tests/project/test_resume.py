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


def _ok(out):
    """Runs stored as finished successfully (a record being replaced may be read half-way: skipped)."""
    n = 0
    for _, text in _records(out).values():
        try:
            n += json.loads(text)["status"] == "ok"
        except ValueError:
            pass
    return n


def _numbers(out):
    data = json.loads((out / "report.json").read_text())["results"]
    for stage in data.values():
        stage.pop("timing", None)
    cal = data["static_calibration"]["summary"]
    for key in ("wall_s", "files", "source"):
        cal.pop(key, None)
    return data


def _flat(tree, prefix=""):
    """A nested dict/list of a report as {path: value} (numbers compared with a tolerance)."""
    if isinstance(tree, dict):
        return {k: v for key, sub in tree.items() for k, v in _flat(sub, f"{prefix}.{key}").items()}
    if isinstance(tree, list):
        return {k: v for i, sub in enumerate(tree) for k, v in _flat(sub, f"{prefix}[{i}]").items()}
    return {prefix: tree}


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
    while _ok(out) < 2 and proc.poll() is None and time.monotonic() - t0 < 600:
        time.sleep(0.2)
    assert proc.poll() is None, "the run ended before it could be killed mid-sweep"
    os.killpg(proc.pid, signal.SIGKILL)  # the whole group: the CLI and its sweep workers
    proc.wait(timeout=60)
    done = _records(out)
    assert 2 <= len(done) < 8, "killed mid-sweep: some runs stored, not all"
    assert not (out / "report.html").exists()
    second = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=600)
    assert second.returncode == 0, second.stderr
    assert second.stdout == "" and second.stderr == ""  # --quiet: nothing but errors
    after = _records(out)
    # every run that had finished before the kill (status ok, or failed after its retry) was kept
    # as it was, same file and time: none ran again
    finished = {k: v for k, v in done.items() if json.loads(v[1])["status"] in ("ok", "failed")}
    assert finished and {k: after[k] for k in finished} == finished
    # and no run was attempted more often than in the uninterrupted run (a first attempt that
    # failed before the kill is retried once, as it is there)
    ref_records = _records(ref_out)
    assert set(after) == set(ref_records) and len(after) == 8

    def attempts(records):
        return {k: json.loads(v)["attempts"] for k, (_, v) in records.items()}

    assert attempts(after) == attempts(ref_records)
    # the same report numbers as the uninterrupted run of the same project (its runs in one
    # process): the DEM stages to the last bit; the power matching to 1e-4 (its optimiser, SLSQP
    # in another process with its own BLAS threads, differs at 1e-10 in the split, which the
    # verifying shovel run's adaptive steps carry to ~1e-5 in its slip figures)
    resumed, reference = _numbers(out), _numbers(ref_out)
    power = (resumed.pop("power_matching", None), reference.pop("power_matching", None))
    assert resumed == reference
    got, want = _flat(power[0]), _flat(power[1])
    assert got.keys() == want.keys()
    for key, value in want.items():
        if isinstance(value, float):
            assert got[key] == pytest.approx(value, rel=1e-4), key
        else:
            assert got[key] == value, key
