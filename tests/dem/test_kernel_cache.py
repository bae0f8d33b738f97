"""The kernel cache stamp covers every source the compiled time loop is built from.

Truth: the import graph of the time loop (``_loop_kernels``) itself. Numba keys a cached
function on its own file only, so a kernel module missing from ``_cache._SOURCES`` would let
an edited dependency run stale compiled code.
"""

from __future__ import annotations

import ast
from pathlib import Path

from wheelloader.dem import _cache

DEM = Path(_cache.__file__).resolve().parent


def _local_imports(path: Path) -> set[str]:
    names = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.level == 1 and node.module:
            names.add(node.module.split(".")[0] + ".py")
    return names


def test_every_module_the_time_loop_compiles_in_is_stamped() -> None:
    seen, todo = set(), ["_loop_kernels.py"]
    while todo:
        name = todo.pop()
        if name in seen or not (DEM / name).exists():
            continue
        seen.add(name)
        todo += sorted(_local_imports(DEM / name))
    compiled = {n for n in seen if "@njit" in (DEM / n).read_text() or n == "state.py"}
    assert {"_loop_kernels.py", "_kernels.py", "_mesh_kernels.py", "_contact_kernels.py",
            "_neighbour_kernels.py", "_integrate_kernels.py", "state.py"} <= compiled
    assert compiled <= set(_cache._SOURCES)
    assert all(any(n.startswith(p.rstrip(".")) for p in _cache._CACHED_MODULES)
               for n in compiled if n.endswith("_kernels.py"))
