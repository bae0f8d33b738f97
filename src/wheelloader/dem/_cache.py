"""Keep numba's on-disk cache of the time-step kernels consistent with their dependencies.

Numba keys a cached function on its own source file only. The time-step loop in
``_kernels.py`` compiles in code from ``contact.py``, ``mesh.py``, ``_mesh_kernels.py``,
``_contact_kernels.py``, ``_neighbour_kernels.py``, ``_integrate_kernels.py``,
``_row_kernels.py`` and the containers of ``state.py``;
after one of those changes numba would happily load a stale loop. At import we hash the
sources and, if the hash differs from the stamp saved last time, delete the cached
``_kernels`` / ``_mesh_kernels`` entries so they are rebuilt.
"""

from __future__ import annotations

import hashlib
from pathlib import Path

_HERE = Path(__file__).resolve().parent
_SOURCES = (
    "_kernels.py",
    "_loop_kernels.py",
    "_mesh_kernels.py",
    "_contact_kernels.py",
    "_neighbour_kernels.py",
    "_integrate_kernels.py",
    "_row_kernels.py",
    "state.py",
    "contact.py",
    "mesh.py",
)
_CACHED_MODULES = (
    "_kernels.",
    "_loop_kernels.",
    "_mesh_kernels.",
    "_contact_kernels.",
    "_neighbour_kernels.",
    "_integrate_kernels.",
    "_row_kernels.",
    # insertion compiles in mesh._cell_of
    "insertion.",
)


def kernel_digest() -> str:
    """SHA-256 (hex) of the compiled kernels' sources: the version of the engine's arithmetic."""
    digest = hashlib.sha256()
    for name in _SOURCES:
        path = _HERE / name
        if path.exists():
            digest.update(path.read_bytes())
    return digest.hexdigest()


def invalidate_stale_kernel_cache() -> bool:
    """Remove stale cached kernels; returns True if something was removed. Never raises."""
    try:
        stamp = _HERE / "__pycache__" / "dem_kernels.stamp"
        value = kernel_digest()
        if stamp.exists() and stamp.read_text() == value:
            return False
        removed = False
        cache_dir = _HERE / "__pycache__"
        if cache_dir.is_dir():
            for f in cache_dir.iterdir():
                if f.name.startswith(_CACHED_MODULES) and f.suffix in (".nbi", ".nbc"):
                    f.unlink(missing_ok=True)
                    removed = True
        cache_dir.mkdir(exist_ok=True)
        stamp.write_text(value)
        return removed
    except OSError:  # read-only install: numba then compiles in memory or uses its own cache dir
        return False
