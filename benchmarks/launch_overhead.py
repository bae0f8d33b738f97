"""Cost of launching one numba parallel region from compiled code, per threading layer.

The DEM time-step loop (``run_chunk``) launches several short parallel regions per step
from inside a compiled loop, so this launch cost is paid thousands of times per second.
Each layer runs in its own process (numba fixes the layer at the first launch)::

    python benchmarks/launch_overhead.py [--regions 20000] [--json]

prints microseconds per launch of an empty ``prange(T)`` region for T = 1 and 2 threads
with each layer that loads on this machine. The figures go to docs/benchmarks.md.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys

CHILD = r"""
import json, sys, time
import numpy as np
import numba
from numba import njit, prange

@njit(parallel=True)
def region(a, T):
    for t in prange(T):
        a[t] += 1.0

@njit
def launches(a, T, n):
    for _ in range(n):
        region(a, T)

n = int(sys.argv[1])
a = np.zeros(2)
out = {}
for T in (1, 2):
    if T > numba.config.NUMBA_NUM_THREADS:
        continue
    launches(a, T, 10)
    t0 = time.perf_counter()
    launches(a, T, n)
    out[str(T)] = (time.perf_counter() - t0) / n * 1e6
print(json.dumps({"layer": numba.threading_layer(), "us_per_launch": out}))
"""


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--regions", type=int, default=20000, help="launches timed per thread count")
    ap.add_argument("--json", action="store_true", help="print JSON")
    a = ap.parse_args()
    results = []
    for layer in ("omp", "tbb", "workqueue"):
        env = {**os.environ, "NUMBA_THREADING_LAYER": layer}
        proc = subprocess.run([sys.executable, "-c", CHILD, str(a.regions)], env=env,
                              capture_output=True, text=True)
        if proc.returncode != 0:
            results.append({"layer": layer, "error": "does not load on this machine"})
            continue
        results.append(json.loads(proc.stdout.strip().splitlines()[-1]))
    if a.json:
        print(json.dumps(results, indent=2))
    else:
        print("layer       1 thread [us]   2 threads [us]")
        for r in results:
            if "error" in r:
                print(f"{r['layer']:10s}  {r['error']}")
                continue
            us = r["us_per_launch"]
            print(f"{r['layer']:10s}  {us.get('1', float('nan')):13.2f}   {us.get('2', float('nan')):14.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
