"""Memory estimate made before particles are allocated.

A DEM run holds, per sphere, its state, two neighbour lists (current and spare) with
their contact history, and per-thread force buffers: ``benchmarks/memory.py`` measures
about 0.9 KiB per sphere at 1e5 spheres (``docs/benchmarks.md``). The estimate here is
four times that, :data:`BYTES_PER_SPHERE`, plus :data:`BASELINE_BYTES` for the interpreter
and the compiled kernels, so a run that fits passes and one that cannot fit (1e9 spheres)
is refused at once with the estimate named, instead of dying in numpy or swapping.
"""

from __future__ import annotations

import os

from .errors import InputError

__all__ = ["physical_memory", "particle_memory_estimate", "check_particle_memory",
           "BYTES_PER_SPHERE", "BASELINE_BYTES"]

BYTES_PER_SPHERE = 4096
"""Estimated memory per sphere [bytes] (4x the measured 0.9 KiB: contact-dense piles, spare list)."""
BASELINE_BYTES = 512 * 1024**2
"""Interpreter, numba and the compiled kernels [bytes] (measured about 220 MB)."""


def physical_memory() -> int | None:
    """The machine's physical memory [bytes] (``os.sysconf``), None where it cannot be read."""
    try:
        pages, size = os.sysconf("SC_PHYS_PAGES"), os.sysconf("SC_PAGE_SIZE")
    except (AttributeError, ValueError, OSError):
        return None
    return int(pages) * int(size) if pages > 0 and size > 0 else None


def particle_memory_estimate(count: int, spheres_per_particle: int = 1) -> int:
    """Estimated peak memory [bytes] of a DEM run with ``count`` particles of
    ``spheres_per_particle`` spheres each."""
    return BASELINE_BYTES + int(count) * max(1, int(spheres_per_particle)) * BYTES_PER_SPHERE


def _gib(n: float) -> str:
    return f"{n / 1024**3:.3g} GiB"


def check_particle_memory(count: int, *, field: str = "count", spheres_per_particle: int = 1,
                          source: str | None = None) -> int:
    """Refuse ``count`` particles when the estimate exceeds the machine's physical memory.

    Returns ``count``; raises InputError naming ``field``, the estimate and the memory.
    """
    total = physical_memory()
    need = particle_memory_estimate(count, spheres_per_particle)
    if total is not None and need > total:
        fits = max(0, (total - BASELINE_BYTES) // (BYTES_PER_SPHERE * max(1, spheres_per_particle)))
        raise InputError(field=field, value=count, source=source, allowed=(
            f"needs about {_gib(need)} of memory ({BYTES_PER_SPHERE} B per sphere), this machine "
            f"has {_gib(total)}: at most about {fits} particles fit"))
    return count
