"""The engine asks numba for the OpenMP threading layer first; the user's choice wins.

Why (docs/benchmarks.md, "threading layer"): a parallel region launched from the compiled
time-step loop costs ~1.4 us with omp against 150 us (workqueue) to 0.5-1.8 ms (tbb) on
the development machine, and the settle fall ran 12 % faster on 2 threads with omp.
Each case runs in a fresh interpreter because numba fixes the layer at the first launch.
"""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

RUN = """
from wheelloader import dem
from wheelloader.dem._threading import threading_layer
m = dem.Material("a", density=2500.0, poisson_ratio=0.3, youngs_modulus=5e6)
sim = dem.Simulation(dem.Box((0, 0, 0), (0.1, 0.1, 0.1)), threads=1)
sim.set_interaction(m, m, dem.Interaction(0.5, 0.5))
sim.add_spheres([[0.05, 0.05, 0.05]], 0.005, m)
sim.step(3)
print(threading_layer())
"""


def _layer(env_extra: dict[str, str]) -> str:
    env = {k: v for k, v in os.environ.items() if not k.startswith("NUMBA_THREADING_LAYER")}
    env.update(env_extra)
    out = subprocess.run([sys.executable, "-c", RUN], env=env, capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr[-2000:]
    return out.stdout.strip().splitlines()[-1]


def _omp_loads() -> bool:
    probe = "import numba.np.ufunc.omppool"
    return subprocess.run([sys.executable, "-c", probe], capture_output=True).returncode == 0


def test_openmp_is_preferred_when_it_loads():
    layer = _layer({})
    if _omp_loads():
        assert layer == "omp"
    else:  # no libgomp on this machine: numba's next choices
        assert layer in ("tbb", "workqueue")


@pytest.mark.parametrize("layer", ["workqueue"])
def test_the_users_layer_wins(layer):
    assert _layer({"NUMBA_THREADING_LAYER": layer}) == layer
