"""Cheap analytic stand-ins for the DEM repose-angle simulator (tests only, never shipped).

They are module-level functions so worker processes (spawned pools, Dask) can unpickle
them by reference; this directory is on ``sys.path`` under pytest and spawned children
inherit it.
"""

from __future__ import annotations

import math
import os
import time
from pathlib import Path

import numpy as np


def quadratic(params: dict) -> dict:
    """y = 3 x^2 + 2 z (+ the seed): a deterministic scalar result plus an array."""
    x = float(params["x"])
    z = float(params.get("z", 0.0))
    return {"y": 3.0 * x * x + 2.0 * z + float(params.get("seed", 0)),
            "series": np.linspace(0.0, x, 5)}


def report_threads(params: dict) -> dict:
    """The numba thread limit seen by the worker that ran the job."""
    return {"y": float(params["x"]) ** 2, "numba_threads": os.environ.get("NUMBA_NUM_THREADS", "")}


def logged_slow(params: dict) -> dict:
    """Append the job's x to a call log, sleep, return x^2 (for the kill-and-resume test)."""
    with open(params["log"], "a", encoding="utf-8") as fh:
        fh.write(f"{params['x']}\n")
    time.sleep(float(params.get("sleep", 0.2)))
    return {"y": float(params["x"]) ** 2}


def flaky(params: dict) -> dict:
    """x = 3 always raises; x = 5 raises on its first call only (marker file); else x^2."""
    x = int(params["x"])
    if x == 3:
        raise RuntimeError("diverged at step 42")
    if x == 5:
        marker = Path(params["marker_dir"]) / "x5.seen"
        if not marker.exists():
            marker.write_text("1")
            raise RuntimeError("transient failure")
    return {"y": float(x * x)}


def repose_standin(params: dict) -> dict:
    """A smooth repose-angle surface in (restitution, static, rolling friction) [deg].

    Rises with static and rolling friction, falls slightly with restitution, with one
    interaction term, like published DEM studies; not a physical model.
    """
    e = float(params["restitution"])
    mu_s = float(params["static_friction"])
    mu_r = float(params["rolling_friction"])
    angle = 18.0 + 22.0 * (1.0 - math.exp(-2.2 * mu_s)) + 40.0 * mu_r * (0.6 + 0.8 * mu_s) - 3.0 * e
    noise = float(params.get("noise_deg", 0.0))
    if noise:
        angle += noise * np.random.default_rng(int(params.get("seed", 0))).standard_normal()
    return {"repose_angle_deg": angle, "bulk_density_kg_m3": 1900.0 - 150.0 * mu_s - 80.0 * mu_r}


def noisy_repose_standin(params: dict) -> dict:
    """:func:`repose_standin` + ``noise_deg`` x N(0, 1) drawn from (parameters, seed).

    Unlike ``repose_standin``'s noise (one draw per seed, shared by every point), each
    point and seed gets its own draw, as a DEM run does; the same point and seed repeat it.
    """
    out = repose_standin({k: v for k, v in params.items() if k != "noise_deg"})
    key = [int(round(float(params[f]) * 1e9)) for f in ("restitution", "static_friction", "rolling_friction")]
    rng = np.random.default_rng([*key, int(params.get("seed", 0))])
    out["repose_angle_deg"] += float(params.get("noise_deg", 0.0)) * float(rng.standard_normal())
    return out


def bad_geometry(params: dict) -> dict:
    """x = 2 raises an InputError (deterministic); x = 4 a RuntimeError; else x^2."""
    from wheelloader.errors import InputError

    x = int(params["x"])
    if x == 2:
        raise InputError(field="geometry", value=x, allowed="a closed bucket")
    if x == 4:
        raise RuntimeError(f"diverged (call log {params.get('tag', '')})")
    return {"y": float(x * x)}


def slow_square(params: dict) -> dict:
    """Sleep ``sleep`` seconds, return x^2 (for the SIGTERM test: workers busy when it comes)."""
    time.sleep(float(params.get("sleep", 0.5)))
    return {"y": float(params["x"]) ** 2, "pid": os.getpid()}
