"""Pick numba's threading layer for the time-step loop: OpenMP first.

The time-step loop (``run_chunk``) launches three to five short parallel regions per
step from compiled code, each a few hundred microseconds or less. What a launch costs
depends on numba's threading layer; on the 2-core development machine (numba 0.68,
``benchmarks/launch_overhead.py``) an empty region launched from a compiled loop costs
about 1.4 us with ``omp`` (GNU OpenMP), 150 us with ``workqueue`` and 0.5-1.8 ms with
``tbb``, and the settle benchmark's fall ran 2.42e7 / 2.17e7 / 1.75e7 particle-steps/s
on 2 threads with omp / tbb / workqueue. numba's own default order is tbb, omp,
workqueue, so a machine that has TBB installed (LIGGGHTS and VTK pull it in) would get
the slow one.

The layer is chosen lazily at the first parallel launch, so this only sets the
priority. A user's ``NUMBA_THREADING_LAYER`` or ``NUMBA_THREADING_LAYER_PRIORITY``
environment variable wins. The sweep runner starts workers with ``spawn``, which GNU
OpenMP needs (it is not fork-safe).
"""

from __future__ import annotations

import os

import numba

PREFERRED_ORDER = ("omp", "tbb", "workqueue")


def prefer_openmp() -> None:
    """Make numba try ``omp`` before ``tbb`` unless the user set a layer in the environment."""
    if os.environ.get("NUMBA_THREADING_LAYER") or os.environ.get("NUMBA_THREADING_LAYER_PRIORITY"):
        return
    numba.config.THREADING_LAYER_PRIORITY = list(PREFERRED_ORDER)


def threading_layer() -> str:
    """Name of the threading layer numba launched (``"none"`` before the first parallel launch)."""
    try:
        return str(numba.threading_layer())
    except ValueError:
        return "none"
